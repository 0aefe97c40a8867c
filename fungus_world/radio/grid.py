"""Values sampled on a regular 2-D grid, read back anywhere by bilinear interpolation.

Shared by the shadowing map and terrain heights. Arrays are indexed ``values[iy, ix]``
(row along y, column along x, as in a grid world's (row, column) positions); node
(iy, ix) sits at (x0 + ix * dx, y0 + iy * dy) metres. Points outside the grid take the
value of the nearest edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike


@dataclass(frozen=True)
class RegularGrid:
    """A field of values on grid nodes with bilinear read-out."""

    values: np.ndarray
    x0: float
    y0: float
    dx: float
    dy: float

    def __post_init__(self) -> None:
        values = np.asarray(self.values, dtype=float)
        if values.ndim != 2 or min(values.shape) < 1:
            raise ValueError(f"grid values must be a non-empty 2-D array, got {values.shape}")
        if self.dx <= 0 or self.dy <= 0:
            raise ValueError("grid spacing must be positive")
        object.__setattr__(self, "values", values)

    @classmethod
    def cell_centred(cls, values: ArrayLike, width_m: float, height_m: float) -> RegularGrid:
        """A grid whose values belong to the centres of equal cells covering the area."""
        values = np.asarray(values, dtype=float)
        ny, nx = values.shape
        dx, dy = width_m / nx, height_m / ny
        return cls(values, x0=dx / 2.0, y0=dy / 2.0, dx=dx, dy=dy)

    def cells(self, x: ArrayLike, y: ArrayLike, nx: int, ny: int) -> tuple[np.ndarray, ...]:
        """(ix, iy, ix1, iy1, tx, ty): the corners of the cell each (x, y) falls in on a
        grid of this origin and spacing with ``nx`` by ``ny`` values, and the fractions
        into it (the ends clipped), for a bilinear read of one map or of a stack of them."""
        # clipped as max then min: np.clip's values, without its Python wrappers
        fx = np.minimum(np.maximum((np.asarray(x, dtype=float) - self.x0) / self.dx, 0.0), nx - 1.0)
        fy = np.minimum(np.maximum((np.asarray(y, dtype=float) - self.y0) / self.dy, 0.0), ny - 1.0)
        ix = np.minimum(np.floor(fx).astype(int), max(nx - 2, 0))
        iy = np.minimum(np.floor(fy).astype(int), max(ny - 2, 0))
        ix1 = np.minimum(ix + 1, nx - 1)
        iy1 = np.minimum(iy + 1, ny - 1)
        return ix, iy, ix1, iy1, fx - ix, fy - iy

    def sample(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Bilinearly interpolated values at metre coordinates (x, y), any matching shape."""
        ny, nx = self.values.shape
        if isinstance(x, np.ndarray) and x.size == 1 and x.ndim and x.shape == np.shape(y):
            value = self._sample_one(float(x.reshape(-1)[0]), float(np.reshape(y, -1)[0]))
            if value is not None:
                return np.full(x.shape, value)
        ix, iy, ix1, iy1, tx, ty = self.cells(x, y, nx, ny)
        # the four corners read as flat indices (the same entries as values[iy, ix] etc.)
        v = self.values.reshape(-1)
        row, row1 = iy * nx, iy1 * nx
        stay = 1.0 - tx
        top = v.take(row + ix) * stay + v.take(row + ix1) * tx
        bottom = v.take(row1 + ix) * stay + v.take(row1 + ix1) * tx
        return top * (1.0 - ty) + bottom * ty

    def _sample_one(self, x: float, y: float) -> float | None:
        """:meth:`sample` of one finite point on Python floats: the same float64
        operations in the same order (a robot's new spot, read each slot it moves),
        without an array per step; None for a point that is not finite."""
        if not (math.isfinite(x) and math.isfinite(y)):
            return None
        ny, nx = self.values.shape
        fx = min(max((x - self.x0) / self.dx, 0.0), nx - 1.0)
        fy = min(max((y - self.y0) / self.dy, 0.0), ny - 1.0)
        ix = min(math.floor(fx), max(nx - 2, 0))
        iy = min(math.floor(fy), max(ny - 2, 0))
        ix1, iy1 = min(ix + 1, nx - 1), min(iy + 1, ny - 1)
        tx, ty = fx - ix, fy - iy
        v = self.values
        stay = 1.0 - tx
        top = float(v[iy, ix]) * stay + float(v[iy, ix1]) * tx
        bottom = float(v[iy1, ix]) * stay + float(v[iy1, ix1]) * tx
        return top * (1.0 - ty) + bottom * ty
