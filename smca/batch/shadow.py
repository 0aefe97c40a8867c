"""Shadow mode: the reference cycle run beside every batch decision, and the first
difference named.

With ``BatchMinds(minds, shadow=True)`` (or the environment variable
``SMCA_BATCH_SHADOW=1``, which turns it on for every batch a host builds) each decision
first copies the minds it decides (one deep copy, so what they share stays shared),
lets the batch decide, then decides every robot again with its copy, robot by robot
through :meth:`Mind.decide`, and raises :class:`ShadowMismatch` at the first robot whose
move, decision cost, body request, generator state or mind state differs. It costs a
copy and a per-robot decision per robot and cycle: a mode for tests and for checking a
twin of one's own on a real run, not for measuring.

What is compared of the mind state: ``memory``, the generator and the agents' tunable
parameters for every robot; ``cycle`` and ``last_percept`` too where the robot's group
asks agents without a twin (a group of twins alone leaves the states of its robots
as they were; see :mod:`smca.batch.rows`).
"""

from __future__ import annotations

import copy
import os
from collections.abc import Mapping, Sequence
from dataclasses import fields, is_dataclass
from enum import Enum
from types import BuiltinFunctionType, FunctionType, MappingProxyType, MethodType
from typing import TYPE_CHECKING, Any

import numpy as np

from smca.core.action import Action, Move
from smca.core.agent import Agent
from smca.core.errors import AgentError, SmcaError
from smca.core.mind import Mind
from smca.core.percept import Percept

if TYPE_CHECKING:
    from smca.batch.percepts import PerceptBatch
    from smca.batch.state import BatchDecision

SHADOW_VARIABLE = "SMCA_BATCH_SHADOW"
"""The environment variable that turns shadow mode on for every batch built (``1``)."""


class ShadowMismatch(SmcaError, AssertionError):
    """A batch decided a robot otherwise than its mind decides alone."""


def shadow_by_default() -> bool:
    """Whether :data:`SHADOW_VARIABLE` asks for shadow mode."""
    return os.environ.get(SHADOW_VARIABLE, "").strip() not in ("", "0", "false", "no")


def copies(minds: Sequence[Mind]) -> list[Mind]:
    """Deep copies of ``minds``, made together (what they share, they share)."""
    proxies = [(mind.state, mind.state.agents) for mind in minds]
    try:
        for state, agents in proxies:  # a mappingproxy cannot be deep-copied: a dict can
            state.agents = dict(agents)
        copied = copy.deepcopy(list(minds))
    finally:
        for state, agents in proxies:
            state.agents = agents
    for mind in copied:
        mind.state.agents = MappingProxyType(mind.state.agents)
    return copied


def compare(
    batch: PerceptBatch,
    which: np.ndarray,
    decision: BatchDecision,
    minds: Sequence[Mind],
    reference: dict[int, Mind],
    asks: np.ndarray,
) -> None:
    """Decide each row of ``batch`` again with ``reference[which[row]]`` and raise
    :class:`ShadowMismatch` at the first difference from ``decision`` and ``minds``.
    ``asks[row]`` says whether the row's group asks agents without a twin."""
    for row, index in enumerate(which.tolist()):
        robot = int(batch.index[row])
        where = f"cycle {batch.cycle}, robot {robot} ({minds[index].name!r})"
        try:
            action = reference[index].decide(batch.percept(row))
        except AgentError as error:
            raise ShadowMismatch(f"{where}: alone, {error}; in batch, no error") from error
        code = int(decision.moves[row])
        mine = decision.actions.get(
            row, Action(Move(code), decision_cost=float(decision.decision_costs[row]))
        )
        for name, alone, batched in (
            ("move", action.move.name, Move(code).name),
            ("decision cost", action.decision_cost, float(decision.decision_costs[row])),
            ("power level", action.power_level, mine.power_level),
            ("perception radius", action.perception_radius, mine.perception_radius),
        ):
            if alone != batched:
                raise ShadowMismatch(f"{where}: {name} alone {alone}, in batch {batched}")
        problem = state_difference(reference[index], minds[index], full=bool(asks[row]))
        if problem is not None:
            raise ShadowMismatch(f"{where}: {problem}")


def state_difference(alone: Mind, batched: Mind, *, full: bool) -> str | None:
    """The first difference between two minds' states after a cycle, or ``None``."""
    a, b = alone.state, batched.state
    if a.rng.bit_generator.state != b.rng.bit_generator.state:
        return "the generator's state differs (other random draws)"
    names = ["memory", *(("cycle", "last_percept") if full else ())]
    for name in names:
        found = difference(getattr(a, name), getattr(b, name), f"state.{name}")
        if found is not None:
            return found
    for agent in alone.agents():
        theirs = batched.agent(agent.name).parameters()
        if agent.parameters() != theirs:
            return f"agent {agent.name!r}: parameters alone {agent.parameters()}, in batch {theirs}"
    return None


def difference(a: Any, b: Any, path: str, depth: int = 0) -> str | None:
    """Where ``a`` and ``b`` first differ, or ``None``: numbers and strings by value,
    arrays element by element, percepts field by field, containers and objects through
    their items and public attributes (private ones hold caches), agents by name, up to a
    depth of 8."""
    if a is b:
        return None
    if isinstance(a, Percept) and isinstance(b, Percept):
        return _fields(a, b, path, depth, [f.name for f in fields(Percept) if f.init])
    if type(a) is not type(b):
        return f"{path}: {_shown(a)} alone, {_shown(b)} in batch"
    if isinstance(a, np.ndarray):
        same = a.shape == b.shape and np.array_equal(a, b, equal_nan=a.dtype.kind in "fc")
        return None if same else f"{path}: arrays differ"
    if isinstance(a, np.random.Generator):
        same = a.bit_generator.state == b.bit_generator.state
        return None if same else f"{path}: generator states differ"
    if isinstance(a, float):
        return None if a == b or (a != a and b != b) else f"{path}: {a!r} alone, {b!r} in batch"
    if isinstance(a, str | int | bytes | Enum | type(None)):
        return None if a == b else f"{path}: {_shown(a)} alone, {_shown(b)} in batch"
    if isinstance(a, FunctionType | BuiltinFunctionType | MethodType | type):
        same = _name(a) == _name(b)
        return None if same else f"{path}: {_shown(a)} alone, {_shown(b)} in batch"
    if isinstance(a, Agent):
        return None if a.name == b.name else f"{path}: agent {a.name!r} alone, {b.name!r} in batch"
    if depth >= 8:
        return None
    if isinstance(a, set | frozenset):
        return None if a == b else f"{path}: {_shown(a)} alone, {_shown(b)} in batch"
    if isinstance(a, Mapping):
        if list(a) != list(b):
            return f"{path}: keys {list(a)!r} alone, {list(b)!r} in batch"
        for key in a:
            found = difference(a[key], b[key], f"{path}[{key!r}]", depth + 1)
            if found is not None:
                return found
        return None
    if isinstance(a, list | tuple):
        if len(a) != len(b):
            return f"{path}: {len(a)} items alone, {len(b)} in batch"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            found = difference(x, y, f"{path}[{i}]", depth + 1)
            if found is not None:
                return found
        return None
    if is_dataclass(a):
        return _fields(a, b, path, depth, [f.name for f in fields(a)])
    names = list(getattr(a, "__dict__", {}))
    names += [n for cls in type(a).__mro__ for n in getattr(cls, "__slots__", ())]
    public = [n for n in names if not n.startswith("_")]  # private ones: caches, ids
    return _fields(a, b, path, depth, public)


def _fields(a: Any, b: Any, path: str, depth: int, names: Sequence[str]) -> str | None:
    for name in names:
        x, y = getattr(a, name, _ABSENT), getattr(b, name, _ABSENT)
        found = difference(x, y, f"{path}.{name}", depth + 1)
        if found is not None:
            return found
    return None


def _name(value: Any) -> str:
    function = getattr(value, "__func__", value)
    return f"{getattr(function, '__module__', '')}.{getattr(function, '__qualname__', '')}"


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


_ABSENT = object()
