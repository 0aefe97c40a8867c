"""The reflexive agents' batch twins: boundary sense, wander and the collision guard,
deciding for many robots at once (see :mod:`smca.batch`).

Windows become bit planes: one unsigned 64-bit word per robot and per question ("which
cells hold ore?", "which cells are blocked?"), cell (r, c) at bit ``8 * r + c``. The
spare eighth column keeps every shift by one cell inside its row, so spreading a set of
cells to their 8 neighbours is eight word operations for all robots at once. Windows up
to radius :data:`MAX_RADIUS` fit; wider ones are decided per robot.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from operator import attrgetter

import numpy as np

from smca.batch.contract import BatchKernel, Notes, Slot, twin_of
from smca.batch.percepts import PerceptBatch
from smca.batch.state import BatchState
from smca.core import BORDER, COMPASS, Move
from smca.core.percept import window_offsets
from smca.reflexive.guard import CollisionGuard
from smca.reflexive.movement import TURNS, MoveRelative, Wander
from smca.reflexive.senses import SenseBoundary

MAX_RADIUS = 3
"""Largest window radius whose (2r+1) x 8 bit plane fits a 64-bit word with room to spread."""
STRIDE = 8


@dataclass(frozen=True)
class Geometry:
    """Constant bit masks of one window radius."""

    radius: int
    full: np.uint64
    """Every window cell."""
    centre: np.uint64
    near: np.uint64
    """The eight cells around the centre (those inside the window)."""
    steps: np.ndarray
    """(8,) the cell one step away in each compass direction (0 outside the window)."""
    moves: np.ndarray
    """(9,) the cell each move code leads to (0 for STAY)."""
    seeds: np.ndarray
    """(9,) ``near``, then ``steps``: the first layer of a breadth-first search, whole and
    split by first move."""
    offsets: np.ndarray
    """(w * w, 2) row and column offset of each window cell, row-major."""


@lru_cache(maxsize=8)
def geometry(radius: int) -> Geometry:
    w = 2 * radius + 1

    def bit(r: int, c: int) -> int:
        return 1 << (STRIDE * r + c) if 0 <= r < w and 0 <= c < w else 0

    steps = [bit(radius + m.offset[0], radius + m.offset[1]) for m in COMPASS]
    full = sum(bit(r, c) for r in range(w) for c in range(w))
    return Geometry(
        radius=radius,
        full=np.uint64(full),
        centre=np.uint64(bit(radius, radius)),
        near=np.uint64(sum(steps)),
        steps=np.array(steps, dtype=np.uint64),
        moves=np.array([0, *steps], dtype=np.uint64),
        seeds=np.array([sum(steps), *steps], dtype=np.uint64),
        offsets=window_offsets(radius),
    )


_ONE, _ROW = np.uint64(1), np.uint64(STRIDE)


def spread(cells: np.ndarray) -> np.ndarray:
    """Each set of cells grown by one step in all 8 directions (itself included)."""
    row = cells | (cells << _ONE) | (cells >> _ONE)
    return row | (row << _ROW) | (row >> _ROW)


def _pack(mask: np.ndarray) -> np.ndarray:
    """(..., m, 8, 8) booleans -> (..., m) words, cell (r, c) at bit 8 r + c."""
    words = np.packbits(mask.reshape(-1), bitorder="little").view("<u8")
    return words.astype(np.uint64, copy=False).reshape(mask.shape[:-2])


_ROWS_AS_ITEMS = 150
"""Windows from which copying them a row at a time pays for making the views."""


def _into_corner(planes: np.ndarray, windows: np.ndarray) -> None:
    """``planes[:, :w, :w] = windows`` for (m, 8, 8) ``planes`` and (m, w, w) windows of
    one dtype, a window row at a time in a batch of many: numpy copies a strided block
    cell by cell, and w cells as one (void) item cost about as much as one (1000
    windows 46 -> 30 us; below :data:`_ROWS_AS_ITEMS` the views cost more)."""
    m, w = windows.shape[:2]
    if m < _ROWS_AS_ITEMS:
        planes[:, :w, :w] = windows
        return
    item = f"V{w * planes.itemsize}"
    rows = np.ndarray(
        (m, w),
        dtype=item,
        buffer=planes,
        strides=(STRIDE * STRIDE * planes.itemsize, STRIDE * planes.itemsize),
    )
    rows[...] = np.ascontiguousarray(windows, dtype=planes.dtype).view(item).reshape(m, w)


_SMALL = 1 << 16
"""Bytes of temporary arrays below which building several planes at once pays off."""


class WindowBits:
    """The bit planes of one batch's windows, built on demand and shared by every kernel
    of one decision (``WindowBits.of(state)``)."""

    def __init__(self, batch: PerceptBatch) -> None:
        m = len(batch)
        self.geometry = geometry(batch.radius)
        signed = batch.windows.dtype.kind == "i"
        self._codes = np.full((m, STRIDE, STRIDE), -1, dtype=batch.windows.dtype if signed else int)
        _into_corner(self._codes, batch.windows)
        stop = np.zeros((m, STRIDE, STRIDE), dtype=bool)
        _into_corner(stop, batch.blocked | batch.robots)
        self.stop = _pack(stop)
        """Cells a body cannot step into: blocked or holding another robot."""
        # Row code + 1 holds the cells of that code; row 0 (code -1, unknown) stays empty.
        # A row is read only once built (``_built``), so the others need no zeros.
        self._table = np.empty((batch.codes + 1, m), dtype=np.uint64)
        self._table[0] = 0
        self._built = np.zeros(batch.codes + 1, dtype=bool)
        self._built[0] = True
        self._complete = batch.codes == 0
        self._all_at_once = batch.codes * self._codes.size <= _SMALL
        self.zero = self._table[0]

    @staticmethod
    def of(state: BatchState) -> WindowBits:
        bits = state.scratch.get(WindowBits)
        if bits is None:
            bits = state.scratch[WindowBits] = WindowBits(state.batch)
        return bits

    def planes(self, codes: np.ndarray) -> np.ndarray:
        """``codes.shape + (m,)``: the cells holding each code (none for -1)."""
        index = np.asarray(codes) + 1
        if not self._complete:
            self._build(index)
        return self._table[index]

    def plane(self, code: int) -> np.ndarray:
        """(m,) the cells holding ``code`` (none for a negative code)."""
        index = max(code, -1) + 1
        if not self._built[index]:
            self._build(np.array([index]))
        return self._table[index]

    def _build(self, index: np.ndarray) -> None:
        """Pack the planes of table rows ``index`` not built yet. While one pass over every
        code keeps its temporaries small, all are packed at the first request: the
        kernels of one decision ask for most of them, and one pass costs less than two."""
        if self._all_at_once:
            missing = (~self._built).nonzero()[0]
        else:
            wanted = np.zeros(self._built.size, dtype=bool)  # sorted and distinct, as
            wanted[index[~self._built[index]]] = True  # np.unique, at a few codes' cost
            missing = wanted.nonzero()[0]
        if missing.size * self._codes.size <= _SMALL:
            wanted = (missing - 1).astype(self._codes.dtype)[:, None, None, None]
            self._table[missing] = _pack(self._codes[None] == wanted)
        else:
            for row in missing.tolist():
                self._table[row] = _pack(self._codes == row - 1)
        self._built[missing] = True
        self._complete = bool(self._built.all())

    def union(self, codes: Iterable[int], rows: np.ndarray | None = None) -> np.ndarray:
        """The cells holding any of ``codes``, for ``rows`` (all rows by default)."""
        out = self.zero if rows is None else self.zero[: len(rows)]
        for code in codes:
            plane = self.plane(code)
            out = out | (plane if rows is None else plane[rows])
        return out

    def avoided(self, state: BatchState) -> np.ndarray:
        """(m,) the cells each row avoids this cycle (``state.avoid``)."""
        out = self.union(sorted(state.avoided_everywhere))
        for rows, codes in state.avoided_by_rows:
            mask = np.zeros(self.zero.size, dtype=bool)
            mask[rows] = True
            out = out | np.where(mask, self.union(sorted(codes)), 0)
        return out


class WindowKernel(BatchKernel):
    """A kernel that works on :class:`WindowBits`: windows up to :data:`MAX_RADIUS`."""

    def supports(self, batch: PerceptBatch) -> bool:
        return batch.radius <= MAX_RADIUS


# -- senses -----------------------------------------------------------------------------


class Boundary:
    """What :class:`SenseBoundary` notes, computed only for the rows that ask: whether the
    border is adjacent, and the step away from it (``scratch[Boundary]``)."""

    def __init__(self, state: BatchState) -> None:
        self.state = state

    def toward_middle(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Of ``rows``, those at the border with a way toward the middle (positions in
        ``rows``) and that step: where the per-robot ``at_border`` and ``toward_middle``
        are set."""
        batch = self.state.batch
        border = batch.code(BORDER)
        if border < 0 or rows.size == 0:
            return _NONE, _NONE
        bits = WindowBits.of(self.state)
        words = bits.plane(border)[rows]
        near = (words & bits.geometry.near).nonzero()[0]
        if near.size == 0:
            return _NONE, _NONE
        # The step depends on the window's border cells alone: a few dozen distinct words.
        radius = batch.radius
        toward = np.array([_away_from(w, radius) for w in words[near].tolist()], dtype=np.int64)
        some = toward.nonzero()[0]
        return near[some], toward[some]


@lru_cache(maxsize=4096)
def _away_from(border: int, radius: int) -> int:
    """The move code of the per-robot sense's ``toward_middle`` for a window whose border
    cells are the bits of ``border`` (0 when it is STAY): the step away from
    round(mean offset) of those cells, where a component is nonzero exactly when
    |sum| > count / 2 (round half to even sends 0.5 to 0)."""
    count = row_sum = col_sum = 0
    side = 2 * radius + 1
    for r in range(side):
        for c in range(side):
            if border >> (STRIDE * r + c) & 1:
                count, row_sum, col_sum = count + 1, row_sum + r - radius, col_sum + c - radius
    dr, dc = (0 if 2 * abs(s) <= count else -1 if s > 0 else 1 for s in (row_sum, col_sum))
    return Move.from_offset(dr, dc).value


_NONE = np.zeros(0, dtype=np.int64)


@twin_of(SenseBoundary)
class SenseBoundaryKernel(WindowKernel):
    """Batch twin of :class:`SenseBoundary`: makes :class:`Boundary` available to the
    reflexive kernels (the per-robot sense only feeds :class:`Wander`)."""

    writes = ("scratch.at_border", "scratch.in_middle", "scratch.toward_middle")

    def perceive(self, slot: Slot, state: BatchState) -> None:
        state.scratch[Boundary] = Boundary(state)

    def notes(self, slot: Slot, state: BatchState, rows: Sequence[int]) -> Notes:
        """The notes :meth:`SenseBoundary.perceive` writes, from the border's bit plane:
        the same few border shapes recur, so each shape's notes are worked out once
        (:func:`_notes`), and most robots see no border: they share the notes of none."""
        batch = state.batch
        border, radius = batch.code(BORDER), batch.radius
        scratch = [_notes(0, radius)] * len(rows)
        if border >= 0:
            words = WindowBits.of(state).plane(border)[rows]
            at = words.nonzero()[0]
            for row, word in zip(at.tolist(), words[at].tolist(), strict=True):
                scratch[row] = _notes(word, radius)
        return Notes(scratch=scratch)


@lru_cache(maxsize=4096)
def _notes(border: int, radius: int) -> dict[str, object]:
    """What :class:`SenseBoundary` notes for a window whose border cells are the bits of
    ``border``, in the order it writes them."""
    if not border:
        return {"at_border": False, "in_middle": True, "toward_middle": None}
    away = _away_from(border, radius)
    return {
        "at_border": bool(border & int(geometry(radius).near)),
        "in_middle": False,
        "toward_middle": Move(away) if away else None,
    }


_SCRATCH = attrgetter("scratch")


# -- movement ---------------------------------------------------------------------------


@twin_of(MoveRelative)
class MoveRelativeKernel(BatchKernel):
    """Batch twin of the relative movers: on their own initiative they abstain."""

    reads = ("delegated",)


@twin_of(Wander)
class WanderKernel(BatchKernel):
    """Batch twin of :class:`Wander`: keep heading, turn toward the middle at the border,
    else turn at random with the robot's own generator, drawn as the per-robot code does."""

    reads = ("rng", "scratch.at_border", "scratch.toward_middle")
    draws = True

    def parameters(self, agent: Wander) -> Hashable:
        return float(agent.turn_probability)

    def propose(self, slots: Sequence[Slot], state: BatchState) -> None:
        slot = slots[0]  # Wander always proposes: the first one decides every pending row
        rows = state.pending.nonzero()[0]
        heading = state.batch.headings[rows].astype(np.int64)
        boundary = state.scratch.get(Boundary)
        back, toward = (_NONE, _NONE) if boundary is None else boundary.toward_middle(rows)
        draw = np.ones(rows.size, dtype=bool)
        draw[back] = False
        drawing = draw.nonzero()[0]
        # Wander.propose draws rng.random() < p, then rng.integers(4) into TURNS; each row
        # draws from its own mind's generator (BatchState: the same numbers).
        chance = slot.values[0] if slot.uniform else slot.per_row(np.array(slot.values))[rows]
        if not slot.uniform:
            chance = chance[drawing]
        turning = (state.uniforms(rows[drawing]) < chance).nonzero()[0]
        if turning.size:
            at = drawing[turning]
            turns = _TURNS[state.integers(rows[at], 4)]
            heading[at] = (heading[at] - 1 + turns) % 8 + 1
        heading[back] = toward
        state.decide(rows, heading)


_TURNS = np.array(TURNS, dtype=np.int64)


# -- the guard --------------------------------------------------------------------------


def _closest_steps() -> tuple[np.ndarray, np.ndarray]:
    """For every intended move and every set of open steps (bit d: ``COMPASS[d]`` is open),
    the open moves that turn least from it, in compass order (what ``CollisionGuard``
    chooses among), and how many there are."""
    diff = np.abs(np.arange(9)[:, None] - np.arange(1, 9)[None, :]) % 8
    distance = np.minimum(diff, 8 - diff)  # turn_distance(intent, COMPASS[d])
    distance[Move.STAY] = 0  # staying intends no direction: every open step is as close
    open_steps = (np.arange(256)[:, None] >> np.arange(8)) & 1 == 1
    turns = np.where(open_steps[None], distance[:, None, :], 99)  # (intent, open set, d)
    closest = (turns == turns.min(axis=2, keepdims=True)) & open_steps[None]
    order = np.argsort(~closest, axis=2, kind="stable")  # the closest first, in compass order
    choices = np.where(np.take_along_axis(closest, order, axis=2), order + 1, 0)
    return closest.sum(axis=2).ravel(), choices.ravel()


_CLOSEST_COUNT, _CLOSEST = _closest_steps()
"""Flat tables: ``[intent * 256 + open_set]`` and ``[(intent * 256 + open_set) * 8 + k]``."""
_BIT = 1 << np.arange(8)


@twin_of(CollisionGuard)
class CollisionGuardKernel(WindowKernel):
    """Batch twin of :class:`CollisionGuard`: an intended step into a blocked, occupied or
    avoided cell becomes the open step that turns least from it (ties drawn from the
    robot's generator); with no open step the robot stays."""

    mirrors = ("propose", "perceive", "legalise")
    reads = ("avoid", "rng")
    draws = True

    def legalise(self, slot: Slot, state: BatchState) -> np.ndarray:
        bits = WindowBits.of(state)
        free = ~(bits.stop | bits.avoided(state))
        intent = state.intent
        target = np.take(bits.geometry.moves, intent)
        blocked = ((intent != 0) & ((free & target) == 0)).nonzero()[0]  # STAY is legal
        moves = intent.copy()
        if blocked.size == 0:
            return moves
        open_steps = ((free[blocked, None] & bits.geometry.steps) != 0) @ _BIT
        case = intent[blocked] * 256 + open_steps
        count = np.take(_CLOSEST_COUNT, case)
        nth = np.zeros(blocked.size, dtype=np.int64)
        ties = (count > 1).nonzero()[0]  # the per-robot guard draws only here
        if ties.size:
            nth[ties] = state.integers(blocked[ties], count[ties])
        moves[blocked] = np.take(_CLOSEST, case * 8 + nth)  # STAY when nothing is open
        return moves
