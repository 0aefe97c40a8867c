"""Deciding for many robots at once: the batch twin of the ADS cycle.

A world with many robots can hand their percepts over as one :class:`PerceptBatch` (the
fields of :class:`~smca.core.percept.Percept` with a leading robot axis). Minds that share
one structure made only of built-in agent classes with a vectorised twin (a
:class:`BatchKernel`) are then decided together with numpy over robots; every other mind
is decided one by one through :meth:`Mind.decide`. Both ways choose the same moves: each
kernel reproduces its agent's per-robot code, tie-breaks included, and every random draw
comes from the robot's own ``mind.state.rng`` in the per-robot order.

A user's subclass that overrides a per-robot method a kernel mirrors (``propose``,
``perceive``, ...) has no twin, so its minds take the per-robot path: still right, slower.

What a batch decision leaves out: it records no :class:`~smca.core.trace.CycleTrace`
(``last_trace`` stays ``None``, and minds with ``record_trace`` are decided one by one),
and it does not touch the per-cycle blackboard (``scratch``, ``last_percept``, ``cycle``).
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar, NamedTuple

import numpy as np

from smca.core.action import Action, Move
from smca.core.agent import Agent
from smca.core.layer import Layer
from smca.core.mind import Mind
from smca.core.percept import Percept

MOVES: tuple[Move, ...] = tuple(Move)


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
        """The :class:`Percept` of row ``row``, as the world would have built it."""
        r, c = self.positions[row].tolist()
        extras = {"robot": int(self.index[row])}
        extras.update({name: values[row].item() for name, values in self.extras.items()})
        return Percept(
            cycle=self.cycle,
            position=(r, c),
            heading=MOVES[int(self.headings[row])],
            energy=float(self.energy[row]),
            energy_cap=float(self.energy_cap[row]),
            diseased=bool(self.diseased[row]),
            window=self.windows[row],
            blocked=self.blocked[row],
            robots=self.robots[row],
            legend=self.legend,
            radius=self.radius,
            score=0.0 if self.score is None else float(self.score[row]),
            extras=MappingProxyType(extras),
        )

    def percepts(self) -> list[Percept]:
        return [self.percept(row) for row in range(len(self))]


class BatchState:
    """The blackboard of one batch decision: the batch twin of :class:`MindState`.

    ``pending`` marks the rows no layer has decided yet; ``intent`` the step chosen for
    the decided ones; ``avoid`` (m, codes) the kinds each robot's guard treats as
    blocked; ``scratch`` caches shared work (bit planes, path maps) for this decision.
    """

    def __init__(self, batch: PerceptBatch, minds: Sequence[Mind]) -> None:
        m = len(batch)
        self.batch = batch
        self.minds = minds
        self.rows = m
        self.pending = np.ones(m, dtype=bool)
        self.intent = np.zeros(m, dtype=np.int64)
        self.avoid = np.zeros((m, max(batch.codes, 1)), dtype=bool)
        self.scratch: dict[Hashable, Any] = {}

    def rng(self, row: int) -> np.random.Generator:
        """The generator of the mind deciding row ``row`` (the per-robot path's ``state.rng``)."""
        return self.minds[row].state.rng

    def decide(self, rows: np.ndarray, moves: np.ndarray) -> None:
        """Fix the intended step of ``rows`` (a mask or indices of pending rows)."""
        self.intent[rows] = moves
        self.pending[rows] = False

    def avoid_codes(self, kinds: Sequence[str]) -> list[int]:
        """The codes of ``kinds`` in this batch's legend (unknown kinds left out)."""
        codes = (self.batch.code(kind) for kind in kinds)
        return [code for code in codes if code >= 0]


@dataclass(frozen=True, eq=False)
class Slot:
    """One agent position of a group of minds, seen across the rows of a batch.

    ``values`` are the distinct parameter values (:meth:`BatchKernel.parameters`) of the
    agents at this position; ``ids[j]`` says which one row ``j``'s agent has.
    """

    kernel: BatchKernel
    level: str
    values: tuple[Hashable, ...]
    ids: np.ndarray

    def per_row(self, table: np.ndarray) -> np.ndarray:
        """``table[i]`` is something about ``values[i]``: the same, row by row."""
        return table[self.ids]


class BatchKernel:
    """The vectorised twin of one built-in agent class (and its subclasses).

    ``mirrors`` names the per-robot methods the kernel reproduces; an agent whose class
    overrides any of them has no twin. A kernel that ``proposes`` decides some pending
    rows in :meth:`propose`; ``perceives`` kernels run :meth:`perceive` first, in the
    mind's perceive order; a guard's kernel implements :meth:`legalise`.
    """

    agent_class: ClassVar[type[Agent]] = Agent
    mirrors: ClassVar[tuple[str, ...]] = ("propose", "perceive")
    proposes: ClassVar[bool] = True
    perceives: ClassVar[bool] = False

    def accepts(self, agent: Agent) -> bool:
        """Whether ``agent`` behaves exactly as this kernel assumes."""
        cls = type(agent)
        return all(getattr(cls, name) is getattr(self.agent_class, name) for name in self.mirrors)

    def supports(self, batch: PerceptBatch) -> bool:
        """Whether this kernel can decide ``batch`` (e.g. its window radius)."""
        return True

    def parameters(self, agent: Agent) -> Hashable:
        """Everything the kernel reads from one agent, as one hashable value."""
        return ()

    def perceive(self, slot: Slot, state: BatchState) -> None:
        """Batch twin of :meth:`Agent.perceive`."""

    def propose(self, slots: Sequence[Slot], state: BatchState) -> None:
        """Batch twin of asking consecutive agents in order: decide the pending rows
        the first proposing one would decide (through :meth:`BatchState.decide`)."""

    def legalise(self, slot: Slot, state: BatchState) -> np.ndarray:
        """Batch twin of :meth:`Guard.legalise`: the legal move of every row."""
        raise NotImplementedError


_KERNELS: dict[type[Agent], BatchKernel] = {}


def register_kernel(kernel: BatchKernel) -> BatchKernel:
    """Make ``kernel`` the vectorised twin of ``kernel.agent_class`` and its subclasses."""
    _KERNELS[kernel.agent_class] = kernel
    return kernel


def kernel_for(agent: Agent) -> BatchKernel | None:
    """The kernel that decides exactly as ``agent`` does, or ``None``."""
    for cls in type(agent).__mro__:
        kernel = _KERNELS.get(cls)
        if kernel is not None:
            return kernel if kernel.accepts(agent) else None
    return None


def _structure(mind: Mind) -> tuple[Hashable, ...] | None:
    """What minds must share to be decided together, or ``None`` when ``mind`` must be
    decided one by one."""
    if type(mind).decide is not Mind.decide or mind.record_trace:
        return None
    shape: list[Hashable] = []
    for layer in mind.layers:
        if type(layer).arbitrate is not Layer.arbitrate:
            return None
        kernels = []
        for agent in layer:
            kernel = kernel_for(agent)
            if kernel is None:
                return None
            kernels.append((id(kernel), agent is mind.guard))
        shape.append((layer.level, tuple(kernels)))
    if type(kernel_for(mind.guard)).legalise is BatchKernel.legalise:
        return None
    return tuple(shape)


class _Group:
    """Minds of one structure: their agents by position, their parameters, and the
    order in which the ADS cycle consults them."""

    def __init__(self, minds: list[Mind]) -> None:
        self.minds = minds
        first = minds[0]
        flat = [a for layer in first.layers for a in layer]
        self.agents = [[a for layer in m.layers for a in layer] for m in minds]
        self.kernels = [kernel_for(a) for a in flat]
        self.levels = [layer.level for layer in first.layers for _ in layer]
        self.guard = next(p for p, a in enumerate(flat) if a is first.guard)
        self.perceivers = [next(p for p, a in enumerate(flat) if a is b) for b in first._perceivers]
        # Top down: each layer with candidates, its proposing agents in runs of one kernel.
        self.layers: list[tuple[str, list[list[int]]]] = []
        start = 0
        for layer in first.layers:
            positions = range(start, start + len(layer))
            start += len(layer)
            candidates = [p for p in positions if p != self.guard]
            if not candidates:
                continue
            runs: list[list[int]] = []
            for p in candidates:
                if not self.kernels[p].proposes:
                    continue
                if runs and self.kernels[runs[-1][-1]] is self.kernels[p]:
                    runs[-1].append(p)
                else:
                    runs.append([p])
            self.layers.append((layer.level, runs))
        self.layers.reverse()
        self.refresh()

    def refresh(self) -> None:
        self.values: list[tuple[Hashable, ...]] = []
        self.ids = np.zeros((len(self.kernels), len(self.minds)), dtype=np.int64)
        for position, kernel in enumerate(self.kernels):
            seen: dict[Hashable, int] = {}
            for member, agents in enumerate(self.agents):
                value = kernel.parameters(agents[position])
                self.ids[position, member] = seen.setdefault(value, len(seen))
            self.values.append(tuple(seen))
        self.costs = {
            level: np.array([m.decision_costs[level] for m in self.minds], dtype=float)
            for level, _ in self.layers
        }

    def slot(self, position: int, members: np.ndarray) -> Slot:
        ids = self.ids[position, members]
        return Slot(self.kernels[position], self.levels[position], self.values[position], ids)

    def supports(self, batch: PerceptBatch) -> bool:
        return all(kernel.supports(batch) for kernel in set(self.kernels))

    def decide(self, batch: PerceptBatch, members: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Moves and decision costs of ``batch``, whose row ``j`` is member ``members[j]``."""
        state = BatchState(batch, _MemberMinds(self.minds, members))
        for position in self.perceivers:
            self.kernels[position].perceive(self.slot(position, members), state)
        cost = np.zeros(len(batch))
        for level, runs in self.layers:
            if not state.pending.any():
                break
            cost[state.pending] += self.costs[level][members[state.pending]]
            for run in runs:
                if not state.pending.any():
                    break
                self.kernels[run[0]].propose([self.slot(p, members) for p in run], state)
        moves = self.kernels[self.guard].legalise(self.slot(self.guard, members), state)
        return moves, cost


class _MemberMinds(Sequence[Mind]):
    """The minds of a batch's rows, without building a list every cycle."""

    def __init__(self, minds: list[Mind], members: np.ndarray) -> None:
        self._minds, self._members = minds, members

    def __len__(self) -> int:
        return len(self._members)

    def __getitem__(self, row):  # type: ignore[override]
        return self._minds[self._members[row]]


class BatchDecision(NamedTuple):
    """What :meth:`BatchMinds.decide` chose for a batch, row by row."""

    moves: np.ndarray
    """(m,) move codes."""
    decision_costs: np.ndarray
    """(m,) energy each mind spent deciding."""
    actions: dict[int, Action]
    """The full :class:`Action` of the rows decided one by one (they may ask for a new
    perception radius or a power level)."""


class BatchMinds:
    """Minds compiled for batch decisions: grouped by structure once, decided per batch.

    The grouping and the agents' parameters are read when this is built and again on
    :meth:`refresh` (a host calls it when someone may have changed a parameter, e.g. after
    a user's per-cycle hook); the minds' structure must not change in between.
    """

    def __init__(self, minds: Sequence[Mind]) -> None:
        self.minds = list(minds)
        by_shape: dict[Hashable, list[int]] = {}
        for i, mind in enumerate(self.minds):
            shape = _structure(mind)
            if shape is not None:
                by_shape.setdefault(shape, []).append(i)
        self.group_of = np.full(len(self.minds), -1, dtype=np.int64)
        self.member_of = np.zeros(len(self.minds), dtype=np.int64)
        self.groups: list[_Group] = []
        for g, indices in enumerate(by_shape.values()):
            self.groups.append(_Group([self.minds[i] for i in indices]))
            self.group_of[indices] = g
            self.member_of[indices] = np.arange(len(indices))

    @property
    def batched(self) -> np.ndarray:
        """(n,) True for the minds that decide in batch."""
        return self.group_of >= 0

    def refresh(self) -> None:
        """Read the agents' parameters and the minds' decision costs again."""
        for group in self.groups:
            group.refresh()

    def decide(self, batch: PerceptBatch, which: np.ndarray | None = None) -> BatchDecision:
        """Decide every row of ``batch``; row ``j`` belongs to ``self.minds[which[j]]``
        (default ``batch.index``)."""
        which = batch.index if which is None else np.asarray(which, dtype=np.int64)
        if which.shape != (len(batch),):
            raise ValueError(f"which needs one mind index per row ({len(batch)})")
        moves = np.zeros(len(batch), dtype=np.int64)
        costs = np.zeros(len(batch))
        actions: dict[int, Action] = {}
        groups = self.group_of[which]
        for g, group in enumerate(self.groups):
            rows = np.flatnonzero(groups == g)
            if rows.size == 0:
                continue
            if not group.supports(batch):
                groups[rows] = -1
                continue
            sub = batch if rows.size == len(batch) else _rows(batch, rows)
            moves[rows], costs[rows] = group.decide(sub, self.member_of[which[rows]])
        for row in np.flatnonzero(groups < 0).tolist():
            action = self.minds[which[row]].decide(batch.percept(row))
            moves[row], costs[row] = action.move, action.decision_cost
            actions[row] = action
        return BatchDecision(moves, costs, actions)


def _rows(batch: PerceptBatch, rows: np.ndarray) -> PerceptBatch:
    """The sub-batch of ``rows``."""
    return PerceptBatch(
        cycle=batch.cycle,
        index=batch.index[rows],
        positions=batch.positions[rows],
        headings=batch.headings[rows],
        energy=batch.energy[rows],
        energy_cap=batch.energy_cap[rows],
        diseased=batch.diseased[rows],
        windows=batch.windows[rows],
        blocked=batch.blocked[rows],
        robots=batch.robots[rows],
        legend=batch.legend,
        radius=batch.radius,
        score=None if batch.score is None else batch.score[rows],
        extras=MappingProxyType({k: v[rows] for k, v in batch.extras.items()}),
    )


def decide_batch(minds: Sequence[Mind], batch: PerceptBatch) -> tuple[np.ndarray, np.ndarray]:
    """Moves and decision costs for ``batch``, row ``j`` decided by ``minds[j]``.

    A one-off convenience; a host deciding every cycle builds :class:`BatchMinds` once.
    """
    decision = BatchMinds(minds).decide(batch, np.arange(len(minds)))
    return decision.moves, decision.decision_costs
