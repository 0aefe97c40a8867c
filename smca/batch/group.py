"""Minds of one structure, decided together: their agents' parameters, row slots and one
decision, which follows the group's plan (:mod:`smca.batch.plan`)."""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from operator import attrgetter

import numpy as np

from smca.batch.contract import BatchKernel, Slot
from smca.batch.members import Members
from smca.batch.percepts import PerceptBatch
from smca.batch.plan import compile_plan
from smca.batch.rows import RowAsker
from smca.batch.state import BatchState
from smca.collector import collector_paused
from smca.core.action import Action
from smca.core.mind import Mind

_DECISION_COSTS = attrgetter("decision_costs")


class MindGroup:
    """Minds of one structure: their plan, their agents' parameters by position, and
    their decision costs, read when built and on :meth:`refresh`."""

    def __init__(self, minds: Sequence[Mind]) -> None:
        self.members = Members(minds)
        self.minds = self.members.minds
        self.plan = compile_plan(self.minds[0])
        self._distinct_kernels = self.plan.distinct_kernels
        self._read()  # the members have just read their states and generators

    def refresh(self) -> None:
        """Read every agent's parameters, the minds' states, generators and decision
        costs again."""
        self.members.refresh()
        self._read()

    def _read(self) -> None:
        """Read every agent's parameters and the minds' decision costs."""
        kernels = self.plan.kernels
        self.values: list[tuple[Hashable, ...]] = []
        self._index: list[dict[Hashable, int]] = []
        self.ids = np.zeros((len(kernels), len(self.minds)), dtype=np.int64)
        for position, kernel in enumerate(kernels):
            if kernel is None or type(kernel).parameters is BatchKernel.parameters:
                seen: dict[Hashable, int] = {(): 0}
            else:
                # Each member's value, numbered in order of first appearance: C loops over
                # the members (a thousand minds are a thousand values a position).
                values = list(map(kernel.parameters, self.members.column(position)))
                seen = {value: i for i, value in enumerate(dict.fromkeys(values))}
                if len(seen) > 1:
                    self.ids[position] = list(map(seen.__getitem__, values))
            self._index.append(seen)
            self.values.append(tuple(seen))
        self._slots: tuple[np.ndarray, list[Slot | None], list[list[list[Slot]]]] | None = None
        self.costs: dict[str, float | np.ndarray] = {}
        by_mind = list(map(_DECISION_COSTS, self.minds))
        for tier in self.plan.tiers:
            level = [costs[tier.level] for costs in by_mind]
            first = level[0]
            if level.count(first) == len(level) and first == first:  # one value (not NaN)
                self.costs[tier.level] = float(first)
            else:
                self.costs[tier.level] = np.array(level, dtype=float)
        self.members.dirty.clear()

    def update(self, members: set[int]) -> None:
        """Read again the parameters of ``members``' agents (a proposal changed some)."""
        changed = False
        for position, kernel in enumerate(self.plan.kernels):
            if kernel is None or type(kernel).parameters is BatchKernel.parameters:
                continue
            seen = self._index[position]
            for member in members:
                value = kernel.parameters(self.members.agents[member][position])
                if value not in seen:
                    seen[value] = len(seen)
                    self.values[position] = tuple(seen)
                if self.ids[position, member] != seen[value]:
                    self.ids[position, member] = seen[value]
                    changed = True
        if changed:
            self._slots = None
        members.clear()

    def slots(self, members: np.ndarray) -> tuple[list[Slot | None], list[list[list[Slot]]]]:
        """Every kernel position's :class:`Slot` for rows ``members``, and those of each
        tier's kernel runs (the same lists while the members stay, so kernels may cache
        on them)."""
        cached = self._slots
        if cached is not None and np.array_equal(cached[0], members):
            return cached[1], cached[2]
        plan = self.plan
        # A position whose agents all share one value reads no ids: one row of zeros for
        # all of them, not a gather of every position's ids each time robots die.
        same = np.zeros(len(members), dtype=self.ids.dtype)
        same.setflags(write=False)
        slots: list[Slot | None] = [
            None
            if kernel is None
            else Slot(kernel, level, values, same if len(values) == 1 else self.ids[p, members])
            for p, (kernel, level, values) in enumerate(
                zip(plan.kernels, plan.levels, self.values, strict=True)
            )
        ]
        runs = [[[slots[p] for p in run] for run in tier.runs] for tier in plan.tiers]
        self._slots = (members.copy(), slots, runs)
        return slots, runs

    def supports(self, batch: PerceptBatch) -> bool:
        return all(kernel.supports(batch) for kernel in self._distinct_kernels)

    def decide(
        self, batch: PerceptBatch, members: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, dict[int, Action]]:
        """Moves, decision costs and the full actions of rows that asked the body for
        something or left the batch, for ``batch`` (row ``j`` is member ``members[j]``)."""
        state = BatchState(batch, self.members.generators, members)
        slots, slots_of_runs = self.slots(members)
        try:
            if not self.plan.mixed:
                return self._decide(state, slots, slots_of_runs, None)
            asker = RowAsker(self.members, self.plan, state, slots)
            try:
                with collector_paused():
                    return self._decide(state, slots, slots_of_runs, asker)
            finally:
                if self.members.dirty:
                    self.update(self.members.dirty)
        finally:
            # The kernels' shared work of this decision (window bit planes, a sense that
            # points back at the state) goes now: held in a cycle through the state, it
            # would wait for the collector, and a batch of many worlds' windows left a
            # few hundred KB a cycle to it, fresh pages every cycle.
            state.scratch.clear()

    def _decide(
        self,
        state: BatchState,
        slots: list[Slot | None],
        slots_of_runs: list[list[list[Slot]]],
        rows: RowAsker | None,
    ) -> tuple[np.ndarray, np.ndarray, dict[int, Action]]:
        plan = self.plan
        for step, (position, kernel) in enumerate(plan.perceive_steps):
            if kernel is None:
                rows.perceive(step, position)
            else:
                kernel.perceive(slots[position], state)
                if rows is not None:
                    rows.perceived_by_twin(step)
        if rows is not None:
            rows.perceived(len(plan.perceive_steps))
        cost = np.zeros(state.rows)
        pending, members = state.pending, state.members
        for tier, run_slots in zip(plan.tiers, slots_of_runs, strict=True):
            if not np.count_nonzero(pending):
                break
            level_cost = self.costs[tier.level]
            if isinstance(level_cost, np.ndarray):
                cost[pending] += level_cost[members[pending]]
            elif level_cost:
                cost[pending] += level_cost
            for step in tier.steps:
                if not np.count_nonzero(pending):
                    break
                if step.kernel is None:
                    rows.ask(tier, step, cost)
                else:
                    step.kernel.propose(run_slots[step.run], state)
        moves = plan.kernels[plan.guard].legalise(slots[plan.guard], state)
        actions = rows.conclude(moves, cost) if rows is not None else {}
        return moves, cost, actions
