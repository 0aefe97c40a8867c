"""The state a :class:`~smca.core.mind.Mind` keeps for its robot, which a batch decision
can begin lazily.

Deciding many robots together asks an agent without a batch twin robot by robot, with
that robot's own state. Beginning a cycle the way :meth:`MindState.begin_cycle` does
costs little; what the twins' agents would have written into the per-cycle containers
(the senses' ``scratch`` notes, the harm avoider's ``avoid`` kinds) costs more, and most
agents never look. So a batch leaves those containers out, and the first time an agent
asks for one they are filled exactly as deciding alone would have left them.
"""

from __future__ import annotations

from typing import Any

from smca.core.agent import MindState

PER_CYCLE = frozenset({"scratch", "avoid", "body", "requests"})
"""The containers :meth:`MindState.begin_cycle` renews, which a batch may fill on demand."""


class RobotState(MindState):
    """The :class:`MindState` of a mind's robot.

    While a batch decides the robot, ``_deferred`` holds what fills the per-cycle
    containers on first use, and ``last_trace`` (which a batch does not keep) reads as
    ``None`` outside the decision; an agent that reads it during one is told to declare
    ``reads_trace`` (see :class:`~smca.core.agent.Agent`).
    """

    def __getattr__(self, name: str) -> Any:  # only called when the attribute is missing
        deferred = self.__dict__.get("_deferred")
        if deferred is not None:
            rows, row = deferred
            if name in PER_CYCLE:
                rows.materialize(row)
                return self.__dict__[name]
            if name == "last_trace":
                return rows.last_trace(self)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
