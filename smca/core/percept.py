"""What a body senses in one cycle, in terms that know nothing of any particular world.

A world fills a :class:`Percept` for each robot each cycle. Cells are integer codes
with a legend of kind names, so agents are parameterised by name
(``SeekResource(kind="ore")``) and work in any world that uses that name.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from types import MappingProxyType
from typing import Any

import numpy as np

from smca.core.action import Move

BORDER = "border"
"""Kind name a world uses for cells outside its grid."""


@dataclass(frozen=True, slots=True)
class RadioReading:
    """The radio measurements of the previous slot, for worlds with a channel."""

    rssi_dbm: float
    sinr_db: float
    delivered: bool


@dataclass(frozen=True, slots=True)
class Percept:
    """One robot's view of the world in one cycle.

    Attributes:
        cycle: the world's cycle number (0 before the first step).
        position: (row, column) of the robot.
        heading: the direction of the robot's last move (never STAY).
        energy: current energy; ``energy_cap`` its maximum.
        diseased: whether the robot is ill.
        window: cell-kind codes of the square window centred on the robot,
            shape (2 * radius + 1, 2 * radius + 1).
        blocked: True where the body cannot step (blocking kinds, outside the world).
        robots: True where another robot stands.
        legend: kind name -> code used in ``window``.
        radius: the window's Chebyshev radius.
        score: value collected so far.
        radio: last slot's radio measurements, if the world has a radio.
        extras: anything else a world wants to tell its minds.
    """

    cycle: int
    position: tuple[int, int]
    heading: Move
    energy: float
    energy_cap: float
    diseased: bool
    window: np.ndarray
    blocked: np.ndarray
    robots: np.ndarray
    legend: Mapping[str, int]
    radius: int
    score: float = 0.0
    radio: RadioReading | None = None
    extras: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    _counts: list[int] | None = field(default=None, init=False, repr=False, compare=False)
    """Cells of each code in ``window``, counted on first use (agents ask many kinds)."""

    def code(self, kind: str) -> int:
        """The cell code of ``kind``, or -1 when this world has no such kind."""
        return self.legend.get(kind, -1)

    def __copy__(self) -> Percept:
        return self

    def __deepcopy__(self, memo: dict[int, Any]) -> Percept:
        """A percept is a value nothing changes: a copy of one is the percept itself."""
        return self

    def kind_at(self, dr: int, dc: int) -> str:
        """Name of the kind at offset (dr, dc) from the robot."""
        radius = self.radius
        code = int(self.window[radius + dr, radius + dc])
        name = kind_names(self.legend).get(code)
        if name is None:
            raise KeyError(f"cell code {code} has no name in the legend")
        return name

    def is_free(self, dr: int, dc: int) -> bool:
        """Whether the robot could step to offset (dr, dc): in view, not blocked, no robot."""
        r, c = self.radius + dr, self.radius + dc
        size = self.window.shape[0]
        if not (0 <= r < size and 0 <= c < size):
            return False
        return not (self.blocked[r, c] or self.robots[r, c])

    def offsets_of(self, kind: str) -> np.ndarray:
        """(k, 2) offsets from the robot of every visible cell of ``kind``, row-major."""
        if not self.count(kind):
            return np.empty((0, 2), dtype=np.intp)
        code, table = self.code(kind), window_offsets(self.radius)
        if len(table) != self.window.size:  # not the square window of radius: scan it
            return np.argwhere(self.window == code) - self.radius
        return table[(self.window.reshape(-1) == code).nonzero()[0]]

    def sees(self, kind: str) -> bool:
        """Whether any cell of ``kind`` is in view."""
        return self.count(kind) > 0

    def count(self, kind: str) -> int:
        """How many visible cells hold ``kind``."""
        code = self.legend.get(kind, -1)
        if code < 0:
            return 0
        try:
            counts = self._counts
        except AttributeError:  # a view of a batch row that has not counted yet
            counts = None
        if counts is None:
            window = self.window.reshape(-1)
            try:
                counts = np.bincount(window).tolist()
            except (TypeError, ValueError):  # not a world's codes (floats, negatives)
                return int(np.count_nonzero(window == code))
            object.__setattr__(self, "_counts", counts)
        return counts[code] if code < len(counts) else 0

    @property
    def energy_fraction(self) -> float:
        return self.energy / self.energy_cap if self.energy_cap > 0 else 0.0


@lru_cache(maxsize=16)
def window_offsets(radius: int) -> np.ndarray:
    """(w * w, 2) offset from the robot of each cell of a window of ``radius``, in the
    row-major order of ``window.reshape(-1)`` (read-only, shared)."""
    side = 2 * radius + 1
    grid = np.indices((side, side)).reshape(2, -1).T - radius
    grid.setflags(write=False)
    return grid


_NAMES: dict[int, tuple[Mapping[str, int], dict[int, str]]] = {}


def kind_names(legend: Mapping[str, int]) -> dict[int, str]:
    """Code -> kind name of ``legend`` (the first name of a code), kept per read-only
    legend: a world hands every percept the same one."""
    known = _NAMES.get(id(legend))
    if known is not None and known[0] is legend:
        return known[1]
    names: dict[int, str] = {}
    for name, code in legend.items():
        names.setdefault(code, name)
    if not isinstance(legend, MappingProxyType):  # a dict may change: not kept
        return names
    if len(_NAMES) > 64:
        _NAMES.clear()
    _NAMES[id(legend)] = (legend, names)
    return names
