"""Deciding for many robots at once: the batch twin of the ADS cycle.

A world with many robots can hand their percepts over as one :class:`PerceptBatch` (the
fields of :class:`~smca.core.percept.Percept` with a leading robot axis). Minds that share
one structure are then decided together: every agent with a vectorised twin (a
:class:`BatchKernel`) decides with numpy over robots, and every agent without one is asked
robot by robot at its place in the Additive Dominating Structure, with that robot's
percept and mind state (:mod:`smca.batch.rows`). Both ways choose the same moves:
each kernel reproduces its agent's per-robot code, tie-breaks included, every random
draw comes from the robot's own ``mind.state.rng`` in the per-robot order, and a robot
whose cycle the kernels cannot follow (a delegation, say) finishes it robot by robot.

The standard reflexive and reactive agents have twins. A user's subclass that replaces
a method its kernel mirrors (``propose``, ``perceive``, ...) has none: it costs one call
per robot and cycle, not the whole mind's speed.

Decided one by one, always: minds that override ``decide``, record traces, hold an agent
that reads the trace (``reads_trace``) or a guard without a twin. What a batch decision
leaves out: it records no :class:`~smca.core.trace.CycleTrace` (``last_trace`` stays
``None``), and between cycles the per-cycle blackboard of a robot decided in batch holds
what its agents without a twin saw, not what its twins' agents would have written.

Rows never meet: a row's decision depends on its own percept, its mind and its
generator alone, so the rows of one batch may come from different worlds (the minds of
several worlds in one :class:`BatchMinds`, ``which`` naming each row's mind).

At a hundred rows numpy's fixed cost per call outweighs the work, so the kernels pick
the cheaper spelling where two are equal (``mask.nonzero()[0]`` for ``np.flatnonzero``,
``np.take`` for fancy indexing of 1-D tables).
"""

from __future__ import annotations

import warnings
from collections import Counter
from collections.abc import Iterator, Sequence
from contextlib import contextmanager

import numpy as np

from smca.batch.group import MindGroup
from smca.batch.percepts import PerceptBatch
from smca.batch.plan import groups_of
from smca.batch.shadow import compare, copies, shadow_by_default
from smca.batch.state import BatchDecision
from smca.core.action import Action
from smca.core.mind import Mind


class BatchWarning(UserWarning):
    """Some minds asked to decide in batch are decided robot by robot, and why."""


class BatchMinds:
    """Minds compiled for batch decisions: grouped by structure once, decided per batch.

    Minds of one structure form a group, decided with numpy over its robots (agents
    without a twin asked robot by robot inside it); the others (see :attr:`reasons`, and
    rows whose window the twins cannot handle) are decided one by one. The grouping is
    fixed when this is built; the agents' parameters (and the ``propose`` of agents
    without a twin), the decision costs and each mind's state and generator
    (``state.rng``) are read then and again on :meth:`refresh`, which a host
    calls whenever someone else may have changed them (e.g. after a user's per-cycle
    hook, which may even reset a mind). Parameters a proposal changes (``adjust``) are
    read again by the batch itself.

    ``shadow=True`` (default: the environment variable ``SMCA_BATCH_SHADOW``) runs the
    reference beside every decision and raises
    :class:`~smca.batch.shadow.ShadowMismatch` at the first difference
    (:mod:`smca.batch.shadow`).
    """

    def __init__(self, minds: Sequence[Mind], *, shadow: bool | None = None) -> None:
        self.minds = list(minds)
        self.shadow = shadow_by_default() if shadow is None else bool(shadow)
        indices, self.reasons = groups_of(self.minds)
        """Mind index -> why it is decided one by one."""
        self.group_of = np.full(len(self.minds), -1, dtype=np.int64)
        self.member_of = np.zeros(len(self.minds), dtype=np.int64)
        self.groups: list[MindGroup] = []
        for g, members in enumerate(indices):
            self.groups.append(MindGroup([self.minds[i] for i in members]))
            self.group_of[members] = g
            self.member_of[members] = np.arange(len(members))

    @property
    def batched(self) -> np.ndarray:
        """(n,) True for the minds that decide in batch."""
        return self.group_of >= 0

    def explain(self) -> str | None:
        """One line on the minds decided one by one and why, or ``None`` when all batch."""
        if not self.reasons:
            return None
        by_reason: dict[str, list[int]] = {}
        for i, reason in self.reasons.items():
            by_reason.setdefault(reason, []).append(i)
        parts = [
            f"{len(ids)} ({self.minds[ids[0]].name!r}{', ...' if len(ids) > 1 else ''}): {reason}"
            for reason, ids in by_reason.items()
        ]
        return (
            f"{len(self.reasons)} of {len(self.minds)} minds are decided robot by robot: "
            + "; ".join(parts)
        )

    def warn(self, stacklevel: int = 2) -> None:
        """Issue one :class:`BatchWarning` naming why minds are decided one by one."""
        message = self.explain()
        if message is not None:
            warnings.warn(message, BatchWarning, stacklevel=stacklevel + 1)

    def refresh(self) -> None:
        """Read the agents' parameters and the minds' decision costs again."""
        for group in self.groups:
            group.refresh()

    @contextmanager
    def drawing_ahead(self) -> Iterator[None]:
        """Draw the words of large groups' generators ahead for the ``with`` block
        (:mod:`smca.batch.ahead`), and settle every generator when it ends.

        For a host that runs cycles with nobody else between them: inside the block a
        mind's ``state.rng`` may be ahead of its draws until :meth:`settle` gives its
        words back, so the host settles a robot before its mind hears of anything
        (``end``). Not in shadow mode, not for groups that ask some agent robot by robot
        (that agent draws from ``state.rng`` itself), and not for a group with a
        generator that another mind draws from too."""
        held = []
        if not self.shadow:
            uses = Counter(
                id(self.minds[i].state.rng.bit_generator) for i in self.reasons
            )  # the minds decided one by one, then every group's
            for group in self.groups:
                uses.update(map(id, group.members.generators.bit_generators))
            for group in self.groups:
                generators = group.members.generators
                own = all(uses[id(bits)] == 1 for bits in generators.bit_generators)
                if own and not group.plan.mixed and generators.hold():
                    held.append(group)
        try:
            yield
        finally:
            for group in held:
                group.members.generators.release()

    def settle(self, minds: Sequence[int] | None = None) -> None:
        """Put the generators of ``minds`` (indices; all) where their draws leave them."""
        if minds is None:
            for group in self.groups:
                group.members.generators.settle()
            return
        which = np.asarray(minds, dtype=np.int64)
        groups = self.group_of[which]
        for g in np.unique(groups[groups >= 0]).tolist():
            members = self.member_of[which[groups == g]]
            self.groups[g].members.generators.settle(members)

    def decide(self, batch: PerceptBatch, which: np.ndarray | None = None) -> BatchDecision:
        """Decide every row of ``batch``; row ``j`` belongs to ``self.minds[which[j]]``
        (default ``batch.index``)."""
        which = batch.index if which is None else np.asarray(which, dtype=np.int64)
        if which.shape != (len(batch),):
            raise ValueError(f"which needs one mind index per row ({len(batch)})")
        if not self.shadow:
            return self._decide(batch, which)
        indices = list(dict.fromkeys(which.tolist()))
        reference = dict(zip(indices, copies([self.minds[i] for i in indices]), strict=True))
        decision = self._decide(batch, which)
        groups = self.group_of[which]
        asks = np.array([g < 0 or self.groups[g].plan.mixed for g in groups.tolist()], dtype=bool)
        compare(batch, which, decision, self.minds, reference, asks)
        return decision

    def _decide(self, batch: PerceptBatch, which: np.ndarray) -> BatchDecision:
        moves = np.zeros(len(batch), dtype=np.int64)
        costs = np.zeros(len(batch))
        actions: dict[int, Action] = {}
        groups = self.group_of[which]
        for g, group in enumerate(self.groups):
            rows = (groups == g).nonzero()[0]
            if rows.size == 0:
                continue
            if not group.supports(batch):
                groups[rows] = -1
                continue
            whole = rows.size == len(batch)
            sub = batch if whole else batch.rows(rows)
            moves[rows], costs[rows], decided = group.decide(sub, self.member_of[which[rows]])
            for row, action in decided.items():
                actions[row if whole else int(rows[row])] = action
        for row in (groups < 0).nonzero()[0].tolist():
            action = self.minds[which[row]].decide(batch.percept(row))
            moves[row], costs[row] = action.move, action.decision_cost
            actions[row] = action
        return BatchDecision(moves, costs, actions)


def decide_batch(minds: Sequence[Mind], batch: PerceptBatch) -> tuple[np.ndarray, np.ndarray]:
    """Moves and decision costs for ``batch``, row ``j`` decided by ``minds[j]``.

    A one-off convenience; a host deciding every cycle builds :class:`BatchMinds` once.
    """
    decision = BatchMinds(minds).decide(batch, np.arange(len(minds)))
    return decision.moves, decision.decision_costs
