"""Perception windows: the batch type the classic world hands out, and cutting windows.

The worlds keep their cells and robot occupancy in grids padded with the border
(``pad`` >= the largest radius), so a window never needs bounds checks.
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
