"""The percepts of many robots as arrays over robots, and a cheap view of one of them.

A world with many robots hands its minds one :class:`PerceptBatch` per window radius.
Agents that decide robot by robot still see a :class:`~smca.core.percept.Percept`:
:meth:`PerceptBatch.percept` gives a :class:`RowPercept`, which reads each field from
the batch when it is asked for, so asking one robot's agent costs a few hundred
nanoseconds instead of the microseconds it takes to fill every field of a new percept.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from itertools import repeat
from types import MappingProxyType
from typing import Any

import numpy as np

from smca.core.action import MOVES, Move
from smca.core.percept import Percept


@dataclass(frozen=True, eq=False)
class PerceptBatch:
    """The percepts of ``m`` robots that share one window radius, as arrays over robots.

    Row ``j`` holds what :class:`Percept` would hold for robot ``index[j]``; ``extras``
    maps a name to an (m,) array (``percept(j).extras`` holds its ``j``-th item and
    ``robot``).
    """

    cycle: int
    index: np.ndarray
    """(m,) robot numbers, one per row."""
    positions: np.ndarray
    """(m, 2) row, column."""
    headings: np.ndarray
    """(m,) move codes of the last move (never STAY)."""
    energy: np.ndarray
    energy_cap: np.ndarray
    diseased: np.ndarray
    windows: np.ndarray
    """(m, w, w) cell-kind codes, w = 2 * radius + 1."""
    blocked: np.ndarray
    """(m, w, w) True where a body cannot step."""
    robots: np.ndarray
    """(m, w, w) True where another robot stands."""
    legend: Mapping[str, int]
    radius: int
    score: np.ndarray | None = None
    extras: Mapping[str, np.ndarray] = field(default_factory=lambda: MappingProxyType({}))

    def __len__(self) -> int:
        return len(self.index)

    def code(self, kind: str) -> int:
        """The cell code of ``kind``, or -1 when the legend has no such kind."""
        return self.legend.get(kind, -1)

    @property
    def codes(self) -> int:
        """One more than the largest code in the legend."""
        return max(self.legend.values(), default=-1) + 1

    def percept(self, row: int) -> Percept:
        """The :class:`Percept` of row ``row``, as the world would have built it (a
        :class:`RowPercept` that reads the batch on demand)."""
        return row_view(self, row)

    def percepts(self) -> list[Percept]:
        return [self.percept(row) for row in range(len(self))]

    def rows(self, rows: np.ndarray) -> PerceptBatch:
        """The sub-batch of ``rows``."""
        return PerceptBatch(
            cycle=self.cycle,
            index=self.index[rows],
            positions=self.positions[rows],
            headings=self.headings[rows],
            energy=self.energy[rows],
            energy_cap=self.energy_cap[rows],
            diseased=self.diseased[rows],
            windows=self.windows[rows],
            blocked=self.blocked[rows],
            robots=self.robots[rows],
            legend=self.legend,
            radius=self.radius,
            score=None if self.score is None else self.score[rows],
            extras=MappingProxyType({k: v[rows] for k, v in self.extras.items()}),
        )


class RowPercept(Percept):
    """One row of a :class:`PerceptBatch` seen as a :class:`Percept`: each field is read
    from the batch when asked for. Like every percept it is immutable, and an agent may
    keep it: the batch's arrays are the world's copies for that cycle, which nothing
    changes, and each robot asked in a batch decision gets a view of its own.
    ``dataclasses.replace`` gives a plain :class:`Percept`; a copy is the view itself."""

    __slots__ = ("_batch", "_row")
    _batch: PerceptBatch
    _row: int

    def __new__(cls, *args: Any, **kwargs: Any) -> Percept:  # type: ignore[misc]
        # Only copies and dataclasses.replace call the class: they get a plain Percept.
        return Percept(*args, **kwargs)

    def __reduce__(self) -> tuple[type[Percept], tuple[Any, ...]]:
        return Percept, tuple(getattr(self, f) for f in _FIELDS)

    @property
    def cycle(self) -> int:  # type: ignore[override]
        return self._batch.cycle

    @property
    def position(self) -> tuple[int, int]:  # type: ignore[override]
        batch, row = self._batch, self._row
        r, c = batch.positions[row].tolist()
        return r, c

    @property
    def heading(self) -> Move:  # type: ignore[override]
        batch, row = self._batch, self._row
        return MOVES[batch.headings[row]]

    @property
    def energy(self) -> float:  # type: ignore[override]
        batch, row = self._batch, self._row
        return float(batch.energy[row])

    @property
    def energy_cap(self) -> float:  # type: ignore[override]
        batch, row = self._batch, self._row
        return float(batch.energy_cap[row])

    @property
    def diseased(self) -> bool:  # type: ignore[override]
        batch, row = self._batch, self._row
        return bool(batch.diseased[row])

    @property
    def window(self) -> np.ndarray:  # type: ignore[override]
        batch, row = self._batch, self._row
        return batch.windows[row]

    @property
    def blocked(self) -> np.ndarray:  # type: ignore[override]
        batch, row = self._batch, self._row
        return batch.blocked[row]

    @property
    def robots(self) -> np.ndarray:  # type: ignore[override]
        batch, row = self._batch, self._row
        return batch.robots[row]

    @property
    def legend(self) -> Mapping[str, int]:  # type: ignore[override]
        return self._batch.legend

    @property
    def radius(self) -> int:  # type: ignore[override]
        return self._batch.radius

    @property
    def score(self) -> float:  # type: ignore[override]
        batch, row = self._batch, self._row
        return 0.0 if batch.score is None else float(batch.score[row])

    @property
    def radio(self) -> None:  # type: ignore[override]
        return None

    @property
    def extras(self) -> Mapping[str, Any]:  # type: ignore[override]
        batch, row = self._batch, self._row
        extras = {"robot": int(batch.index[row])}
        extras.update({name: values[row].item() for name, values in batch.extras.items()})
        return MappingProxyType(extras)


_FIELDS = tuple(f for f in Percept.__dataclass_fields__ if not f.startswith("_"))
_new = object.__new__
# The slots themselves: the view stays frozen to everyone else.
_set_batch = RowPercept.__dict__["_batch"].__set__
_set_row = RowPercept.__dict__["_row"].__set__


def row_view(batch: PerceptBatch, row: int) -> RowPercept:
    """The :class:`RowPercept` of row ``row`` of ``batch``."""
    view = _new(RowPercept)
    _set_batch(view, batch)
    _set_row(view, row)
    return view


def row_views(batch: PerceptBatch, rows: Sequence[int]) -> list[RowPercept]:
    """The views of ``rows`` of ``batch``, made in loops that run in C (a batch makes
    one per robot asked)."""
    views = list(map(_new, repeat(RowPercept, len(rows))))
    deque(map(_set_batch, views, repeat(batch)), maxlen=0)
    deque(map(_set_row, views, rows), maxlen=0)
    return views


def batch_from_percepts(percepts: Sequence[Percept]) -> PerceptBatch:
    """The :class:`PerceptBatch` of ``percepts`` (one radius, one legend),
    row ``j`` robot ``j`` unless its extras name another: what a world would hand minds
    that decide in batch."""
    if not percepts:
        raise ValueError("a batch needs at least one percept")
    first = percepts[0]
    if any(p.radius != first.radius or dict(p.legend) != dict(first.legend) for p in percepts):
        raise ValueError("the percepts of one batch share one radius and one legend")
    index = [p.extras.get("robot", row) for row, p in enumerate(percepts)]
    names = set(first.extras).intersection(*(p.extras for p in percepts)) - {"robot"}
    extras = {name: np.array([p.extras[name] for p in percepts]) for name in sorted(names)}
    return PerceptBatch(
        cycle=first.cycle,
        index=np.array(index, dtype=np.int64),
        positions=np.array([p.position for p in percepts], dtype=np.int64),
        headings=np.array([p.heading for p in percepts], dtype=np.int64),
        energy=np.array([p.energy for p in percepts], dtype=float),
        energy_cap=np.array([p.energy_cap for p in percepts], dtype=float),
        diseased=np.array([p.diseased for p in percepts], dtype=bool),
        windows=np.stack([p.window for p in percepts]),
        blocked=np.stack([p.blocked for p in percepts]),
        robots=np.stack([p.robots for p in percepts]),
        legend=first.legend,
        radius=first.radius,
        score=np.array([p.score for p in percepts], dtype=float),
        extras=MappingProxyType(extras),
    )
