"""Hosting SMCA minds in the classic world: one mind per robot, one cycle at a time.

The world and the minds meet only here, through percepts and actions. A misbehaving
agent stops the run with its :class:`~smca.core.AgentError`, which carries the
metrics measured up to that cycle, so nothing already measured is lost.

Many robots whose minds are built from the standard agents are decided together
(:mod:`smca.core.batch`): the world hands over one :class:`~smca.core.batch.PerceptBatch`
per radius and takes the moves as arrays. The moves, and so the metrics, are the same as
deciding robot by robot; only the decision traces are not kept.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Literal

import numpy as np

from fungus_world.classic.metrics import WorldMetrics
from fungus_world.classic.world import FungusWorld, StepResult
from smca.core import Action, AgentError, Mind
from smca.core.batch import BatchMinds

CycleHook = Callable[[FungusWorld, Sequence[Mind], StepResult], None]

AUTO_BATCH_MIN = 4
"""``batch="auto"`` decides in batch from this many batchable minds on; below it, deciding
robot by robot is as fast and keeps the traces."""


def mind_seeds(seed: int | None, robots: int) -> list[np.random.SeedSequence]:
    """Independent seeds for the minds of a run, split from the run's seed."""
    return np.random.SeedSequence(seed).spawn(robots)


def run_minds(
    world: FungusWorld,
    minds: Sequence[Mind],
    cycles: int | None = None,
    *,
    on_cycle: CycleHook | None = None,
    batch: bool | Literal["auto"] = "auto",
) -> WorldMetrics:
    """Run ``minds[i]`` as robot ``i`` for ``cycles`` cycles (or until the world is done).

    The world should be freshly reset. Each mind is told when its body dies or the
    run ends. Returns the world's metrics.

    ``batch``: ``True`` decides the minds that can be decided together in batch (the rest
    one by one) and keeps no decision traces (``mind.last_trace`` is ``None``); ``False``
    decides every mind through :meth:`Mind.decide`; ``"auto"`` batches when at least
    :data:`AUTO_BATCH_MIN` minds can be batched and there is no ``on_cycle`` hook (hooks
    such as the CLI's trace printer read ``last_trace``). Either way the robots make the
    same moves. With a hook and ``batch=True``, what a hook changes in the minds
    (parameters, a reset) is read again after each call; in batch mode the hook's
    ``StepResult`` still carries the next percepts.
    """
    if len(minds) != world.n_robots:
        raise ValueError(f"the world has {world.n_robots} robots but {len(minds)} minds were given")
    if not (batch == "auto" if isinstance(batch, str) else batch in (True, False)):
        raise ValueError(f"batch must be True, False or 'auto', not {batch!r}")
    auto = isinstance(batch, str)
    limit = world.config.max_cycles if cycles is None else cycles
    plan = None
    if (auto and on_cycle is None) or (not auto and batch):
        plan = BatchMinds(minds)
        if batch is True or len(minds) >= AUTO_BATCH_MIN:
            plan.warn(stacklevel=2)
        batched = int(plan.batched.sum())
        if batched == 0 or (auto and batched < AUTO_BATCH_MIN):
            plan = None
    try:
        if plan is None:
            _run_one_by_one(world, minds, limit, on_cycle)
        else:
            _run_batched(world, minds, plan, limit, on_cycle)
    except AgentError as error:
        error.partial_metrics = world.metrics
        raise
    for robot in np.flatnonzero(world.alive):
        minds[robot].end(died=False)
    return world.metrics


def _run_one_by_one(
    world: FungusWorld, minds: Sequence[Mind], limit: int, on_cycle: CycleHook | None
) -> None:
    percepts = world.percepts()
    ran = 0
    while ran < limit and not world.done:
        actions: list[Action | None] = [None] * world.n_robots
        for percept in percepts:
            robot = percept.extras["robot"]
            actions[robot] = minds[robot].decide(percept)
        result = world.step(actions)
        ran += 1
        _bury(minds, result)
        if on_cycle is not None:
            on_cycle(world, minds, result)
        percepts = result.percepts or []


def _run_batched(
    world: FungusWorld,
    minds: Sequence[Mind],
    plan: BatchMinds,
    limit: int,
    on_cycle: CycleHook | None,
) -> None:
    for i in np.flatnonzero(plan.batched).tolist():
        minds[i].last_trace = None
    k = world.n_robots
    batches = world.percept_batches()
    ran = 0
    while ran < limit and not world.done:
        moves = np.zeros(k, dtype=np.int64)
        costs = np.zeros(k)
        for percepts in batches:
            decision = plan.decide(percepts)
            moves[percepts.index] = decision.moves
            costs[percepts.index] = decision.decision_costs
            for row, action in decision.actions.items():
                if action.perception_radius is not None:
                    world.set_radius(int(percepts.index[row]), action.perception_radius)
        result = world.step_batch(moves, costs, observe=on_cycle is not None)
        ran += 1
        _bury(minds, result)
        batches = [] if world.done else world.percept_batches()
        if on_cycle is not None:
            on_cycle(world, minds, result)
            plan.refresh()


def _bury(minds: Sequence[Mind], result: StepResult) -> None:
    for robot in result.died.nonzero()[0].tolist():
        minds[robot].end(died=True)
