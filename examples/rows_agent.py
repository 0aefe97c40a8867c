"""Your own agent, written once for many robots: a rows-first agent needs no twin.

Run it:  python examples/rows_agent.py

``examples/batch_twin.py`` writes an agent and its batch twin, two implementations that
must agree. A ``smca.batch.RowsAgent`` is one: ``propose_rows`` decides a whole set of
rows of a percept batch at once, and deciding one robot alone is the one-row case of the
same method. So the batch needs no twin, and the two ways agree by construction (here
checked with ``smca.testing.check_batch_twin``). The agent below is the dispersing agent
of the twin example, with a twist that draws from each robot's own generator: a robot
in a crowd steps away only with probability ``eagerness``.
"""

from __future__ import annotations

from time import perf_counter

import numpy as np

from fungus_world import FungusWorld, WorldConfig
from fungus_world.hosting import mind_seeds, run_minds
from smca.batch import BatchState, PerceptBatch, RowsAgent
from smca.core import Layer, Mind, Move
from smca.core.percept import window_offsets
from smca.core.tunable import Probability, Tunable
from smca.reactive import reactive_agents
from smca.reflexive import Wander, reflexive_agents
from smca.testing import check_batch_twin

AWAY = np.array(
    [[Move.from_offset(-dr, -dc) for dc in (-1, 0, 1)] for dr in (-1, 0, 1)], dtype=np.int64
)
"""The move away from a crowd whose offsets sum to signs (dr, dc): ``AWAY[dr + 1, dc + 1]``."""


class Disperse(RowsAgent):
    """Steps away from the other robots in view when at least ``crowd`` of them are, with
    probability ``eagerness`` (drawn from the robot's own generator)."""

    level = "reflexive"
    tunable = ("crowd", "eagerness")
    eagerness = Tunable(Probability)

    def __init__(self, name: str | None = None, *, crowd: int = 3, eagerness: float = 0.8):
        super().__init__(name)
        self.crowd = crowd
        self.eagerness = eagerness

    def propose_rows(self, batch: PerceptBatch, rows: np.ndarray, state: BatchState) -> None:
        seen = batch.robots[rows].reshape(len(rows), -1)  # other robots, row-major
        sums = seen.astype(np.int64) @ window_offsets(batch.radius)
        away = AWAY[np.sign(sums[:, 0]) + 1, np.sign(sums[:, 1]) + 1]
        crowded = (np.count_nonzero(seen, axis=1) >= self.crowd) & (away != Move.STAY)
        eager = state.uniforms(rows[crowded]) < self.eagerness  # one draw per crowded robot
        chosen = crowded.nonzero()[0][eager]
        state.decide(rows[chosen], away[chosen])


def dispersing_mind(seed: int | np.random.SeedSequence = 0) -> Mind:
    """The standard reactive mind, with :class:`Disperse` just above the wanderer."""
    reflexive = reflexive_agents()
    wander = next(i for i, agent in enumerate(reflexive) if isinstance(agent, Wander))
    reflexive.insert(wander, Disperse())
    layers = [Layer("reflexive", reflexive), Layer("reactive", reactive_agents())]
    return Mind(layers, name="dispersing", seed=seed)


def main(robots: int = 100, cycles: int = 60, seed: int = 0) -> None:
    changes = {"kinds": {"standard_fungus": {"respawn_rate": 3.0}}, "max_cycles": cycles}
    config = WorldConfig.scaled(50, robots, **changes)
    seeds = mind_seeds(seed, robots)

    world = FungusWorld(config, seed=seed)
    batches = world.percept_batches()
    run_minds(
        world,
        [dispersing_mind(s) for s in seeds],
        cycles=30,
        on_cycle=lambda world, minds, result: batches.extend(world.percept_batches()),
    )
    check_batch_twin(lambda robot: dispersing_mind(seeds[robot]), batches)
    print(f"check_batch_twin: {len(batches)} cycles decided alike both ways, no twin written")

    timings = {}
    for batch in (False, True):
        world = FungusWorld(config, seed=seed)
        start = perf_counter()
        metrics = run_minds(world, [dispersing_mind(s) for s in seeds], batch=batch)
        timings[batch] = perf_counter() - start
        summary = metrics.summary()
    print(
        f"{robots} robots, {cycles} cycles: robot by robot {timings[False]:.2f} s, "
        f"in batch {timings[True]:.2f} s; "
        f"life expectancy {summary['life_expectancy_mean']:.1f} cycles"
    )


if __name__ == "__main__":
    main()
