"""The observation every classic-world adapter hands to RL code: one flat vector a robot.

Stable-Baselines3's ``MlpPolicy`` (DQN, PPO, A2C) takes a flat ``Box`` unchanged, and a
user who wants a CNN reshapes the window part into planes with :meth:`WindowObservation.split`.

Layout, for a window of side ``S = 2 * radius + 1`` and a world of ``C`` cell codes
(``kind_names``: empty, the configured kinds in config order, then the border)::

    obs[: (C + 1) * S * S]   planes (C + 1, S, S), channels first, C order:
                             plane c < C is 1 where the window cell holds code c
                             (one-hot kinds, so exactly one of the first C planes is 1
                             in each cell), plane C is 1 where another robot stands
    obs[-2]                  energy / energy_cap, in [0, 1]
    obs[-1]                  1 when diseased, else 0

Every entry lies in [0, 1] and the dtype is float32. The robot's own cell is the centre
(row ``radius``, column ``radius``) of each plane; north is row 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from gymnasium import spaces

from fungus_world.classic.world import FungusWorld


@dataclass(frozen=True)
class ObservationParts:
    """One observation taken apart (see the module docstring for the layout)."""

    planes: np.ndarray
    """(C + 1, S, S): one-hot kind planes, then the other-robots plane."""
    energy_fraction: float
    diseased: bool


class WindowObservation:
    """Encodes robots' windows, energy and health as flat float32 vectors of :attr:`size`."""

    def __init__(self, kind_names: Sequence[str], radius: int) -> None:
        if radius < 0:
            raise ValueError(f"radius must be >= 0, got {radius}")
        self.kind_names: tuple[str, ...] = tuple(kind_names)
        """Name of each kind plane (the world's cell codes in order)."""
        self.radius = radius
        self.side = 2 * radius + 1
        self.planes = len(self.kind_names) + 1
        self.window_size = self.planes * self.side * self.side
        self.size = self.window_size + 2
        self._eye = np.eye(len(self.kind_names), dtype=np.float32)

    @classmethod
    def for_world(cls, world: FungusWorld) -> WindowObservation:
        """The encoding of ``world``'s kinds at its configured radius."""
        return cls(world.table.names, world.config.radius)

    def space(self) -> spaces.Box:
        """``Box(0, 1, (size,), float32)``."""
        return spaces.Box(low=0.0, high=1.0, shape=(self.size,), dtype=np.float32)

    def encode(
        self,
        cells: np.ndarray,
        others: np.ndarray,
        energy_fraction: np.ndarray,
        diseased: np.ndarray,
    ) -> np.ndarray:
        """(m, size) observations from (m, S, S) cell codes, (m, S, S) other-robot masks,
        (m,) energy fractions and (m,) disease flags."""
        m = cells.shape[0]
        out = np.empty((m, self.size), dtype=np.float32)
        window = out[:, : self.window_size].reshape(m, self.planes, self.side, self.side)
        window[:, :-1] = self._eye[cells].transpose(0, 3, 1, 2)
        window[:, -1] = others
        out[:, -2] = np.clip(energy_fraction, 0.0, 1.0)
        out[:, -1] = diseased
        return out

    def observe(self, world: FungusWorld, robots: Sequence[int] | np.ndarray) -> np.ndarray:
        """(len(robots), size) observations of ``robots`` (indices) in ``world``.

        Living robots are cut from the world's window batches; a dead robot sees the window
        at its last cell (its energy is 0), so a final observation is always defined.
        """
        robots = np.asarray(robots, dtype=np.int64)
        m = robots.size
        cells = np.empty((m, self.side, self.side), dtype=np.int64)
        others = np.zeros((m, self.side, self.side), dtype=bool)
        row_of = np.full(world.n_robots, -1, dtype=np.int64)
        row_of[robots] = np.arange(m)
        found = np.zeros(m, dtype=bool)
        for batch in world.window_batches():
            rows = row_of[batch.robots]
            keep = rows >= 0
            if not keep.any():
                continue
            if batch.radius != self.radius:
                raise RuntimeError(
                    f"a robot perceives at radius {batch.radius}, but this observation is "
                    f"fixed at radius {self.radius}"
                )
            cells[rows[keep]] = batch.cells[keep]
            others[rows[keep]] = batch.others[keep]
            found[rows[keep]] = True
        if not found.all():
            grid, occupancy, positions = world.grid, world.occupancy, world.positions
            border = world.table.border
            for j in np.flatnonzero(~found).tolist():
                cells[j], others[j] = self._window_at(grid, occupancy, positions[robots[j]], border)
        cap = world.config.energy_cap
        return self.encode(cells, others, world.energy[robots] / cap, world.diseased[robots])

    def _window_at(
        self, grid: np.ndarray, occupancy: np.ndarray, position: np.ndarray, border: int
    ) -> tuple[np.ndarray, np.ndarray]:
        """The window centred on ``position`` cut from the unpadded grid (border outside)."""
        r, side = self.radius, self.side
        rows, cols = grid.shape
        cells = np.full((side, side), border, dtype=np.int64)
        others = np.zeros((side, side), dtype=bool)
        top, left = int(position[0]) - r, int(position[1]) - r
        r0, r1 = max(top, 0), min(top + side, rows)
        c0, c1 = max(left, 0), min(left + side, cols)
        if r0 < r1 and c0 < c1:
            cells[r0 - top : r1 - top, c0 - left : c1 - left] = grid[r0:r1, c0:c1]
            others[r0 - top : r1 - top, c0 - left : c1 - left] = occupancy[r0:r1, c0:c1] >= 0
        others[r, r] = False
        return cells, others

    def split(self, observation: np.ndarray) -> ObservationParts:
        """Take one observation apart into its planes, energy fraction and disease flag."""
        obs = np.asarray(observation)
        if obs.shape != (self.size,):
            raise ValueError(f"expected an observation of shape ({self.size},), got {obs.shape}")
        planes = obs[: self.window_size].reshape(self.planes, self.side, self.side)
        return ObservationParts(
            planes=planes, energy_fraction=float(obs[-2]), diseased=bool(obs[-1] >= 0.5)
        )
