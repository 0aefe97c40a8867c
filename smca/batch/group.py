"""Minds of one structure, decided together: their agents by position, their parameters
and one decision, which follows the group's plan (:mod:`smca.batch.plan`)."""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any

import numpy as np

from smca.batch.contract import BatchKernel, Slot, kernel_for
from smca.batch.percepts import PerceptBatch, RowPercept
from smca.batch.plan import RowStep, Tier
from smca.batch.rows import RowAsker
from smca.batch.state import BatchState, Generators
from smca.core.action import Action
from smca.core.agent import Agent
from smca.core.layer import Layer
from smca.core.mind import Mind
from smca.core.robot_state import NO_TRACE


class MindGroup:
    """Minds of one structure: their agents by position, their parameters, and the
    order in which the ADS cycle consults them."""

    def __init__(self, minds: list[Mind]) -> None:
        self.minds = minds
        first = minds[0]
        flat = [a for layer in first.layers for a in layer]
        position = {id(agent): p for p, agent in enumerate(flat)}
        self.agents = [[a for layer in m.layers for a in layer] for m in minds]
        self._columns: dict[int, list[Agent]] = {}
        self._proposers: dict[int, list[Any]] = {}
        self.order = np.arange(len(minds))
        self.kernels: list[BatchKernel | None] = [kernel_for(a) for a in flat]
        self._distinct_kernels = tuple(k for k in dict.fromkeys(self.kernels) if k is not None)
        self.levels = [layer.level for layer in first.layers for _ in layer]
        self.guard = position[id(first.guard)]
        self.perceive_steps = [
            (position[id(a)], self.kernels[position[id(a)]]) for a in first._perceivers
        ]
        self.tiers = self._tiers(first, position)
        self.mixed = any(kernel is None for _, kernel in self.perceive_steps) or any(
            step.kernel is None for tier in self.tiers for step in tier.steps
        )
        self.watched = sorted({key for k in self._distinct_kernels for key in k.reads_scratch})
        """``scratch`` entries a twin's agent reads, which an agent without a twin may change."""
        self.dirty: set[int] = set()
        """Members whose agents' parameters a proposal changed during a decision."""
        self._decisions: list[RowAsker] = []
        self._last = np.full(len(minds), -1, dtype=np.int64)
        """Per member, which of ``_decisions`` last decided it."""
        self.current: RowAsker | None = None
        """The decision under way."""
        self.views: list[RowPercept | None] = [None] * len(minds)
        """Per member, the percept view it saw last, which a decision may point anew."""
        self.refresh()

    def _tiers(self, first: Mind, position: dict[int, int]) -> list[Tier]:
        tiers = []
        for index, plan in enumerate(first._plan):
            if not plan.deciding:
                continue
            steps: list[RowStep] = []
            runs: list[tuple[int, ...]] = []
            if type(plan.layer).arbitrate is not Layer.arbitrate:
                positions = tuple(position[id(a)] for a in plan.volunteers)
                steps.append(RowStep(positions, None, -1, True, None))
            else:
                for k, agent in enumerate(plan.volunteers):
                    p = position[id(agent)]
                    kernel = self.kernels[p]
                    if kernel is not None and not kernel.proposes:
                        continue  # it abstains on its own initiative
                    last = steps[-1] if steps else None
                    if last is not None and last.kernel is kernel:
                        run = last.run
                        if kernel is not None:
                            runs[run] = (*runs[run], p)
                        steps[-1] = last._replace(positions=(*last.positions, p), rest=k + 1)
                    else:
                        run = -1
                        if kernel is not None:
                            run = len(runs)
                            runs.append((p,))
                        steps.append(RowStep((p,), kernel, run, False, k + 1))
            tiers.append(Tier(index, plan.level, tuple(steps), tuple(runs)))
        return tiers

    def refresh(self) -> None:
        """Read every agent's parameters, the minds' generators and decision costs again."""
        self.values: list[tuple[Hashable, ...]] = []
        self._index: list[dict[Hashable, int]] = []
        self.ids = np.zeros((len(self.kernels), len(self.minds)), dtype=np.int64)
        for position, kernel in enumerate(self.kernels):
            seen: dict[Hashable, int] = {}
            if kernel is None or type(kernel).parameters is BatchKernel.parameters:
                seen[()] = 0
            else:
                ids = self.ids[position]
                for member, agents in enumerate(self.agents):
                    ids[member] = seen.setdefault(kernel.parameters(agents[position]), len(seen))
            self._index.append(seen)
            self.values.append(tuple(seen))
        self._slots: tuple[np.ndarray, list[Slot | None], list[list[list[Slot]]]] | None = None
        self.generators = Generators(self.minds)
        self.states = [mind.state for mind in self.minds]
        """Each member's state, read with its generator."""
        self._proposers = {}
        self.costs: dict[str, float | np.ndarray] = {}
        for tier in self.tiers:
            costs = np.array([m.decision_costs[tier.level] for m in self.minds], dtype=float)
            self.costs[tier.level] = float(costs[0]) if (costs == costs[0]).all() else costs
        self.dirty.clear()

    def update(self, members: set[int]) -> None:
        """Read again the parameters of ``members``' agents (a proposal changed some)."""
        changed = False
        for position, kernel in enumerate(self.kernels):
            if kernel is None or type(kernel).parameters is BatchKernel.parameters:
                continue
            seen = self._index[position]
            for member in members:
                value = kernel.parameters(self.agents[member][position])
                if value not in seen:
                    seen[value] = len(seen)
                    self.values[position] = tuple(seen)
                if self.ids[position, member] != seen[value]:
                    self.ids[position, member] = seen[value]
                    changed = True
        if changed:
            self._slots = None
        members.clear()

    def column(self, position: int) -> list[Agent]:
        """The agent at ``position`` of every member."""
        column = self._columns.get(position)
        if column is None:
            column = self._columns[position] = [agents[position] for agents in self.agents]
        return column

    def proposers(self, position: int) -> list[Any]:
        """The bound ``propose`` of the agent at ``position`` of every member, looked up
        once per refresh."""
        found = self._proposers.get(position)
        if found is None:
            found = self._proposers[position] = [a.propose for a in self.column(position)]
        return found

    def slots(self, members: np.ndarray) -> tuple[list[Slot | None], list[list[list[Slot]]]]:
        """Every kernel position's :class:`Slot` for rows ``members``, and those of each
        tier's kernel runs (the same lists while the members stay, so kernels may cache
        on them)."""
        cached = self._slots
        if cached is not None and np.array_equal(cached[0], members):
            return cached[1], cached[2]
        ids = self.ids[:, members]
        slots: list[Slot | None] = [
            None if kernel is None else Slot(kernel, level, values, ids[p])
            for p, (kernel, level, values) in enumerate(
                zip(self.kernels, self.levels, self.values, strict=True)
            )
        ]
        runs = [[[slots[p] for p in run] for run in tier.runs] for tier in self.tiers]
        self._slots = (members.copy(), slots, runs)
        return slots, runs

    def remember(self, decision: RowAsker) -> None:
        """Note ``decision`` as the last one of its members (their ``last_percept``)."""
        self._last[decision.state._members] = len(self._decisions)
        self._decisions.append(decision)
        if len(self._decisions) > 8:  # keep only the decisions some member still points to
            kept = sorted(set(self._last.tolist()) - {-1})
            renumber = np.full(len(self._decisions), -1, dtype=np.int64)
            renumber[kept] = np.arange(len(kept))
            self._decisions = [self._decisions[k] for k in kept]
            self._last = np.where(self._last >= 0, renumber[self._last], -1)

    # -- what a left-out robot state reads (see smca.core.robot_state) -------------
    def _decision_of(self, member: int) -> RowAsker:
        current = self.current
        if current is not None and current.row_of(member) is not None:
            return current
        return self._decisions[int(self._last[member])]

    def materialize(self, member: int) -> None:
        decision = self._decision_of(member)
        decision.materialize(decision.row_of(member))

    def resolve(self, member: int, name: str) -> Any:
        if name == "intent":
            return None
        if name == "last_trace":
            return NO_TRACE
        if name == "cycle":
            return self._decision_of(member).cycle
        k = int(self._last[member])  # last_percept: from the decision before this one
        return None if k < 0 else self._decisions[k].percept_of(member)

    def supports(self, batch: PerceptBatch) -> bool:
        return all(kernel.supports(batch) for kernel in self._distinct_kernels)

    def decide(
        self, batch: PerceptBatch, members: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, dict[int, Action]]:
        """Moves, decision costs and the full actions of rows that asked the body for
        something or left the batch, for ``batch`` (row ``j`` is member ``members[j]``)."""
        state = BatchState(batch, self.minds, members, self.generators)
        slots, slots_of_runs = self.slots(members)
        if not self.mixed:
            return self._decide(state, slots, slots_of_runs, None)
        self.current = rows = RowAsker(self, state)
        try:
            decided = self._decide(state, slots, slots_of_runs, rows)
        finally:
            self.current = None
            if self.dirty:
                self.update(self.dirty)
        self.remember(rows)
        return decided

    def _decide(
        self,
        state: BatchState,
        slots: list[Slot | None],
        slots_of_runs: list[list[list[Slot]]],
        rows: RowAsker | None,
    ) -> tuple[np.ndarray, np.ndarray, dict[int, Action]]:
        batch, members = state.batch, state._members
        for step, (position, kernel) in enumerate(self.perceive_steps):
            if kernel is None:
                rows.perceive(step, position)
            else:
                kernel.perceive(slots[position], state)
        if rows is not None:
            rows.perceived(len(self.perceive_steps))
        cost = np.zeros(len(batch))
        pending = state.pending
        for tier, run_slots in zip(self.tiers, slots_of_runs, strict=True):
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
        moves = self.kernels[self.guard].legalise(slots[self.guard], state)
        actions = rows.conclude(moves, cost) if rows is not None else {}
        return moves, cost, actions


