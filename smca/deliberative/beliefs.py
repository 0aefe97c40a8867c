"""Beliefs: what the robot remembers of the world it has seen, and of its own body.

The map is kept in absolute world coordinates (``percept.position`` plus the window
offset), so a fungus seen ten cycles ago stays where it was when it is out of view.
Each cycle :meth:`Beliefs.revise` overwrites the cells in view: a remembered item now
seen gone is removed, a new one is added, and the cycle each cell was last seen is
noted (the age of a belief is the planner's uncertainty). The arrays grow as the robot
explores; cells never seen stay unknown.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from smca.core import BORDER, MindState, Move, Percept

Cell = tuple[int, int]
"""(row, column) in world coordinates."""

UNKNOWN = -1
"""Kind code of a cell never seen."""

_SLACK = 8
"""Cells added on each side when the map grows, so it does not grow every cycle."""


@dataclass(frozen=True, slots=True)
class Revision:
    """What one percept changed in the beliefs.

    Attributes:
        newly_known: cells seen for the first time.
        changed: known cells whose kind changed, as (cell, old kind, new kind);
            a consumed or eaten item shows here as (cell, "ore", "empty").
    """

    newly_known: int
    changed: tuple[tuple[Cell, str, str], ...]

    def vanished(self, kind: str) -> list[Cell]:
        """Cells where a remembered ``kind`` is now seen gone."""
        return [cell for cell, old, new in self.changed if old == kind and new != kind]


class Beliefs:
    """A remembered map of what was seen, plus the body's own state.

    Attributes:
        position, heading, energy, energy_cap, diseased, score, radius: from the
            latest percept.
        cycle: the cycle of the latest percept (-1 before the first).
        last_revision: what the latest percept changed.
    """

    def __init__(self) -> None:
        self._names: list[str] = []
        self._codes: dict[str, int] = {}
        self._origin = (0, 0)
        self._kind = np.full((0, 0), UNKNOWN, dtype=np.int16)
        self._blocked = np.zeros((0, 0), dtype=bool)
        self._seen = np.full((0, 0), -1, dtype=np.int64)
        self._bounds: tuple[int, int, int, int] | None = None
        self._edges = [-(2**31), -(2**31), 2**31, 2**31]  # outside: row <= [0], col <= [1] ...
        self.position: Cell = (0, 0)
        self.heading: Move = Move.N
        self.energy = 0.0
        self.energy_cap = 0.0
        self.diseased = False
        self.score = 0.0
        self.radius = 0
        self.cycle = -1
        self.version = 0
        """Counts revisions: equal versions of one map mean equal beliefs (planners cache on it)."""
        self.map_version = 0
        """Counts the revisions that changed the map (a kind, a block, a cell first seen, an
        edge of the world found): equal map versions mean equal maps, wherever the body is."""
        self._tables: dict[tuple, np.ndarray] = {}
        """A world legend -> the table from its codes (plus one) to this map's codes."""
        self._where_cache: dict[str, tuple[np.ndarray, list[Cell]]] = {}
        """Kind -> its cells (array and list), kept until a revision adds or removes one."""
        self.last_revision = Revision(0, ())

    # -- revising ----------------------------------------------------------------------
    def revise(self, percept: Percept) -> Revision:
        """Take in one percept: the window overwrites what was believed of its cells."""
        self.version += 1
        self.position = (int(percept.position[0]), int(percept.position[1]))
        self.heading = percept.heading
        self.energy = float(percept.energy)
        self.energy_cap = float(percept.energy_cap)
        self.diseased = bool(percept.diseased)
        self.score = float(percept.score)
        self.radius = int(percept.radius)
        self.cycle = int(percept.cycle)
        size = percept.window.shape[0]
        top, left = self.position[0] - percept.radius, self.position[1] - percept.radius
        self._cover(top, left, top + size - 1, left + size - 1)
        i, j = top - self._origin[0], left - self._origin[1]
        view = (slice(i, i + size), slice(j, j + size))
        codes = self._translate(percept.window, percept.legend)
        old = self._kind[view].copy()
        unknown_before = old == UNKNOWN
        differs = ~unknown_before & (old != codes)
        changed: tuple[tuple[Cell, str, str], ...] = ()
        if differs.any():
            changed = tuple(
                (
                    (top + int(r), left + int(c)),
                    self._name(int(old[r, c])),
                    self._name(int(codes[r, c])),
                )
                for r, c in np.argwhere(differs)
            )
            self._forget_where(codes[unknown_before | differs], old[differs])
        else:
            self._forget_where(codes[unknown_before], None)
        if (
            changed
            or unknown_before.any()
            or not np.array_equal(self._blocked[view], percept.blocked)
        ):
            self.map_version += 1
        self._kind[view] = codes
        self._blocked[view] = percept.blocked
        self._seen[view] = self.cycle
        b = self._bounds
        window_bounds = (top, left, top + size - 1, left + size - 1)
        self._bounds = (
            window_bounds
            if b is None
            else (
                min(b[0], top),
                min(b[1], left),
                max(b[2], top + size - 1),
                max(b[3], left + size - 1),
            )
        )
        self._note_edges(percept, top, left)
        self.last_revision = Revision(int(unknown_before.sum()), changed)
        return self.last_revision

    def _note_edges(self, percept: Percept, top: int, left: int) -> None:
        """Where the world ends: border cells in the robot's own row and column.

        The robot stands inside the (rectangular) grid, so a border cell straight
        above it means every row from there up is outside; likewise below, left, right.
        """
        code = percept.code(BORDER)
        if code < 0:
            return
        k = percept.radius
        column = percept.window[:, k].tolist()
        row = percept.window[k, :].tolist()
        edges = self._edges
        known = list(edges)
        # (line through the robot, its offset in the map, edge before it, edge after it)
        for line, origin, low, high in ((column, top, 0, 2), (row, left, 1, 3)):
            if code not in line:
                continue
            before = [i for i in range(k) if line[i] == code]
            after = [i for i in range(k + 1, len(line)) if line[i] == code]
            if before:
                edges[low] = max(edges[low], origin + before[-1])
            if after:
                edges[high] = min(edges[high], origin + after[0])
        if edges != known:
            self.map_version += 1

    def _translate(self, window: np.ndarray, legend: Mapping[str, int]) -> np.ndarray:
        """The window's codes as this map's codes (a world's codes may differ)."""
        key = tuple(legend.items())
        table = self._tables.get(key)
        top = int(window.max(initial=0))
        if table is None or top + 1 >= len(table):
            size = max(max(legend.values(), default=0), top) + 2
            table = np.full(size, UNKNOWN, dtype=np.int16)  # [0]: any negative code
            for name, code in legend.items():
                if code >= 0:
                    table[code + 1] = self._code(name)
            self._tables[key] = table
        index = window.astype(np.intp)
        np.clip(index, -1, None, out=index)
        index += 1
        return table[index]

    def _code(self, kind: str) -> int:
        code = self._codes.get(kind)
        if code is None:
            code = self._codes[kind] = len(self._names)
            self._names.append(kind)
        return code

    def _name(self, code: int) -> str:
        return self._names[code] if code >= 0 else "unknown"

    def _cover(self, top: int, left: int, bottom: int, right: int) -> None:
        """Grow the arrays so they hold the rectangle [top..bottom] x [left..right]."""
        r0, c0 = self._origin
        rows, cols = self._kind.shape
        if rows and top >= r0 and left >= c0 and bottom < r0 + rows and right < c0 + cols:
            return
        if rows:
            top, left = min(top, r0), min(left, c0)
            bottom, right = max(bottom, r0 + rows - 1), max(right, c0 + cols - 1)
        top, left, bottom, right = top - _SLACK, left - _SLACK, bottom + _SLACK, right + _SLACK
        shape = (bottom - top + 1, right - left + 1)
        kind = np.full(shape, UNKNOWN, dtype=np.int16)
        blocked = np.zeros(shape, dtype=bool)
        seen = np.full(shape, -1, dtype=np.int64)
        if rows:
            i, j = r0 - top, c0 - left
            kind[i : i + rows, j : j + cols] = self._kind
            blocked[i : i + rows, j : j + cols] = self._blocked
            seen[i : i + rows, j : j + cols] = self._seen
        self._origin = (top, left)
        self._kind, self._blocked, self._seen = kind, blocked, seen

    # -- single cells ------------------------------------------------------------------
    def _index(self, cell: Cell) -> tuple[int, int] | None:
        i, j = cell[0] - self._origin[0], cell[1] - self._origin[1]
        rows, cols = self._kind.shape
        return (i, j) if 0 <= i < rows and 0 <= j < cols else None

    def kind_at(self, cell: Cell) -> str | None:
        """The kind believed at ``cell``, or ``None`` if it was never seen."""
        index = self._index(cell)
        if index is None or self._kind[index] == UNKNOWN:
            return None
        return self._names[int(self._kind[index])]

    def known(self, cell: Cell) -> bool:
        return self.kind_at(cell) is not None

    def last_seen(self, cell: Cell) -> int:
        """The cycle ``cell`` was last seen, -1 if never."""
        index = self._index(cell)
        return -1 if index is None else int(self._seen[index])

    def age(self, cell: Cell) -> int | None:
        """Cycles since ``cell`` was last seen (0 = in view now), ``None`` if never seen."""
        seen = self.last_seen(cell)
        return None if seen < 0 else self.cycle - seen

    def in_view(self, cell: Cell) -> bool:
        """Whether ``cell`` is inside the latest perception window."""
        return max(abs(cell[0] - self.position[0]), abs(cell[1] - self.position[1])) <= self.radius

    def outside(self, cell: Cell) -> bool:
        """Whether ``cell`` is known to lie outside the world (beyond a border seen)."""
        top, left, bottom, right = self._edges
        return not (top < cell[0] < bottom and left < cell[1] < right)

    def passable(self, cell: Cell, impassable: Iterable[str] = ()) -> bool:
        """Whether ``cell`` is known, not blocking, and of none of the ``impassable`` kinds."""
        index = self._index(cell)
        if index is None or self._kind[index] == UNKNOWN or self._blocked[index]:
            return False
        return self._names[int(self._kind[index])] not in set(impassable)

    # -- the whole map -----------------------------------------------------------------
    def cells_of(self, kind: str) -> list[Cell]:
        """Every cell believed to hold ``kind`` (row-major order)."""
        return list(self._located(kind)[1])

    def _where(self, kind: str) -> np.ndarray:
        """(n, 2) world cells believed to hold ``kind``, row-major."""
        return self._located(kind)[0]

    def _located(self, kind: str) -> tuple[np.ndarray, list[Cell]]:
        """The cells of ``kind`` as an array and a list, found once and then kept until a
        revision puts ``kind`` on a cell or takes it off one (see :meth:`_forget_where`);
        world coordinates, so growing the map leaves them valid."""
        found = self._where_cache.get(kind)
        if found is None:
            code = self._codes.get(kind)
            if code is None:
                cells = np.empty((0, 2), dtype=np.int64)
            else:
                cells = np.argwhere(self._kind == code) + np.array(self._origin)
            cells.setflags(write=False)
            found = self._where_cache[kind] = (
                cells,
                [(int(r), int(c)) for r, c in cells.tolist()],
            )
        return found

    def _forget_where(self, gained: np.ndarray, lost: np.ndarray | None) -> None:
        """Drop the kept cells of every kind a revision gives a cell to or takes one from."""
        if not self._where_cache or not (gained.size or (lost is not None and lost.size)):
            return
        touched = set(gained.ravel().tolist())
        if lost is not None:
            touched.update(lost.ravel().tolist())
        for code in touched:
            if code >= 0:
                self._where_cache.pop(self._names[code], None)

    def passable_cells(self, impassable: Iterable[str] = ()) -> list[Cell]:
        """Every known cell the robot could step on (not blocking, not ``impassable``)."""
        mask = self._open_mask(self._kind, self._blocked, impassable)
        r0, c0 = self._origin
        return [(r0 + int(r), c0 + int(c)) for r, c in np.argwhere(mask)]

    def bounds(self) -> tuple[int, int, int, int] | None:
        """(top, left, bottom, right) of every cell ever seen, inclusive; ``None`` before."""
        return self._bounds

    def region(self, top: int, left: int, bottom: int, right: int) -> tuple[np.ndarray, ...]:
        """Arrays (kind codes, blocked, last seen) over a rectangle.

        Cells outside the map are unknown (code -1, never seen); codes are this map's
        (see :meth:`codes_of`).
        """
        return self._region(top, left, bottom, right, with_seen=True)

    def _region(
        self, top: int, left: int, bottom: int, right: int, with_seen: bool
    ) -> tuple[np.ndarray, ...]:
        shape = (bottom - top + 1, right - left + 1)
        kind = np.full(shape, UNKNOWN, dtype=np.int16)
        blocked = np.zeros(shape, dtype=bool)
        seen = np.full(shape, -1, dtype=np.int64) if with_seen else None
        r0, c0 = self._origin
        rows, cols = self._kind.shape
        i0, j0 = max(top, r0), max(left, c0)
        i1, j1 = min(bottom, r0 + rows - 1), min(right, c0 + cols - 1)
        if i0 <= i1 and j0 <= j1:
            dst = (slice(i0 - top, i1 - top + 1), slice(j0 - left, j1 - left + 1))
            src = (slice(i0 - r0, i1 - r0 + 1), slice(j0 - c0, j1 - c0 + 1))
            kind[dst] = self._kind[src]
            blocked[dst] = self._blocked[src]
            if seen is not None:
                seen[dst] = self._seen[src]
        return (kind, blocked, seen) if seen is not None else (kind, blocked)

    def codes_of(self, kinds: Iterable[str]) -> list[int]:
        """This map's codes of ``kinds`` (kinds never seen are left out)."""
        return [self._codes[k] for k in kinds if k in self._codes]

    def _open_mask(
        self, kind: np.ndarray, blocked: np.ndarray, impassable: Iterable[str]
    ) -> np.ndarray:
        mask = (kind != UNKNOWN) & ~blocked
        for code in self.codes_of(impassable):
            mask &= kind != code
        return mask

    def open_and_unknown(
        self, top: int, left: int, bottom: int, right: int, impassable: Iterable[str] = ()
    ) -> tuple[np.ndarray, np.ndarray]:
        """Masks over a rectangle: cells believed passable, and cells never seen that
        may lie inside the world (see :meth:`outside`)."""
        kind, blocked = self._region(top, left, bottom, right, with_seen=False)
        t, lft, b, r = self._edges
        inside = np.zeros(kind.shape, dtype=bool)
        i0, i1 = max(t + 1 - top, 0), max(min(b - top, kind.shape[0]), 0)
        j0, j1 = max(lft + 1 - left, 0), max(min(r - left, kind.shape[1]), 0)
        inside[i0:i1, j0:j1] = True
        return self._open_mask(kind, blocked, impassable), (kind == UNKNOWN) & inside

    def count_near(self, kind: str, cells: Iterable[Cell]) -> int:
        """How many distinct cells of ``kind`` touch (8-neighbourhood) any of ``cells``."""
        items = self._located(kind)[1]
        path = list(cells)
        if not items or not path:
            return 0
        rows = [cell[0] for cell in path]
        cols = [cell[1] for cell in path]
        top, bottom, left, right = min(rows) - 1, max(rows) + 1, min(cols) - 1, max(cols) + 1
        return sum(
            1
            for r, c in items
            if top <= r <= bottom
            and left <= c <= right
            and any(abs(r - pr) <= 1 and abs(c - pc) <= 1 for pr, pc in path)
        )

    def __repr__(self) -> str:
        known = int((self._kind != UNKNOWN).sum())
        return f"Beliefs(cycle={self.cycle}, position={self.position}, known_cells={known})"


BELIEFS_KEY = "beliefs"
"""Where a mind keeps its one :class:`Beliefs` in ``state.memory``."""

_REVISED_KEY = "beliefs_revised"


def current_beliefs(percept: Percept, state: MindState) -> Beliefs:
    """The mind's beliefs, revised with this cycle's percept (once per cycle).

    Every BDI agent and any higher layer (metacontrol, metacognition) that calls this
    shares one :class:`Beliefs` in ``state.memory["beliefs"]``.
    """
    beliefs = state.memory.get(BELIEFS_KEY)
    if beliefs is None:
        beliefs = state.memory[BELIEFS_KEY] = Beliefs()
    if state.scratch.get(_REVISED_KEY) is not percept:
        beliefs.revise(percept)
        state.scratch[_REVISED_KEY] = percept
    return beliefs
