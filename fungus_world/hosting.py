"""Hosting SMCA minds in the classic world: one mind per robot, one cycle at a time.

The world and the minds meet only here, through percepts and actions. A misbehaving
agent stops the run with its :class:`~smca.core.AgentError`, which carries the
metrics measured up to that cycle, so nothing already measured is lost.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from fungus_world.classic.metrics import WorldMetrics
from fungus_world.classic.world import FungusWorld, StepResult
from smca.core import Action, AgentError, Mind

CycleHook = Callable[[FungusWorld, Sequence[Mind], StepResult], None]


def mind_seeds(seed: int | None, robots: int) -> list[np.random.SeedSequence]:
    """Independent seeds for the minds of a run, split from the run's seed."""
    return np.random.SeedSequence(seed).spawn(robots)


def run_minds(
    world: FungusWorld,
    minds: Sequence[Mind],
    cycles: int | None = None,
    *,
    on_cycle: CycleHook | None = None,
) -> WorldMetrics:
    """Run ``minds[i]`` as robot ``i`` for ``cycles`` cycles (or until the world is done).

    The world should be freshly reset. Each mind is told when its body dies or the
    run ends. Returns the world's metrics.
    """
    if len(minds) != world.n_robots:
        raise ValueError(f"the world has {world.n_robots} robots but {len(minds)} minds were given")
    limit = world.config.max_cycles if cycles is None else cycles
    percepts = world.percepts()
    actions: list[Action | None] = [None] * world.n_robots
    ran = 0
    try:
        while ran < limit and not world.done:
            actions = [None] * world.n_robots
            for percept in percepts:
                robot = percept.extras["robot"]
                actions[robot] = minds[robot].decide(percept)
            result = world.step(actions)
            ran += 1
            for robot in np.flatnonzero(result.died):
                minds[robot].end(died=True)
            if on_cycle is not None:
                on_cycle(world, minds, result)
            percepts = result.percepts or []
    except AgentError as error:
        error.partial_metrics = world.metrics
        raise
    for robot in np.flatnonzero(world.alive):
        minds[robot].end(died=False)
    return world.metrics
