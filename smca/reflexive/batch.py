"""The reflexive agents' batch twins: boundary sense, wander and the collision guard,
deciding for many robots at once (see :mod:`smca.core.batch`).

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

import numpy as np

from smca.core import BORDER, COMPASS, Move
from smca.core.batch import BatchKernel, BatchState, PerceptBatch, Slot, register_kernel
from smca.reflexive.guard import CollisionGuard
from smca.reflexive.movement import MoveRelative, Wander
from smca.reflexive.senses import SenseBoundary

MAX_RADIUS = 3
"""Largest window radius whose (2r+1) x 8 bit plane fits a 64-bit word with room to spread."""
STRIDE = 8
TURNS = (-2, -1, 1, 2)
"""Wander's random turns, in the order of its ``rng.choice([-2, -1, 1, 2])``."""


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
    offsets: np.ndarray
    """(w * w, 2) row and column offset of each window cell, row-major."""


@lru_cache(maxsize=8)
def geometry(radius: int) -> Geometry:
    w = 2 * radius + 1

    def bit(r: int, c: int) -> int:
        return 1 << (STRIDE * r + c) if 0 <= r < w and 0 <= c < w else 0

    steps = [bit(radius + m.offset[0], radius + m.offset[1]) for m in COMPASS]
    full = sum(bit(r, c) for r in range(w) for c in range(w))
    offsets = np.array([(r - radius, c - radius) for r in range(w) for c in range(w)])
    return Geometry(
        radius=radius,
        full=np.uint64(full),
        centre=np.uint64(bit(radius, radius)),
        near=np.uint64(sum(steps)),
        steps=np.array(steps, dtype=np.uint64),
        offsets=offsets.reshape(-1, 2),
    )


def spread(cells: np.ndarray) -> np.ndarray:
    """Each set of cells grown by one step in all 8 directions (itself included)."""
    row = cells | (cells << 1) | (cells >> 1)
    return row | (row << STRIDE) | (row >> STRIDE)


def _pack(mask: np.ndarray) -> np.ndarray:
    """(m, 8, 8) booleans -> (m,) words, cell (r, c) at bit 8 r + c."""
    words = np.packbits(mask.reshape(-1), bitorder="little").view("<u8")
    return words.astype(np.uint64, copy=False)


class WindowBits:
    """The bit planes of one batch's windows, built on demand and shared by every kernel
    of one decision (``WindowBits.of(state)``)."""

    def __init__(self, batch: PerceptBatch) -> None:
        m, w = len(batch), 2 * batch.radius + 1
        self.geometry = geometry(batch.radius)
        signed = batch.windows.dtype.kind == "i"
        self._codes = np.full((m, STRIDE, STRIDE), -1, dtype=batch.windows.dtype if signed else int)
        self._codes[:, :w, :w] = batch.windows
        stop = np.zeros((m, STRIDE, STRIDE), dtype=bool)
        stop[:, :w, :w] = batch.blocked | batch.robots
        self.stop = _pack(stop)
        """Cells a body cannot step into: blocked or holding another robot."""
        self._planes: dict[int, np.ndarray] = {}
        self.zero = np.zeros(m, dtype=np.uint64)

    @staticmethod
    def of(state: BatchState) -> WindowBits:
        bits = state.scratch.get(WindowBits)
        if bits is None:
            bits = state.scratch[WindowBits] = WindowBits(state.batch)
        return bits

    def plane(self, code: int) -> np.ndarray:
        """(m,) the cells holding ``code`` (none for a negative code)."""
        if code < 0:
            return self.zero
        plane = self._planes.get(code)
        if plane is None:
            plane = self._planes[code] = _pack(self._codes == code)
        return plane

    def union(self, codes: Iterable[int]) -> np.ndarray:
        out = self.zero
        for code in codes:
            out = out | self.plane(code)
        return out

    def avoided(self, avoid: np.ndarray) -> np.ndarray:
        """(m,) the cells each row avoids, from an (m, codes) mask of avoided codes."""
        out = self.zero
        for code in np.flatnonzero(avoid.any(axis=0)).tolist():
            column = avoid[:, code]
            plane = self.plane(code)
            out = out | (plane if column.all() else np.where(column, plane, 0))
        return out


class WindowKernel(BatchKernel):
    """A kernel that works on :class:`WindowBits`: windows up to :data:`MAX_RADIUS`."""

    def supports(self, batch: PerceptBatch) -> bool:
        return batch.radius <= MAX_RADIUS


# -- senses -----------------------------------------------------------------------------

_TOWARD = np.zeros(9, dtype=np.int64)
for _move in COMPASS:
    _TOWARD[(_move.offset[0] + 1) * 3 + _move.offset[1] + 1] = _move.value


class SenseBoundaryKernel(WindowKernel):
    """Batch twin of :class:`SenseBoundary`: writes ``scratch["at_border"]`` (m,) and
    ``scratch["toward_middle"]`` (m,) move codes, 0 for none."""

    agent_class = SenseBoundary
    proposes = False
    perceives = True

    def perceive(self, slot: Slot, state: BatchState) -> None:
        batch = state.batch
        m = len(batch)
        border = batch.code(BORDER)
        if border < 0:
            state.scratch["at_border"] = np.zeros(m, dtype=bool)
            state.scratch["toward_middle"] = np.zeros(m, dtype=np.int64)
            return
        bits = WindowBits.of(state)
        at_border = (bits.plane(border) & bits.geometry.near) != 0
        # count, sum of row offsets, sum of column offsets of the visible border cells
        seen = (batch.windows == border).reshape(m, -1)
        sums = seen @ _moments(batch.radius)
        # The per-robot sense steps away from round(mean offset): a component is nonzero
        # exactly when |sum| > count / 2 (round half to even sends 0.5 to 0).
        away = -np.sign(sums[:, 1:]) * (2 * np.abs(sums[:, 1:]) > sums[:, :1])
        index = ((away[:, 0] + 1) * 3 + away[:, 1] + 1).astype(np.int64)
        state.scratch["at_border"] = at_border
        state.scratch["toward_middle"] = _TOWARD[index]


@lru_cache(maxsize=8)
def _moments(radius: int) -> np.ndarray:
    offsets = geometry(radius).offsets
    return np.column_stack([np.ones(len(offsets)), offsets]).astype(float)


# -- movement ---------------------------------------------------------------------------


class MoveRelativeKernel(BatchKernel):
    """Batch twin of the relative movers: on their own initiative they abstain."""

    agent_class = MoveRelative
    proposes = False


class WanderKernel(BatchKernel):
    """Batch twin of :class:`Wander`: keep heading, turn toward the middle at the border,
    else turn at random with the robot's own generator, drawn as the per-robot code does."""

    agent_class = Wander

    def parameters(self, agent: Wander) -> Hashable:
        return float(agent.turn_probability)

    def propose(self, slots: Sequence[Slot], state: BatchState) -> None:
        slot = slots[0]  # Wander always proposes: the first one decides every pending row
        rows = np.flatnonzero(state.pending)
        heading = state.batch.headings[rows].astype(np.int64)
        at_border = state.scratch.get("at_border")
        if at_border is not None:
            toward = state.scratch["toward_middle"][rows]
            turn_back = at_border[rows] & (toward != 0)
            heading = np.where(turn_back, toward, heading)
        else:
            turn_back = np.zeros(rows.size, dtype=bool)
        chance = slot.per_row(np.array(slot.values, dtype=float))[rows]
        free = np.flatnonzero(~turn_back)
        turns = np.zeros(rows.size, dtype=np.int64)
        minds = state.minds
        draws = zip(free.tolist(), rows[free].tolist(), chance[free].tolist(), strict=True)
        for k, row, p in draws:
            rng = minds[row].state.rng
            if rng.random() < p:
                turns[k] = TURNS[int(rng.integers(len(TURNS)))]
        heading = np.where(turns != 0, (heading - 1 + turns) % 8 + 1, heading)
        state.decide(rows, heading)


# -- the guard --------------------------------------------------------------------------

_TURN_DISTANCE = np.zeros((9, 8), dtype=np.int64)
for _a in Move:
    for _j, _b in enumerate(COMPASS):
        _diff = abs(_a.value - _b.value) % 8
        _TURN_DISTANCE[_a.value, _j] = min(_diff, 8 - _diff)


class CollisionGuardKernel(WindowKernel):
    """Batch twin of :class:`CollisionGuard`: an intended step into a blocked, occupied or
    avoided cell becomes the open step that turns least from it (ties drawn from the
    robot's generator); with no open step the robot stays."""

    agent_class = CollisionGuard
    mirrors = ("propose", "perceive", "legalise")
    proposes = False

    def legalise(self, slot: Slot, state: BatchState) -> np.ndarray:
        bits = WindowBits.of(state)
        steps = bits.geometry.steps
        free = ~(bits.stop | bits.avoided(state.avoid))
        open_steps = (free[:, None] & steps[None, :]) != 0
        intent = state.intent
        wanted = open_steps[np.arange(state.rows), (intent - 1) % 8]
        blocked = np.flatnonzero((intent != 0) & ~wanted)
        moves = intent.copy()
        if blocked.size == 0:
            return moves
        options = open_steps[blocked]
        distance = np.where(options, _TURN_DISTANCE[intent[blocked]], 9)
        closest = distance == distance.min(axis=1, keepdims=True)
        choice = closest.argmax(axis=1)
        count = closest.sum(axis=1)
        stuck = ~options.any(axis=1)
        minds = state.minds
        for k in np.flatnonzero((count > 1) & ~stuck).tolist():
            pick = int(minds[int(blocked[k])].state.rng.integers(int(count[k])))
            choice[k] = np.flatnonzero(closest[k])[pick]
        moves[blocked] = np.where(stuck, 0, choice + 1)
        return moves


for _kernel in (SenseBoundaryKernel, MoveRelativeKernel, WanderKernel, CollisionGuardKernel):
    register_kernel(_kernel())
