"""The contract between an agent class and its batch twin, as data, and where twins are
found.

A :class:`BatchKernel` decides for many robots at once exactly as its agent class
decides for one. It says so once, on the kernel: ``@twin_of(Wander)`` pairs it with its
agent class, ``mirrors`` names the agent's methods it reproduces (an agent class or a
single agent that replaces one has no twin), ``reads`` and ``writes`` the mind-state
fields the agent reads and writes (``"scratch.at_border"`` for one note), and ``draws``
whether it draws from the robots' generators. :func:`smca.batch.checks.check_kernel`
checks the agent against these declarations; shadow mode (:mod:`smca.batch.shadow`)
checks the kernel against the agent while a run goes.

The standard twins live beside their agents (``smca.reflexive.twins``,
``smca.reactive.twins``) and load the first time a twin is looked for, so importing a
layer package loads no batch code; a twin of one's own registers when its module is
imported.
"""

from __future__ import annotations

import importlib
from collections import deque
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from operator import attrgetter
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple, TypeVar

import numpy as np

from smca.core.agent import Agent, MindState

if TYPE_CHECKING:
    from smca.batch.percepts import PerceptBatch
    from smca.batch.state import BatchState

K = TypeVar("K", bound="type[BatchKernel]")

STANDARD_TWINS: tuple[str, ...] = ("smca.reflexive.twins", "smca.reactive.twins")
"""The modules of the standard agents' twins, imported when a twin is first looked for."""

STATE_FIELDS: frozenset[str] = frozenset(
    (
        "delegated",
        "selected_by",
        "avoid",
        "rng",
        "scratch",
        "memory",
        "body",
        "requests",
        "cycle",
        "intent",
        "last_percept",
        "agents",
    )
)
"""What ``reads`` and ``writes`` may name (and ``scratch.<entry>``)."""


class Notes(NamedTuple):
    """What a perceiving agent writes into the states of some rows, row by row: the
    ``scratch`` entries it sets (in the order it sets them) and the kinds it adds to
    ``avoid`` (``None``: it writes none). Rows with the same notes share one object."""

    scratch: Sequence[Mapping[str, Any]] | None = None
    avoid: Sequence[Iterable[str]] | None = None

    def write(self, states: Sequence[MindState]) -> None:
        """Write the notes into ``states`` (one per row, in order)."""
        if self.scratch is not None:
            deque(map(dict.update, map(_SCRATCH, states), self.scratch), maxlen=0)
        if self.avoid is not None:
            deque(map(set.update, map(_AVOID, states), self.avoid), maxlen=0)


_SCRATCH = attrgetter("scratch")
_AVOID = attrgetter("avoid")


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
    """The vectorised twin of one agent class (and its subclasses that change none of
    the methods it mirrors).

    A kernel that ``proposes`` (it overrides :meth:`propose`) decides some pending rows;
    one that perceives (it overrides :meth:`perceive`) runs first, in the mind's
    perceive order; a guard's kernel implements :meth:`legalise`.

    The contract with the agent, which lets a mind mix twins and agents without one:
    the agent's ``perceive`` only writes the mind state (its ``writes``) and draws no
    random numbers; its ``propose`` leaves the state as it found it when it abstains
    (caches aside) and draws from the robot's generator only if the kernel ``draws``;
    it reads of the state only its ``reads``; and what it decides for a robot depends on
    that robot alone.
    """

    agent_class: ClassVar[type[Agent]] = Agent
    """The agent class this kernel is the twin of (set by :func:`twin_of`)."""
    mirrors: ClassVar[tuple[str, ...]] = ("propose", "perceive")
    """The agent's methods the kernel reproduces."""
    reads: ClassVar[tuple[str, ...]] = ()
    """The mind-state fields the agent reads (``"scratch.<entry>"`` for a note)."""
    writes: ClassVar[tuple[str, ...]] = ()
    """The mind-state fields the agent writes (its perceive's notes, a cache)."""
    draws: ClassVar[bool] = False
    """Whether the agent draws from the robot's generator while deciding."""

    def __init_subclass__(cls, **kwargs: object) -> None:
        super().__init_subclass__(**kwargs)
        for field in (*cls.reads, *cls.writes):
            if field.partition(".")[0] not in STATE_FIELDS:
                raise TypeError(f"{cls.__name__}: {field!r} is not a mind-state field")

    @property
    def reads_scratch(self) -> tuple[str, ...]:
        """The ``scratch`` entries the agent reads, which other agents write."""
        return tuple(f.partition(".")[2] for f in self.reads if f.startswith("scratch."))

    @property
    def proposes(self) -> bool:
        return type(self).propose is not BatchKernel.propose

    @property
    def perceives(self) -> bool:
        return type(self).perceive is not BatchKernel.perceive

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

    def notes(self, slot: Slot, state: BatchState, rows: Sequence[int]) -> Notes | None:
        """What the agent's ``perceive`` writes into the states of ``rows``, row by row,
        as :class:`Notes` (rows that get the same notes share one object), so a batch
        begins a robot's state with every twin's notes in one step; ``None``: the kernel
        writes with :meth:`write`, or not at all."""
        return None

    def write(
        self, slot: Slot, state: BatchState, rows: Sequence[int], states: Sequence[MindState]
    ) -> None:
        """Write into the robot states ``states`` (of ``rows``, begun for the cycle) what
        the agent's ``perceive`` writes, as it would: what an agent without a twin asked
        about those robots then reads. By default the :meth:`notes`; a kernel with
        neither has its agent perceive, robot by robot."""
        notes = self.notes(slot, state, rows)
        if notes is not None:
            notes.write(states)

    @property
    def writes_states(self) -> bool:
        """Whether the kernel writes its agent's notes itself (:meth:`notes` or
        :meth:`write`)."""
        kind = type(self)
        return kind.notes is not BatchKernel.notes or kind.write is not BatchKernel.write

    def propose(self, slots: Sequence[Slot], state: BatchState) -> None:
        """Batch twin of asking consecutive agents in order: decide the pending rows
        the first proposing one would decide (through :meth:`BatchState.decide`)."""

    def legalise(self, slot: Slot, state: BatchState) -> np.ndarray:
        """Batch twin of :meth:`Guard.legalise`: the legal move of every row."""
        raise NotImplementedError


_KERNELS: dict[type[Agent], BatchKernel] = {}
_BY_CLASS: dict[type[Agent], BatchKernel | None] = {}
_REGISTRATIONS = [0]
_LOADED = [False]


def twin_of(agent_class: type[Agent]) -> Callable[[K], K]:
    """Class decorator: make the decorated :class:`BatchKernel` the twin of
    ``agent_class`` and of its subclasses that change none of the methods it mirrors."""
    if not (isinstance(agent_class, type) and issubclass(agent_class, Agent)):
        raise TypeError(f"twin_of needs an Agent class, not {agent_class!r}")

    def pair(kernel_class: K) -> K:
        if not (isinstance(kernel_class, type) and issubclass(kernel_class, BatchKernel)):
            raise TypeError(f"twin_of({agent_class.__name__}) decorates a BatchKernel class")
        kernel_class.agent_class = agent_class
        register_kernel(kernel_class())
        return kernel_class

    return pair


def registrations() -> int:
    """How many kernels :func:`register_kernel` has registered so far (what was worked
    out from the registry before may be stale after one more)."""
    return _REGISTRATIONS[0]


_MIRRORED: list[tuple[int, frozenset[str]]] = [(-1, frozenset())]


def mirrored_names() -> frozenset[str]:
    """Every method name a known kernel mirrors: an agent with an attribute of one of
    these names of its own may have replaced that method."""
    _load_standard()
    known, names = _MIRRORED[0]
    if known != _REGISTRATIONS[0]:
        names = frozenset(name for kernel in _KERNELS.values() for name in kernel.mirrors)
        _MIRRORED[0] = (_REGISTRATIONS[0], names)
    return names


def register_kernel(kernel: BatchKernel) -> BatchKernel:
    """Make ``kernel`` the twin of ``kernel.agent_class`` and its subclasses (in place of
    any twin registered before); :func:`twin_of` is the usual way."""
    if not isinstance(kernel, BatchKernel):
        raise TypeError(f"register_kernel needs a BatchKernel instance, not {kernel!r}")
    _KERNELS[kernel.agent_class] = kernel
    _BY_CLASS.clear()
    _REGISTRATIONS[0] += 1
    return kernel


def _load_standard() -> None:
    if not _LOADED[0]:
        _LOADED[0] = True
        for module in STANDARD_TWINS:
            importlib.import_module(module)


def kernel_for(agent: Agent) -> BatchKernel | None:
    """The kernel that decides exactly as ``agent`` does, or ``None``."""
    _load_standard()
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
        kernel = _KERNELS.get(base)
        if kernel is not None:
            return kernel if kernel.accepts(cls) else None
    return None


def registered_kernels() -> list[BatchKernel]:
    """Every kernel known so far: the standard twins and those registered."""
    _load_standard()
    return list(dict.fromkeys(_KERNELS.values()))
