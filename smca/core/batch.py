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
and it does not touch the per-cycle blackboard (``scratch``, ``cycle``, ``last_percept``,
``last_trace``): only each mind's generator moves on, exactly as it would one by one.

At a hundred rows numpy's fixed cost per call outweighs the work, so the kernels pick
the cheaper spelling where two are equal (``mask.nonzero()[0]`` for ``np.flatnonzero``,
``np.take`` for fancy indexing of 1-D tables).
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar, NamedTuple

import numpy as np

from smca.core.action import MOVES, Action
from smca.core.agent import Agent
from smca.core.layer import Layer
from smca.core.mind import Mind
from smca.core.percept import Percept

_RANDOM_RAW = np.random.PCG64.random_raw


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


class _Generators:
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
        generators: _Generators | None = None,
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

    def avoid_codes(self, kinds: Sequence[str]) -> list[int]:
        """The codes of ``kinds`` in this batch's legend (unknown kinds left out)."""
        codes = (self.batch.code(kind) for kind in kinds)
        return [code for code in codes if code >= 0]


class Slot:
    """One agent position of a group of minds, seen across the rows of a batch.

    ``values`` are the distinct parameter values (:meth:`BatchKernel.parameters`) of the
    agents at this position; ``ids[j]`` says which one row ``j``'s agent has.
    """

    __slots__ = ("ids", "kernel", "level", "values")

    def __init__(
        self, kernel: BatchKernel, level: str, values: tuple[Hashable, ...], ids: np.ndarray
    ) -> None:
        self.kernel, self.level, self.values, self.ids = kernel, level, values, ids

    @property
    def uniform(self) -> bool:
        """Whether every row's agent has the same parameters."""
        return len(self.values) == 1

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
    mirrors_set: ClassVar[frozenset[str]] = frozenset(mirrors)
    """Methods an agent must not replace on itself (its ``mirrors`` unless given)."""
    proposes: ClassVar[bool] = True
    perceives: ClassVar[bool] = False

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "mirrors_set" not in cls.__dict__:
            cls.mirrors_set = frozenset(cls.mirrors)

    def accepts(self, cls: type[Agent]) -> bool:
        """Whether agents of class ``cls`` behave exactly as this kernel assumes (what
        differs from agent to agent is read through :meth:`parameters`)."""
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
_BY_CLASS: dict[type[Agent], BatchKernel | None] = {}


def register_kernel(kernel: BatchKernel) -> BatchKernel:
    """Make ``kernel`` the vectorised twin of ``kernel.agent_class`` and its subclasses."""
    _KERNELS[kernel.agent_class] = kernel
    _BY_CLASS.clear()
    return kernel


def kernel_for(agent: Agent) -> BatchKernel | None:
    """The kernel that decides exactly as ``agent`` does, or ``None``."""
    cls = type(agent)
    try:
        kernel = _BY_CLASS[cls]
    except KeyError:
        kernel = None
        for base in cls.__mro__:
            if base in _KERNELS:
                kernel = _KERNELS[base] if _KERNELS[base].accepts(cls) else None
                break
        _BY_CLASS[cls] = kernel
    if kernel is not None and not vars(agent).keys().isdisjoint(kernel.mirrors_set):
        return None  # a method replaced on this one agent
    return kernel


def _structure(mind: Mind) -> tuple[Hashable, ...] | None:
    """What minds must share to be decided together, or ``None`` when ``mind`` must be
    decided one by one."""
    if type(mind).decide is not Mind.decide or mind.record_trace:
        return None
    shape: list[Hashable] = [mind.layers[0].agents.index(mind.guard)]
    for layer in mind.layers:
        if type(layer).arbitrate is not Layer.arbitrate:
            return None
        kernels = tuple(map(kernel_for, layer.agents))
        if None in kernels:
            return None
        shape.append((layer.level, kernels))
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
        self._distinct_kernels = tuple(dict.fromkeys(self.kernels))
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
            if type(kernel).parameters is BatchKernel.parameters:
                self.values.append(((),))
                continue
            seen: dict[Hashable, int] = {}
            ids = self.ids[position]
            for member, agents in enumerate(self.agents):
                ids[member] = seen.setdefault(kernel.parameters(agents[position]), len(seen))
            self.values.append(tuple(seen))
        self._slots: tuple[np.ndarray, list[Slot], list[list[list[Slot]]]] | None = None
        self.generators = _Generators(self.minds)
        self.costs: dict[str, float | np.ndarray] = {}
        for level, _ in self.layers:
            costs = np.array([m.decision_costs[level] for m in self.minds], dtype=float)
            self.costs[level] = float(costs[0]) if (costs == costs[0]).all() else costs

    def slots(self, members: np.ndarray) -> tuple[list[Slot], list[list[list[Slot]]]]:
        """Every position's :class:`Slot` for rows ``members``, and those of each layer's
        runs (the same lists while the members stay, so kernels may cache on them)."""
        cached = self._slots
        if cached is not None and np.array_equal(cached[0], members):
            return cached[1], cached[2]
        ids = self.ids[:, members]
        slots = [
            Slot(kernel, level, values, ids[p])
            for p, (kernel, level, values) in enumerate(
                zip(self.kernels, self.levels, self.values, strict=True)
            )
        ]
        runs = [[[slots[p] for p in run] for run in layer_runs] for _, layer_runs in self.layers]
        self._slots = (members.copy(), slots, runs)
        return slots, runs

    def supports(self, batch: PerceptBatch) -> bool:
        return all(kernel.supports(batch) for kernel in self._distinct_kernels)

    def decide(self, batch: PerceptBatch, members: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Moves and decision costs of ``batch``, whose row ``j`` is member ``members[j]``."""
        state = BatchState(batch, self.minds, members, self.generators)
        slots, slots_of_runs = self.slots(members)
        for position in self.perceivers:
            self.kernels[position].perceive(slots[position], state)
        cost = np.zeros(len(batch))
        for (level, runs), run_slots in zip(self.layers, slots_of_runs, strict=True):
            if not np.count_nonzero(state.pending):
                break
            level_cost = self.costs[level]
            if isinstance(level_cost, np.ndarray):
                cost[state.pending] += level_cost[members[state.pending]]
            elif level_cost:
                cost[state.pending] += level_cost
            for run, slots_of_run in zip(runs, run_slots, strict=True):
                if not np.count_nonzero(state.pending):
                    break
                self.kernels[run[0]].propose(slots_of_run, state)
        moves = self.kernels[self.guard].legalise(slots[self.guard], state)
        return moves, cost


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

    Minds of one structure made of agents with batch twins form a group, decided with
    numpy over its robots; the others (and rows whose window the twins cannot handle)
    are decided one by one. The grouping is fixed when this is built; the agents'
    parameters, the decision costs and each mind's generator (``state.rng``) are read then
    and again on :meth:`refresh`, which a host calls whenever someone else may have
    changed them (e.g. after a user's per-cycle hook, which may even reset a mind).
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
            rows = (groups == g).nonzero()[0]
            if rows.size == 0:
                continue
            if not group.supports(batch):
                groups[rows] = -1
                continue
            sub = batch if rows.size == len(batch) else _rows(batch, rows)
            moves[rows], costs[rows] = group.decide(sub, self.member_of[which[rows]])
        for row in (groups < 0).nonzero()[0].tolist():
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
