"""The blackboard of one batch decision: which rows are still pending, what each intends,
what each avoids, and the robots' own generators."""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from smca.batch.percepts import PerceptBatch
    from smca.core.mind import Mind

_RANDOM_RAW = np.random.PCG64.random_raw


class Generators:
    """The generators of a group's minds, looked up once (``state.rng`` chases three
    pointers per robot, every cycle, otherwise)."""

    def __init__(self, minds: Sequence[Mind]) -> None:
        self.generators = [mind.state.rng for mind in minds]
        self.bit_generators = [rng.bit_generator for rng in self.generators]
        # PCG64's random() is (next 64 bits >> 11) / 2**53: read the raw words directly.
        self.raw_doubles = all(type(bits) is np.random.PCG64 for bits in self.bit_generators)


class BatchState:
    """The blackboard of one batch decision: the batch twin of :class:`MindState`.

    ``pending`` marks the rows no layer has decided yet; ``intent`` the step chosen for
    the decided ones; :meth:`avoid` collects the kinds each robot's guard treats as
    blocked (the per-robot ``state.avoid``); ``scratch`` caches shared work (bit planes,
    path layers) for this decision. Row ``j`` is decided by ``minds[members[j]]``
    (``minds[j]`` without ``members``).
    """

    def __init__(
        self,
        batch: PerceptBatch,
        minds: Sequence[Mind],
        members: np.ndarray | None = None,
        generators: Generators | None = None,
    ) -> None:
        m = len(batch)
        self.batch = batch
        self.rows = m
        self._minds = minds
        self._members = np.arange(m) if members is None else members
        self._generators = generators
        self.pending = np.ones(m, dtype=bool)
        self.intent = np.zeros(m, dtype=np.int64)
        self.avoided_everywhere: set[int] = set()
        """Codes every row avoids."""
        self.avoided_by_rows: list[tuple[np.ndarray, frozenset[int]]] = []
        """(rows, codes) pairs: codes only those rows avoid."""
        self.scratch: dict[Hashable, Any] = {}

    def mind(self, row: int) -> Mind:
        return self._minds[self._members[row]]

    def generators(self, rows: np.ndarray) -> list[np.random.Generator]:
        """The generators (``state.rng``) of the minds deciding ``rows``, the ones the
        per-robot path would draw from."""
        members = self._members[rows].tolist()
        if self._generators is not None:
            known = self._generators.generators
            return [known[i] for i in members]
        minds = self._minds
        return [minds[i].state.rng for i in members]

    def uniforms(self, rows: np.ndarray) -> np.ndarray:
        """One ``rng.random()`` from the generator of each of ``rows``, in row order."""
        if self._generators is not None and self._generators.raw_doubles:
            known = self._generators.bit_generators
            members = self._members[rows].tolist()
            raw = np.fromiter(map(_RANDOM_RAW, map(known.__getitem__, members)), np.uint64)
            return (raw >> np.uint64(11)).astype(float) * 2.0**-53
        return np.array([rng.random() for rng in self.generators(rows)], dtype=float)

    def decide(self, rows: np.ndarray, moves: np.ndarray) -> None:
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
