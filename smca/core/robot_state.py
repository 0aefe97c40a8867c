"""A robot's mind state, begun lazily by a batch decision.

Deciding many robots together asks an agent without a batch twin robot by robot, with
that robot's own state. Beginning a cycle the way :meth:`MindState.begin_cycle` does
costs little; what the twins' agents would have written into the per-cycle containers
(the senses' ``scratch`` notes, the harm avoider's ``avoid`` kinds) costs more, and most
agents never look. So a batch leaves those containers out, and the first time an agent
asks for one they are filled exactly as deciding alone would have left them.

While its containers are left out, the state is a :class:`DeferredState` (the same
object, its class switched): attribute reads on a class with ``__getattr__`` are slower,
so the state is a plain :class:`MindState` again as soon as they are filled, and they
are filled before any attribute is set. So a state still deferred after an agent was
asked is one nobody wrote to: the batch reads its class, not its fields.
"""

from __future__ import annotations

from typing import Any, NoReturn, Protocol

from smca.core.agent import MindState
from smca.core.errors import MindError

PER_CYCLE = ("scratch", "avoid", "body", "requests")
"""The containers :meth:`MindState.begin_cycle` renews, which a batch may fill on demand."""
RESOLVED = ("cycle", "intent", "last_percept", "last_trace")
"""What a left-out state reads from the batch decision instead of keeping it: this way a
robot whose agents look at nothing costs the batch no writes to its state."""


class Filler(Protocol):
    """What fills a left-out state: its group of minds (``key`` is its member)."""

    def materialize(self, key: int) -> None: ...

    def resolve(self, key: int, name: str) -> Any: ...


class DeferredState(MindState):
    """A :class:`MindState` whose per-cycle containers are filled on first use, and whose
    :data:`RESOLVED` fields are read from the batch decision in ``_deferred``."""

    def __getattr__(self, name: str) -> Any:  # only called when the attribute is missing
        deferred = self.__dict__.get("_deferred")
        if deferred is not None:
            if name in PER_CYCLE:
                deferred[0].materialize(deferred[1])
                return self.__dict__[name]
            if name in RESOLVED:
                return deferred[0].resolve(deferred[1], name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def __setattr__(self, name: str, value: Any) -> None:
        if name != "__class__":
            deferred = self.__dict__.get("_deferred")
            if deferred is not None:
                deferred[0].materialize(deferred[1])  # a plain MindState from here on
        object.__setattr__(self, name, value)


def defer(state: MindState, filler: Filler, key: int) -> bool:
    """Leave out ``state``'s per-cycle containers until ``filler.materialize(key)``, and its
    cycle and intent (``last_percept`` and ``last_trace`` stay for this cycle); ``False``
    when ``state`` is of a class of its own (a user's), which is left alone."""
    if type(state) is not MindState and type(state) is not DeferredState:
        return False
    d = state.__dict__
    for name in PER_CYCLE:
        d.pop(name, None)
    d.pop("cycle", None)
    d.pop("intent", None)
    d["_deferred"] = (filler, key)
    state.__class__ = DeferredState
    return True


def undefer(state: MindState) -> None:
    """``state`` as a plain :class:`MindState`, what was left out read in (its containers
    must be there)."""
    d = state.__dict__
    deferred = d.pop("_deferred", None)
    if deferred is not None:
        filler, key = deferred
        for name in RESOLVED:
            if name not in d:
                d[name] = filler.resolve(key, name)
    state.__class__ = MindState


class NoTrace:
    """What ``state.last_trace`` holds after a cycle decided in batch, which keeps no
    trace: using it (anything but ``is``) says so."""

    __slots__ = ()

    def _refuse(self, *args: Any) -> NoReturn:
        raise MindError(
            "state.last_trace: deciding in batch keeps no decision trace; give the agent "
            "class that reads it reads_trace = True (its minds are then decided robot by "
            "robot) or decide with batch=False"
        )

    def __getattr__(self, name: str) -> NoReturn:
        self._refuse()

    __bool__ = __iter__ = __len__ = __str__ = _refuse

    def __repr__(self) -> str:
        return "NO_TRACE"


NO_TRACE = NoTrace()
