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
from collections.abc import Hashable, Sequence
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from smca.core.agent import Agent, MindState
from smca.core.errors import MindError

if TYPE_CHECKING:
    from smca.batch.percepts import PerceptBatch
    from smca.batch.state import BatchState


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

    def write(
        self, slot: Slot, state: BatchState, rows: Sequence[int], states: Sequence[MindState]
    ) -> None:
        """Write into the robot states ``states`` (of ``rows``, begun for the cycle) what
        the agent's ``perceive`` writes, as it would: what an agent without a twin asked
        about those robots then reads. Without it, the agent itself perceives, robot by
        robot."""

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
