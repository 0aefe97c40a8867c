"""A robot's mind state, begun lazily by a batch decision.

Deciding many robots together asks an agent without a batch twin robot by robot, with
that robot's own state. Beginning a cycle the way :meth:`MindState.begin_cycle` does
costs little; what the twins' agents would have written into the per-cycle containers
(the senses' ``scratch`` notes, the harm avoider's ``avoid`` kinds) costs more, and most
agents never look. So a batch leaves those containers out, and the first time an agent
asks for one they are filled exactly as deciding alone would have left them.

While its containers are left out, the state is a :class:`DeferredState` (the same
object, its class switched): attribute reads on a class with ``__getattr__`` are slower,
so the state is a plain :class:`MindState` again as soon as they are filled.
"""

from __future__ import annotations

from typing import Any, NoReturn, Protocol

from smca.core.agent import MindState
from smca.core.errors import MindError

PER_CYCLE = ("scratch", "avoid", "body", "requests")
"""The containers :meth:`MindState.begin_cycle` renews, which a batch may fill on demand."""


class Filler(Protocol):
    def materialize(self, row: int) -> None: ...


class DeferredState(MindState):
    """A :class:`MindState` whose per-cycle containers are filled on first use (by the
    batch decision in ``_deferred``)."""

    def __getattr__(self, name: str) -> Any:  # only called when the attribute is missing
        deferred = self.__dict__.get("_deferred")
        if deferred is not None and name in PER_CYCLE:
            deferred[0].materialize(deferred[1])
            return self.__dict__[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")


def defer(state: MindState, filler: Filler, row: int) -> bool:
    """Leave out ``state``'s per-cycle containers until ``filler.materialize(row)``;
    ``False`` when ``state`` is of a class of its own (a user's), which is left alone."""
    if type(state) is not MindState and type(state) is not DeferredState:
        return False
    d = state.__dict__
    for name in PER_CYCLE:
        d.pop(name, None)
    d["_deferred"] = (filler, row)
    state.__class__ = DeferredState
    return True


def undefer(state: MindState) -> None:
    """``state`` as a plain :class:`MindState` (its containers must be there)."""
    state.__dict__.pop("_deferred", None)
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
