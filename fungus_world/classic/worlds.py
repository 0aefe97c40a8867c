"""Hosting minds in many classic worlds at once: worlds of different seeds as one batch.

:func:`run_worlds` runs W worlds of one config (one per seed) with one mind per robot,
as :func:`fungus_world.hosting.run_minds` runs one: the worlds step as one
:class:`~fungus_world.classic.stack.WorldStack`, and the minds of every world are
decided together by one :class:`~smca.batch.BatchMinds` (robot ``i`` of world ``w`` is
its mind ``w * k + i``), the rows of all worlds stacked per radius into one
:class:`~smca.batch.PerceptBatch`. Rows never meet and each world draws from its own
generator, so every world's metrics, records and generator states are those of running
it alone; what is shared is numpy's fixed cost per call, paid once per cycle instead of
once per world.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from contextlib import nullcontext
from typing import Any, Literal

import numpy as np

from fungus_world.classic.config import WorldConfig
from fungus_world.classic.footprint import check_minds_fit
from fungus_world.classic.metrics import WorldMetrics
from fungus_world.classic.stack import StackStep, WorldStack
from fungus_world.classic.world import FungusWorld, StepResult
from smca.batch import BatchMinds
from smca.collector import collector_paused
from smca.core import AgentError, Mind

AUTO_BATCH_MIN = 4
"""``batch="auto"`` decides in batch from this many batchable minds on; below it, deciding
robot by robot is as fast and keeps the traces."""

MindsOf = Callable[[int], Sequence[Mind]]
"""A world's minds, one per robot, from its seed."""


def mind_seeds(seed: int | None, robots: int) -> list[np.random.SeedSequence]:
    """Independent seeds for the minds of a run, split from the run's seed."""
    return np.random.SeedSequence(seed).spawn(robots)


def batch_plan(
    minds: Sequence[Mind], batch: bool | str, hooked: bool, stacklevel: int
) -> BatchMinds | None:
    """The batch decisions of ``minds``, or ``None`` to decide them one by one (see
    :class:`~fungus_world.hosting.Simulation`'s ``batch``); warns once about minds decided
    robot by robot."""
    auto = isinstance(batch, str)
    if not ((auto and not hooked) or (not auto and batch)):
        return None
    plan = BatchMinds(minds)
    if batch is True or len(minds) >= AUTO_BATCH_MIN:
        plan.warn(stacklevel=stacklevel + 1)
    batched = int(plan.batched.sum())
    if batched == 0 or (auto and batched < AUTO_BATCH_MIN):
        return None
    for i in np.flatnonzero(plan.batched).tolist():
        minds[i].last_trace = None
    return plan


def cycle_record(
    result: StepResult, alive: np.ndarray, energy: np.ndarray, costs: np.ndarray
) -> dict[str, Any]:
    """One world's record of one cycle (``alive``, ``energy``: its robots' after it)."""
    living = int(np.count_nonzero(alive))
    return {
        "cycle": result.cycle,
        "alive": living,
        "died": int(np.count_nonzero(result.died)),
        "moved": int(np.count_nonzero(result.moved)),
        "failed": int(np.count_nonzero(result.failed)),
        "eaten": int(np.count_nonzero(result.entered)),
        "score_gained": float(result.score_gained.sum()),
        "energy_mean": float(energy[alive].mean()) if living else 0.0,
        "decision_cost": float(costs.sum()),
    }


class WorldsSimulation:
    """Worlds of one config and one mind per robot of each (``minds[w][i]`` is robot ``i``
    of world ``w``), advanced one cycle at a time as one batch, each world as
    :class:`~fungus_world.hosting.Simulation` advances it alone: a robot that dies has its
    mind told (``mind.end(died=True)``), a world that is done has its living robots'
    minds told the run is over (``mind.end(died=False)``), and a world done stops while
    the others go on.

    ``batch`` is :class:`~fungus_world.hosting.Simulation`'s (``"auto"``: in batch when at
    least :data:`AUTO_BATCH_MIN` minds of all worlds can be); ``record`` keeps one record
    per world and cycle in :attr:`records` (``records[w]``, as ``Simulation.records``).
    An :class:`~smca.core.AgentError` carries every world's metrics so far as
    ``partial_metrics`` (a list, by world).
    """

    def __init__(
        self,
        worlds: WorldStack | Sequence[FungusWorld],
        minds: Sequence[Sequence[Mind]],
        *,
        batch: bool | Literal["auto"] = "auto",
        record: bool = True,
    ) -> None:
        if not (batch == "auto" if isinstance(batch, str) else batch in (True, False)):
            raise ValueError(f"batch must be True, False or 'auto', not {batch!r}")
        stack = worlds if isinstance(worlds, WorldStack) else WorldStack(worlds)
        k = stack.robots_per_world
        if len(minds) != len(stack):
            raise ValueError(
                f"{len(stack)} worlds need {len(stack)} lists of minds, got {len(minds)}"
            )
        for w, mine in enumerate(minds):
            if len(mine) != k:
                raise ValueError(f"world {w} has {k} robots but {len(mine)} minds were given")
            check_minds_fit(stack.config, mine)
        self.stack = stack
        self.minds = [list(mine) for mine in minds]
        self.all_minds = [mind for mine in self.minds for mind in mine]
        """Every world's minds in one list: robot ``i`` of world ``w`` is ``w * k + i``."""
        if len({id(mind) for mind in self.all_minds}) != len(self.all_minds):
            raise ValueError("each robot needs a mind of its own: one Mind appears twice")
        self.record = record
        self.records: list[list[dict[str, Any]]] = [[] for _ in stack.worlds]
        self.plan = batch_plan(self.all_minds, batch, False, stacklevel=3)
        self.ended = [False] * len(stack)

    @property
    def worlds(self) -> list[FungusWorld]:
        return self.stack.worlds

    @property
    def batched(self) -> bool:
        """Whether the minds are decided in batch."""
        return self.plan is not None

    @property
    def done(self) -> bool:
        """Whether every world is done."""
        return self.stack.done

    @property
    def metrics(self) -> list[WorldMetrics]:
        """Each world's metrics so far."""
        return self.stack.metrics

    def step(self) -> StackStep:
        """Run one cycle of every world not done; returns the stack's :class:`StackStep`."""
        stack = self.stack
        if stack.done:
            raise RuntimeError("the run is over in every world")
        try:
            with collector_paused():  # see smca.collector: a cycle frees what it makes
                step, costs = self._decide_and_step()
        except AgentError as error:
            error.partial_metrics = stack.metrics
            raise
        minds = self.all_minds
        died = step.died.nonzero()[0].tolist()
        if died and self.plan is not None:
            self.plan.settle(died)
        for robot in died:
            minds[robot].end(died=True)
        k = stack.robots_per_world
        for w in step.stepped.nonzero()[0].tolist():
            if self.record:
                part = slice(w * k, (w + 1) * k)
                alive, energy = stack._alive[part], stack._energy[part]
                self.records[w].append(cycle_record(step.world(w), alive, energy, costs[part]))
            if step.done[w]:
                self._end_world(w)
        return step

    def run(self, cycles: int | None = None) -> list[WorldMetrics]:
        """Run ``cycles`` cycles, or until every world is done; returns the metrics."""
        limit = self.stack.config.max_cycles if cycles is None else cycles
        ahead = nullcontext() if self.plan is None else self.plan.drawing_ahead()
        with ahead:  # nobody runs between these cycles: see BatchMinds.drawing_ahead
            for _ in range(limit):
                if self.stack.done:
                    break
                self.step()
        return self.stack.metrics

    def end(self) -> None:
        """Tell the minds of the living robots of every world that the run is over (once
        per world)."""
        for w in range(len(self.stack)):
            self._end_world(w)

    def _end_world(self, w: int) -> None:
        if self.ended[w]:
            return
        self.ended[w] = True
        if self.plan is not None:
            k = self.stack.robots_per_world
            self.plan.settle(range(w * k, (w + 1) * k))
        for robot in np.flatnonzero(self.stack.worlds[w].alive).tolist():
            self.minds[w][robot].end(died=False)

    def _decide_and_step(self) -> tuple[StackStep, np.ndarray]:
        stack = self.stack
        moves = np.zeros(stack.n_robots, dtype=np.int64)
        costs = np.zeros(stack.n_robots)
        if self.plan is None:
            self._decide_one_by_one(moves, costs)
        else:
            for batch, robots in stack.percept_batches():
                decision = self.plan.decide(batch, robots)
                moves[robots] = decision.moves
                costs[robots] = decision.decision_costs
                for row, action in decision.actions.items():
                    if action.perception_radius is not None:
                        stack.set_radius(int(robots[row]), action.perception_radius)
        return stack.step(moves, costs), costs

    def _decide_one_by_one(self, moves: np.ndarray, costs: np.ndarray) -> None:
        """Every living robot's mind decides alone (:meth:`Mind.decide`), on its row of
        the stacked percepts (a view, as the batch's robot-by-robot minds get)."""
        stack, minds = self.stack, self.all_minds
        for batch, robots in stack.percept_batches():
            for row, robot in enumerate(robots.tolist()):
                action = minds[robot].decide(batch.percept(row))
                moves[robot], costs[robot] = action.move, action.decision_cost
                if action.perception_radius is not None:
                    stack.set_radius(robot, action.perception_radius)


def run_worlds(
    config: WorldConfig,
    minds: MindsOf | str | Sequence[Sequence[Mind]],
    seeds: Sequence[int],
    cycles: int | None = None,
    *,
    batch: bool | Literal["auto"] = "auto",
) -> list[WorldMetrics]:
    """Run one world of ``config`` per seed, as one batch, for ``cycles`` cycles (or until
    each is done), then tell the living robots' minds the run is over; returns each
    world's metrics, in seed order, equal to ``run_minds(FungusWorld(config, seed=s),
    minds_of_s, cycles)`` for each seed ``s``.

    ``minds``: a function of a world's seed giving its minds (one per robot), one list of
    minds per seed, or a standard mind's name (each world's robots get
    ``build_mind(name, seed=...)`` with the seeds :func:`mind_seeds` splits from the
    world's seed, as ``smca run classic`` gives them).
    """
    seeds = list(seeds)
    if isinstance(minds, str):
        from smca.minds import build_mind

        name = minds
        minds = [
            [build_mind(name, seed=s) for s in mind_seeds(seed, config.robots)] for seed in seeds
        ]
    elif callable(minds):
        minds = [list(minds(seed)) for seed in seeds]
    worlds = [FungusWorld(config, seed=seed) for seed in seeds]
    simulation = WorldsSimulation(worlds, minds, batch=batch, record=False)
    metrics = simulation.run(cycles)
    simulation.end()  # tells the minds; the worlds' metrics are as the run left them
    return metrics
