"""Perception windows: the batch type the classic world hands out, and cutting windows.

The worlds keep their cells and robot occupancy in grids padded with the border
(``pad`` >= the largest radius), so a window never needs bounds checks.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from smca.batch import PerceptBatch
from smca.core.action import MOVES
from smca.core.percept import Percept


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


_COMPARED = 3
"""Blocking codes up to which windows are compared with each rather than looked up."""


class WindowCutting:
    """Windows cut from flat padded grids (``_cells_flat``, ``_occupancy_flat``, ``_width``
    columns) around flat centres: the views are made once per radius and kept in
    ``_window_views``."""

    def _windows_at(
        self, centres: np.ndarray, radius: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Read-only (cells, blocked, other robots) windows of ``radius`` around the flat
        padded cells ``centres``: one fancy index into the strided views per array."""
        cells, occupancy = self._window_views_of(radius)
        corner = centres - radius * (self._width + 1)
        size = 2 * radius + 1
        windows = cells[corner].view(self._cells_flat.dtype).reshape(-1, size, size)
        others = occupancy[corner].view(self._occupancy_flat.dtype).reshape(-1, size, size) >= 0
        others[:, radius, radius] = False
        blocking = self.table.blocking
        if 0 < len(blocking) <= _COMPARED:  # a comparison a code: cheaper than a lookup
            blocked = windows == blocking[0]
            for code in blocking[1:]:
                blocked |= windows == code
        else:
            blocked = self.table.blocks.take(windows)
        for array in (windows, blocked, others):
            array.setflags(write=False)
        return windows, blocked, others

    def _percepts_by_radius(
        self, centres: np.ndarray, numbers: np.ndarray | None = None
    ) -> list[tuple[PerceptBatch, np.ndarray]]:
        """The living robots' percepts, one :class:`PerceptBatch` per radius in use, each
        with its rows' robots: ``centres`` are every robot's flat padded cell, ``numbers``
        what a batch's ``index`` names each robot by (default: its own index). Needs the
        robot arrays of :class:`~fungus_world.classic.steps.RobotSteps` and ``_living``,
        ``_radius``, ``_failed``, ``_recorder``, ``cycle``."""
        living = self._living
        everyone = living.size == self.n_robots
        radii = self._radius if everyone else self._radius[living]
        single = radii.size and radii.min() == radii.max()
        used = [int(radii[0])] if single else np.unique(radii).tolist()
        score, failed = self._recorder.score, self._failed
        out = []
        for radius in used:
            robots = living if len(used) == 1 else living[radii == radius]
            whole = everyone and len(used) == 1
            windows, blocked, others = self._windows_at(
                centres if whole else centres[robots], radius
            )
            if numbers is None:
                index = robots
            else:
                index = numbers if whole else numbers[robots]
            batch = PerceptBatch(
                cycle=self.cycle,
                index=index,
                positions=self._pos.copy() if whole else self._pos[robots],
                headings=self._heading.copy() if whole else self._heading[robots],
                energy=self._energy.copy() if whole else self._energy[robots],
                energy_cap=self._energy_cap if whole else self._energy_cap[robots],
                diseased=self._diseased.copy() if whole else self._diseased[robots],
                windows=windows,
                blocked=blocked,
                robots=others,
                legend=self.table.legend,
                radius=radius,
                score=score.copy() if whole else score[robots],
                extras=MappingProxyType(
                    {"move_failed": failed.copy() if whole else failed[robots]}
                ),
            )
            out.append((batch, robots))
        return out

    def _window_views_of(self, radius: int) -> tuple[np.ndarray, np.ndarray]:
        """Read-only views of every window of ``radius`` in the cell and occupancy grids
        (rows as items, see :func:`_windows`), indexed by the flat padded index of the
        window's top-left cell."""
        views = self._window_views.get(radius)
        if views is None:
            views = self._window_views[radius] = (
                _windows(self._cells_flat, self._width, radius),
                _windows(self._occupancy_flat, self._width, radius),
            )
        return views


class WorldPerception(WindowCutting):
    """The classic world's perception: each robot's window of its radius, as percepts or
    as one :class:`~smca.batch.PerceptBatch` per radius. A part of
    :class:`~fungus_world.classic.world.FungusWorld`, on its grids."""

    def set_radius(self, robot: int, radius: int) -> int:
        """Set a robot's perception radius, clamped to [min_radius, max_radius]; returns it."""
        cfg = self.config
        clamped = int(min(max(radius, cfg.min_radius), cfg.max_radius))
        self._radius[robot] = clamped
        return clamped

    def window_batches(self) -> list[WindowBatch]:
        """The living robots' windows, one batch per radius in use (for batch minds)."""
        living = np.flatnonzero(self._alive)
        radii = self._radius[living]
        batches = []
        single = radii.size and radii.min() == radii.max()
        for radius in [int(radii[0])] if single else np.unique(radii).tolist():
            robots = living if single else living[radii == radius]
            windows, blocked, others = self._windows_at(self._flat[robots], radius)
            batches.append(WindowBatch(robots, radius, windows, blocked, others))
        return batches

    def percept_batches(self) -> list[PerceptBatch]:
        """The living robots' percepts as arrays over robots, one :class:`PerceptBatch` per
        radius in use: what :meth:`percepts` holds, for minds that decide in batch."""
        return [batch for batch, _ in self._percepts_by_radius(self._flat)]

    def percepts(self) -> list[Percept]:
        """One percept per living robot, in robot order; ``extras`` holds ``robot`` (its
        index) and ``move_failed`` (its last move was refused)."""
        cfg, legend = self.config, self.table.legend
        found: dict[int, Percept] = {}
        for batch in self.window_batches():
            robots = batch.robots
            rows = zip(
                robots.tolist(),
                self._pos[robots].tolist(),
                self._heading[robots].tolist(),
                self._energy[robots].tolist(),
                self._diseased[robots].tolist(),
                self._recorder.score[robots].tolist(),
                self._failed[robots].tolist(),
                strict=True,
            )
            for j, (i, (r, c), heading, energy, diseased, score, failed) in enumerate(rows):
                found[i] = Percept(
                    cycle=self.cycle,
                    position=(r, c),
                    heading=MOVES[heading],
                    energy=energy,
                    energy_cap=cfg.energy_cap,
                    diseased=diseased,
                    window=batch.cells[j],
                    blocked=batch.blocked[j],
                    robots=batch.others[j],
                    legend=legend,
                    radius=batch.radius,
                    score=score,
                    extras=MappingProxyType({"robot": i, "move_failed": failed}),
                )
        return [found[i] for i in sorted(found)]


def _windows(flat: np.ndarray, width: int, radius: int) -> np.ndarray:
    """A read-only view (n, 2r + 1) of every window of a padded grid of ``width``
    columns, flattened to ``flat``: ``[i]`` is the window whose top-left cell is
    ``flat[i]``, each of its rows one item of 2r + 1 cells (a void dtype), so that
    cutting windows copies a row at a time instead of a cell at a time."""
    size = 2 * radius + 1
    step = flat.strides[0]
    shape = (flat.size - (size - 1) * (width + 1), size)
    view = np.ndarray(
        shape,
        dtype=f"V{size * flat.itemsize}",
        buffer=flat,
        offset=0,
        strides=(step, width * step),
    )
    view.setflags(write=False)
    return view
