"""What the batch tests share: a world run that logs every cycle's moves and costs."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import pytest

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import run_minds
from smca.core import Mind


def run_logging_moves(
    config: WorldConfig, seed: int, minds: Sequence[Mind], batch: bool
) -> tuple[list[tuple[np.ndarray, np.ndarray]], dict, FungusWorld]:
    """Run ``minds`` on a fresh world of ``seed``: each cycle's (moves, costs), the
    summary and the world, to compare deciding alone with deciding in batch."""
    world = FungusWorld(config, seed=seed)
    moves: list[tuple[np.ndarray, np.ndarray]] = []
    step = world.step_batch

    def logged(m, cost=None, **kw):
        moves.append((np.array(m), np.array(cost)))
        return step(m, cost, **kw)

    world.step_batch = logged
    metrics = run_minds(world, minds, batch=batch)
    return moves, metrics.summary(), world


@pytest.fixture
def logged_run() -> Callable[..., tuple]:
    return run_logging_moves
