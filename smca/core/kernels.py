"""Batch kernels: the vectorised twins of agent classes, and where they are found.

A :class:`BatchKernel` decides for many robots at once exactly as its agent class
decides for one. What it mirrors is data: ``mirrors`` names the agent's methods the
kernel reproduces (an agent class that replaces one has no twin), and the agent class
names its twin in ``batch_twin`` (``"module:KernelClass"``), imported the first time a
mind holding one is batched, so importing a layer package registers nothing.
:func:`register_kernel` adds a twin directly, for a kernel already at hand.
"""

from __future__ import annotations

import importlib
from collections.abc import Hashable, Iterable, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from smca.core.agent import Agent
from smca.core.errors import MindError

if TYPE_CHECKING:
    from smca.core.mind import Mind
    from smca.core.percept_batch import PerceptBatch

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
    """The vectorised twin of one agent class (and its subclasses).

    ``mirrors`` names the agent's methods the kernel reproduces: a subclass, or a single
    agent, that replaces any of them has no twin and is asked robot by robot. A kernel
    that ``proposes`` decides some pending rows in :meth:`propose`; ``perceives`` kernels
    run :meth:`perceive` first, in the mind's perceive order; a guard's kernel implements
    :meth:`legalise`.

    The contract with the agent, which lets a mind mix twins and agents without one:
    the agent's ``perceive`` only writes the mind state (it may be run again, robot by
    robot, for the rows an agent without a twin looks at) and draws no random numbers;
    its ``propose`` leaves the state as it found it when it abstains (caches aside); and
    it reads of the state only ``delegated``, ``avoid``, the generator and the
    ``scratch`` entries named in ``reads_scratch``.
    """

    agent_class: ClassVar[type[Agent]] = Agent
    mirrors: ClassVar[tuple[str, ...]] = ("propose", "perceive")
    reads_scratch: ClassVar[tuple[str, ...]] = ()
    """Per-robot ``scratch`` entries the agent reads that other agents write."""
    proposes: ClassVar[bool] = True
    perceives: ClassVar[bool] = False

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
_REGISTRATIONS = [0]


def registrations() -> int:
    """How many kernels :func:`register_kernel` has registered so far (what was worked
    out from the registry before may be stale after one more)."""
    return _REGISTRATIONS[0]


_MIRRORED: list[tuple[int, frozenset[str]]] = [(-1, frozenset())]


def mirrored_names() -> frozenset[str]:
    """Every method name a known kernel mirrors: an agent with an attribute of one of
    these names of its own may have replaced that method."""
    known, names = _MIRRORED[0]
    if known != len(_KERNELS) + _REGISTRATIONS[0]:
        names = frozenset(name for kernel in _KERNELS.values() for name in kernel.mirrors)
        _MIRRORED[0] = (len(_KERNELS) + _REGISTRATIONS[0], names)
    return names


def register_kernel(kernel: BatchKernel) -> BatchKernel:
    """Make ``kernel`` the vectorised twin of ``kernel.agent_class`` and its subclasses
    (in place of any twin the class names in ``batch_twin``)."""
    if not isinstance(kernel, BatchKernel):
        raise TypeError(f"register_kernel needs a BatchKernel instance, not {kernel!r}")
    _KERNELS[kernel.agent_class] = kernel
    _BY_CLASS.clear()
    _REGISTRATIONS[0] += 1
    return kernel


def _declared(cls: type[Agent]) -> BatchKernel | None:
    """The twin ``cls`` names in its own ``batch_twin``, imported and registered."""
    where = vars(cls).get("batch_twin")
    if not where:
        return None
    module, _, name = str(where).partition(":")
    try:
        found = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError, ValueError) as exc:
        raise MindError(
            f"{cls.__name__}.batch_twin = {where!r}: cannot import it ({exc})"
        ) from None
    kernel = found() if isinstance(found, type) else found
    if not isinstance(kernel, BatchKernel) or kernel.agent_class is not cls:
        raise MindError(
            f"{cls.__name__}.batch_twin = {where!r} is not a BatchKernel whose agent_class "
            f"is {cls.__name__}"
        )
    _KERNELS[cls] = kernel
    return kernel


def kernel_for(agent: Agent) -> BatchKernel | None:
    """The kernel that decides exactly as ``agent`` does, or ``None``."""
    cls = type(agent)
    try:
        kernel = _BY_CLASS[cls]
    except KeyError:
        kernel = _BY_CLASS[cls] = _class_kernel(cls)
    if kernel is not None and vars(agent) and not vars(agent).keys().isdisjoint(kernel.mirrors):
        return None  # a method replaced on this one agent
    return kernel


def _class_kernel(cls: type[Agent]) -> BatchKernel | None:
    for base in cls.__mro__:
        kernel = _KERNELS.get(base) or _declared(base)
        if kernel is not None:
            return kernel if kernel.accepts(cls) else None
    return None


def registered_kernels() -> list[BatchKernel]:
    """Every kernel known so far: the registered ones and the twins named by the agent
    classes defined (imported) so far."""
    pending = [Agent]
    while pending:
        cls = pending.pop()
        pending.extend(cls.__subclasses__())
        if cls not in _KERNELS:
            _declared(cls)
    return list(dict.fromkeys(_KERNELS.values()))
