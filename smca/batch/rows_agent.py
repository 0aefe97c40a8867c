"""Agents written rows-first: one implementation, fast in batch and exact alone.

A :class:`RowsAgent` decides many robots at once in :meth:`RowsAgent.propose_rows`; its
per-robot ``propose`` is the one-row case of the same method, so it needs no twin and
decides alone exactly as in batch, by construction. Subclass it instead of writing an
agent and its :class:`~smca.batch.contract.BatchKernel` when the agent decides from the
percept, its own parameters and the robot's generator (what a twin may read)::

    class Disperse(RowsAgent):
        level = "reflexive"

        def propose_rows(self, batch, rows, state):
            crowded = rows[batch.robots[rows].sum(axis=(1, 2)) >= 3]
            state.decide(crowded, ...)  # one move code per row decided
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from typing import ClassVar

import numpy as np

from smca.batch.contract import BatchKernel, Slot, twin_of
from smca.batch.percepts import PerceptBatch, RowPercept, batch_from_percepts
from smca.batch.state import BatchState, Generators
from smca.core.action import Move
from smca.core.agent import Agent, MindState, Proposal
from smca.core.errors import MindError
from smca.core.percept import Percept, kind_names


class RowsAgent(Agent):
    """An agent that decides rows of a :class:`PerceptBatch` at once.

    :meth:`propose_rows` decides any of ``rows`` (all of them pending, none decided by a
    higher agent yet) with ``state.decide(rows, moves)``, may add cell codes to their
    avoid sets with ``state.avoid(codes, rows)``, and draws, where it must, from
    ``state.uniforms(rows)``, ``state.integers(rows, n)`` or ``state.generators(rows)``
    (each robot's own generator, as ``rng.random()`` and ``rng.integers(n)`` draw).
    It reads nothing of the mind state but that: what differs from one agent of the class
    to another is :meth:`rows_key`, by default every attribute of the agent. It acts on
    its own initiative; chosen by a higher layer (``state.delegated``) it decides as
    usual, robot by robot.
    """

    reason: ClassVar[str] = "decided rows-first"
    """The reason its proposals give (in the per-robot path's trace)."""

    def propose_rows(self, batch: PerceptBatch, rows: np.ndarray, state: BatchState) -> None:
        """Decide any of ``rows`` of ``batch`` through ``state``."""
        raise NotImplementedError(f"{type(self).__name__} must override propose_rows()")

    def rows_key(self) -> Hashable:
        """What agents of this class must share to decide rows together: their
        attributes (override it for attributes that cannot be hashed)."""
        try:
            key = tuple(sorted(vars(self).items()))
            hash(key)
        except TypeError:
            raise MindError(
                f"{type(self).__name__}: an attribute cannot be hashed; define rows_key() "
                f"to say what may differ between two of its agents"
            ) from None
        return key

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        """The one-row case of :meth:`propose_rows`."""
        if isinstance(percept, RowPercept):
            batch, row = percept._batch, percept._row
        else:
            batch, row = batch_from_percepts([percept]), 0
        one = BatchState(batch, Generators([state.rng]), np.zeros(len(batch), dtype=np.int64))
        self.propose_rows(batch, np.array([row]), one)
        avoided = one.avoided_by(row)
        if avoided:
            names = kind_names(batch.legend)
            state.avoid.update(names[code] for code in sorted(avoided) if code in names)
        if one.pending[row]:
            return None
        return Proposal.act(Move(int(one.intent[row])), self.reason)


class _Keyed:
    """One :meth:`RowsAgent.rows_key` and the first agent that has it: agents with
    equal keys decide alike, so the first decides for all of their rows."""

    __slots__ = ("agent", "key")

    def __init__(self, key: Hashable, agent: RowsAgent) -> None:
        self.key, self.agent = key, agent

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _Keyed) and other.key == self.key

    def __hash__(self) -> int:
        return hash(self.key)


@twin_of(RowsAgent)
class RowsKernel(BatchKernel):
    """The twin of every :class:`RowsAgent`: its own :meth:`RowsAgent.propose_rows`."""

    reads = ("rng",)
    writes = ("avoid",)
    draws = True

    def parameters(self, agent: RowsAgent) -> Hashable:
        return _Keyed((type(agent), agent.rows_key()), agent)

    def propose(self, slots: Sequence[Slot], state: BatchState) -> None:
        for slot in slots:  # consecutive rows-first agents, asked in order
            rows = state.pending.nonzero()[0]
            if rows.size == 0:
                return
            if slot.uniform:
                slot.values[0].agent.propose_rows(state.batch, rows, state)
                continue
            ids = slot.ids[rows]
            for value, keyed in enumerate(slot.values):
                mine = rows[ids == value]
                if mine.size:
                    keyed.agent.propose_rows(state.batch, mine, state)
