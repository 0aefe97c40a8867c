"""Cutting every robot's perception window at once.

The world keeps its cells and its robot occupancy in grids padded with the border
(``pad`` >= the largest radius), so a window never needs bounds checks: one fancy
index per radius cuts the windows of all robots that use that radius.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class WindowBatch:
    """The windows of all living robots that share one radius (read-only arrays)."""

    robots: np.ndarray
    """(m,) robot indices, ascending."""
    radius: int
    cells: np.ndarray
    """(m, 2r+1, 2r+1) cell codes; the border code outside the grid."""
    blocked: np.ndarray
    """(m, 2r+1, 2r+1) True where a body cannot step."""
    others: np.ndarray
    """(m, 2r+1, 2r+1) True where another robot stands."""


def cut(padded: np.ndarray, pad: int, positions: np.ndarray, radius: int) -> np.ndarray:
    """(m, 2r+1, 2r+1) windows of ``padded`` centred on unpadded ``positions`` (m, 2)."""
    span = np.arange(-radius, radius + 1)
    rows = (positions[:, 0] + pad)[:, None, None] + span[None, :, None]
    cols = (positions[:, 1] + pad)[:, None, None] + span[None, None, :]
    return padded[rows, cols]


def window_batch(
    cells: np.ndarray,
    occupancy: np.ndarray,
    pad: int,
    blocks: np.ndarray,
    robots: np.ndarray,
    positions: np.ndarray,
    radius: int,
) -> WindowBatch:
    """Windows of ``robots`` (indices) at ``positions`` (their (m, 2) cells), one radius.

    ``cells`` and ``occupancy`` are the padded grids; ``blocks`` the blocking table by code.
    """
    window = cut(cells, pad, positions, radius)
    others = cut(occupancy, pad, positions, radius) >= 0
    others[:, radius, radius] = False
    blocked = blocks[window]
    for array in (window, blocked, others):
        array.setflags(write=False)
    return WindowBatch(robots=robots, radius=radius, cells=window, blocked=blocked, others=others)
