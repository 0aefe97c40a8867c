"""Your own agent, decided for many robots at once: an agent class and its batch twin.

Run it:  python examples/batch_twin.py

Minds of one structure are decided together, with numpy over the robots
(``smca.batch``). An agent class of your own without a twin is asked robot by robot
inside that batch, at its place in the structure: the same moves, at the cost of a Python
call per robot and cycle (a robot whose agent delegates, or changes what the twins read,
finishes that cycle robot by robot). To take that cost away, write its twin, a
``BatchKernel`` whose ``propose`` decides the pending rows of a whole batch as your
agent's ``propose`` decides one robot; pair the two with ``@twin_of``; and let
``smca.testing.check_batch_twin`` confirm that both ways make the same moves. (An agent
written rows-first, ``smca.batch.RowsAgent``, needs no twin at all:
``examples/rows_agent.py``.)
"""

from __future__ import annotations

from time import perf_counter

import numpy as np

from fungus_world import FungusWorld, WorldConfig
from fungus_world.hosting import mind_seeds, run_minds
from smca.batch import BatchKernel, BatchMinds, BatchState, Slot, twin_of
from smca.core import Layer, Mind, MindState, Move, Percept, Proposal
from smca.core.percept import window_offsets
from smca.minds import build_mind
from smca.reactive import reactive_agents
from smca.reflexive import ReflexiveAgent, Wander, reflexive_agents
from smca.testing import check_batch_twin


class Disperse(ReflexiveAgent):
    """Steps away from the other robots in view when at least ``crowd`` of them are, so
    that a crowd spreads out over the field instead of foraging the same cells."""

    tunable = ("crowd",)

    def __init__(self, name: str | None = None, *, crowd: int = 3, **kw) -> None:
        super().__init__(name, **kw)
        self.crowd = crowd

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        others = np.argwhere(percept.robots) - percept.radius  # offsets of the others
        if len(others) < self.crowd:
            return None
        rows, cols = others.sum(axis=0)
        away = Move.from_offset(-rows, -cols)
        if away is Move.STAY:
            return None
        return Proposal.act(away, f"{len(others)} robots in view: step {away.name}")


AWAY = np.array(
    [[Move.from_offset(-dr, -dc) for dc in (-1, 0, 1)] for dr in (-1, 0, 1)], dtype=np.int64
)
"""The move away from a crowd whose offsets sum to signs (dr, dc): ``AWAY[dr + 1, dc + 1]``."""


@twin_of(Disperse)
class DisperseKernel(BatchKernel):
    """Batch twin of :class:`Disperse`: the same count and step for every row at once."""

    reads = ()  # nothing of the mind state: the percept and its parameter decide

    def parameters(self, agent: Disperse) -> int:
        return int(agent.crowd)  # all that may differ from one robot's Disperse to another's

    def propose(self, slots: list[Slot], state: BatchState) -> None:
        batch = state.batch
        seen = batch.robots.reshape(len(batch), -1)  # (m, w * w) other robots, row-major
        count = np.count_nonzero(seen, axis=1)
        sums = seen.astype(np.int64) @ window_offsets(batch.radius)  # (m, 2)
        away = AWAY[np.sign(sums[:, 0]) + 1, np.sign(sums[:, 1]) + 1]
        for slot in slots:  # a run of consecutive Disperse agents, asked in order
            crowd = np.array(slot.values)[slot.ids]  # each row's own threshold
            acts = state.pending & (count >= crowd) & (away != Move.STAY)
            rows = acts.nonzero()[0]
            state.decide(rows, away[rows])


def dispersing_mind(seed: int | np.random.SeedSequence = 0) -> Mind:
    """The standard reactive mind, with :class:`Disperse` just above the wanderer."""
    reflexive = reflexive_agents()
    wander = next(i for i, agent in enumerate(reflexive) if isinstance(agent, Wander))
    reflexive.insert(wander, Disperse())
    layers = [Layer("reflexive", reflexive), Layer("reactive", reactive_agents())]
    return Mind(layers, name="dispersing", seed=seed)


def main(robots: int = 100, cycles: int = 200, seed: int = 0) -> None:
    # A crowded field where fungus grows back slowly: spreading out should pay.
    changes = {"kinds": {"standard_fungus": {"respawn_rate": 3.0}}, "max_cycles": cycles}
    config = WorldConfig.scaled(50, robots, **changes)
    seeds = mind_seeds(seed, robots)

    # The twin agrees with the agent on the percepts of a real run.
    world = FungusWorld(config, seed=seed)
    batches = world.percept_batches()
    run_minds(
        world,
        [dispersing_mind(s) for s in seeds],
        cycles=30,
        on_cycle=lambda world, minds, result: batches.extend(world.percept_batches()),
    )
    check_batch_twin(lambda robot: dispersing_mind(seeds[robot]), batches)
    batched = BatchMinds([dispersing_mind(s) for s in seeds]).batched
    print(f"check_batch_twin: {len(batches)} cycles decided alike both ways")
    print(f"minds decided in batch: {int(batched.sum())} of {robots}")

    # The same run both ways: the same metrics, in a fraction of the time.
    summaries, seconds = {}, {}
    for batch in (False, True):
        world = FungusWorld(config, seed=seed)
        start = perf_counter()
        summaries[batch] = run_minds(world, [dispersing_mind(s) for s in seeds], batch=batch)
        seconds[batch] = perf_counter() - start
    same = summaries[True].summary() == summaries[False].summary()
    print(f"same metrics both ways: {same}")
    print(f"  robot by robot {seconds[False]:6.2f} s")
    print(f"  in batch       {seconds[True]:6.2f} s")

    # And what dispersing does, against the standard reactive mind in the same world.
    standard = run_minds(
        FungusWorld(config, seed=seed), [build_mind("reactive", seed=s) for s in seeds]
    )
    for name, metrics in (("reactive", standard), ("dispersing", summaries[True])):
        summary = metrics.summary()
        print(
            f"  {name:<11} alive {summary['alive']:3d} of {robots}, "
            f"life expectancy {summary['life_expectancy_mean']:.1f} cycles"
        )


if __name__ == "__main__":
    main()
