"""The blackboard of one batch decision: which rows are still pending, what each intends,
what each avoids, and the robots' own generators."""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Sequence
from typing import TYPE_CHECKING, Any, NamedTuple, NoReturn

import numpy as np

from smca.batch.draws import integers
from smca.core.action import Action
from smca.core.errors import MindError

if TYPE_CHECKING:
    from smca.batch.ahead import WordsAhead
    from smca.batch.percepts import PerceptBatch

_RANDOM_RAW = np.random.PCG64.random_raw


AHEAD_MIN = 200
"""Generators a group needs before :meth:`Generators.hold` draws their words ahead:
below it, a Python call per robot costs less than the numpy passes over the rows."""


class Generators:
    """The robots' generators (their minds' ``state.rng``), looked up once: reaching
    ``mind.state.rng`` chases three pointers per robot, every cycle, otherwise.

    While held (:meth:`hold`), PCG64 generators draw their words ahead
    (:class:`~smca.batch.ahead.WordsAhead`); :meth:`settle` puts members' generators
    back where their draws leave them, :meth:`release` all of them."""

    def __init__(self, generators: Sequence[np.random.Generator]) -> None:
        self.generators = list(generators)
        self.bit_generators = [rng.bit_generator for rng in self.generators]
        # PCG64's random() is (next 64 bits >> 11) / 2**53: read the raw words directly.
        self.raw_doubles = all(type(bits) is np.random.PCG64 for bits in self.bit_generators)
        self.ahead: WordsAhead | None = None

    def hold(self) -> bool:
        """Draw the words of PCG64 generators ahead from now on (if there are at least
        :data:`AHEAD_MIN` of them and distinct); returns whether they are held."""
        bits = self.bit_generators
        if self.ahead is None and self.raw_doubles and len(bits) >= AHEAD_MIN:
            if len({id(b) for b in bits}) == len(bits):
                from smca.batch.ahead import WordsAhead

                self.ahead = WordsAhead(bits)
        return self.ahead is not None

    def settle(self, members: np.ndarray | None = None) -> None:
        """Put the generators of ``members`` (all) where their draws leave them."""
        if self.ahead is not None:
            self.ahead.settle(members)

    def release(self) -> None:
        """Settle every generator and stop drawing ahead."""
        if self.ahead is not None:
            self.ahead.settle()
            self.ahead = None


class BatchState:
    """The blackboard of one batch decision: the batch twin of :class:`MindState`.

    ``pending`` marks the rows no layer has decided yet; ``intent`` the step chosen for
    the decided ones; :meth:`avoid` collects the kinds each robot's guard treats as
    blocked (the per-robot ``state.avoid``); ``scratch`` caches shared work (bit planes,
    path layers) for this decision. Row ``j`` draws from ``generators[members[j]]``
    (``generators[j]`` without ``members``).

    Rows never meet: what a kernel decides for one row depends on that row alone (its
    percept, its agent's parameters, its generator), so rows of different worlds may
    share a batch.
    """

    def __init__(
        self,
        batch: PerceptBatch,
        generators: Generators,
        members: np.ndarray | None = None,
    ) -> None:
        m = len(batch)
        self.batch = batch
        self.rows = m
        self.members = np.arange(m) if members is None else members
        """Row ``j`` is robot ``members[j]`` of the group deciding."""
        self._generators = generators
        self.pending = np.ones(m, dtype=bool)
        self.intent = np.zeros(m, dtype=np.int64)
        self.avoided_everywhere: set[int] = set()
        """Codes every row avoids."""
        self.avoided_by_rows: list[tuple[np.ndarray, frozenset[int]]] = []
        """(rows, codes) pairs: codes only those rows avoid."""
        self.scratch: dict[Hashable, Any] = {}

    def generators(self, rows: np.ndarray) -> list[np.random.Generator]:
        """The generators (``state.rng``) of the robots of ``rows``, the ones the
        per-robot path would draw from (words drawn ahead given back first)."""
        members = self.members[rows]
        self._generators.settle(members)
        known = self._generators.generators
        return [known[i] for i in members.tolist()]

    def uniforms(self, rows: np.ndarray) -> np.ndarray:
        """One ``rng.random()`` from the generator of each of ``rows``, in row order."""
        ahead = self._generators.ahead
        if ahead is not None:
            return ahead.random(self.members[rows])
        if self._generators.raw_doubles:
            known = self._generators.bit_generators
            members = self.members[rows].tolist()
            raw = np.fromiter(map(_RANDOM_RAW, map(known.__getitem__, members)), np.uint64)
            return (raw >> np.uint64(11)).astype(float) * 2.0**-53
        return np.array([rng.random() for rng in self.generators(rows)], dtype=float)

    def integers(self, rows: np.ndarray, bounds: int | np.ndarray) -> np.ndarray:
        """One ``rng.integers(n)`` from the generator of each of ``rows``, in row order,
        for one bound ``n`` or one per row (each ``1 <= n < 2**32``)."""
        members = self.members[rows]
        each = np.broadcast_to(np.asarray(bounds, dtype=np.int64), members.shape)
        ahead = self._generators.ahead
        if ahead is not None:
            return ahead.integers(members, each)
        return np.array(integers(self.generators(rows), each.tolist()), dtype=np.int64)

    def decide(self, rows: np.ndarray | int, moves: np.ndarray | int) -> None:
        """Fix the intended step of ``rows`` (a mask or indices of pending rows)."""
        self.intent[rows] = moves
        self.pending[rows] = False

    def avoid(self, codes: Iterable[int], rows: np.ndarray | None = None) -> None:
        """Add cell codes to the avoid set of ``rows`` (a mask or indices; all rows)."""
        codes = frozenset(codes) - self.avoided_everywhere
        if not codes:
            return
        if rows is None:
            self.avoided_everywhere |= codes
        else:
            self.avoided_by_rows.append((rows, codes))

    def avoid_codes(self, kinds: Iterable[str]) -> list[int]:
        """The codes of ``kinds`` in this batch's legend (unknown kinds left out)."""
        codes = (self.batch.code(kind) for kind in kinds)
        return [code for code in codes if code >= 0]

    def avoided_by(self, row: int) -> frozenset[int]:
        """The codes row ``row`` avoids so far."""
        codes = set(self.avoided_everywhere)
        for rows, extra in self.avoided_by_rows:
            if rows.dtype == bool and rows[row] or rows.dtype != bool and row in rows:
                codes |= extra
        return frozenset(codes)


class BatchDecision(NamedTuple):
    """What :meth:`BatchMinds.decide` chose for a batch, row by row."""

    moves: np.ndarray
    """(m,) move codes."""
    decision_costs: np.ndarray
    """(m,) energy each mind spent deciding."""
    actions: dict[int, Action]
    """The full :class:`Action` of the rows decided one by one, or that asked the body
    for something (a new perception radius, a power level)."""


class NoTrace:
    """What ``state.last_trace`` holds after a cycle decided in batch, which keeps no
    trace: using it (anything but ``is``) says so."""

    __slots__ = ()

    def _refuse(self, *args: Any) -> NoReturn:
        raise MindError(
            "state.last_trace: deciding in batch keeps no decision trace; give the agent "
            "class that reads it reads_trace = True (its minds are then decided robot by "
            "robot) or decide with batch=False"
        )

    def __getattr__(self, name: str) -> NoReturn:
        self._refuse()

    __bool__ = __iter__ = __len__ = __str__ = _refuse

    def __repr__(self) -> str:
        return "NO_TRACE"

    def __copy__(self) -> NoTrace:
        return self

    def __deepcopy__(self, memo: dict[int, Any]) -> NoTrace:
        return self

    def __reduce__(self) -> str:
        return "NO_TRACE"


NO_TRACE = NoTrace()
