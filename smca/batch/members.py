"""The minds of one group as a batch decision reads them: each member's agents by
position, its state and its generator."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from types import FunctionType
from typing import Any

import numpy as np

from smca.batch.plan import positions
from smca.batch.state import Generators
from smca.core.agent import Agent, MindState
from smca.core.mind import Mind


class Members:
    """The minds of a group (member ``i`` is ``minds[i]``), their agents numbered bottom
    layer first, and what :meth:`refresh` reads again: their states and generators."""

    def __init__(self, minds: Sequence[Mind]) -> None:
        self.minds = list(minds)
        self.agents = list(map(positions, self.minds))
        """Per member, its agents by position."""
        self.order = np.arange(len(self.minds))
        self._columns: dict[int, list[Agent]] = {}
        self._proposers: dict[int, Callable[..., Any] | None] = {}
        self.dirty: set[int] = set()
        """Members whose agents' parameters a proposal changed during a decision."""
        self.refresh()

    def __len__(self) -> int:
        return len(self.minds)

    def refresh(self) -> None:
        """Read every member's state and generator again (a hook may have reset a mind)."""
        self.states: list[MindState] = [mind.state for mind in self.minds]
        n = len(self.minds)
        self.left: list[Any] = [None] * n
        """Per member, the notes the one loop of :mod:`smca.batch.rows` left its
        state's per-cycle containers holding, where it left them as
        :meth:`MindState.begin_cycle` and those notes leave them (scratch equal to the
        notes, avoid the kinds :attr:`left_avoid`, no body request, the flags of the
        descent reset): ``None`` where it did not. At the next such loop, if the state's
        ``last_percept`` and ``cycle`` are still the view and cycle it left
        (:attr:`left_views`, :attr:`left_cycles`: no decision since) and the notes object
        and kinds are the same, they have nothing to clear: only an agent being asked
        changes them (a host that changes them between cycles calls :meth:`refresh`)."""
        self.left_views: list[Any] = [None] * n
        """Per member, the percept view the last one loop gave it (its
        ``last_percept``); held until the next one replaces it."""
        self.left_cycles: list[int] = [-1] * n
        """Per member, the cycle of the last one loop that asked it."""
        self.left_avoid: frozenset[str] = frozenset()
        """The avoid kinds of the last one loop (one object while they stay the same)."""
        before: Generators | None = getattr(self, "generators", None)
        held = before is not None and before.ahead is not None
        if held:
            before.release()  # a mind's generator may have been replaced: read them afresh
        self.generators = Generators([state.rng for state in self.states])
        if held:
            self.generators.hold()
        self.plain = all(type(state) is MindState for state in self.states)
        """Whether every member's state is a plain :class:`MindState`."""
        self._proposers.clear()

    def column(self, position: int) -> list[Agent]:
        """The agent at ``position`` of every member."""
        column = self._columns.get(position)
        if column is None:
            column = self._columns[position] = [agents[position] for agents in self.agents]
        return column

    def proposer(self, position: int) -> Callable[..., Any] | None:
        """The one ``propose`` function that the agent at ``position`` of every member
        runs (called as ``propose(agent, percept, state)``), or ``None`` where they may
        differ: agents of several classes, an agent with a ``propose`` of its own, a
        class that looks its attributes up its own way. Read when built and on
        :meth:`refresh`, as the agents' parameters are."""
        if position in self._proposers:
            return self._proposers[position]
        column = self.column(position)
        kind = type(column[0])
        function = _function_of(kind, "propose")
        if function is not None and not all(
            type(agent) is kind and "propose" not in getattr(agent, "__dict__", ())
            for agent in column
        ):
            function = None
        self._proposers[position] = function
        return function


def _function_of(kind: type, name: str) -> Callable[..., Any] | None:
    """The plain function ``kind`` defines as its method ``name``, or ``None`` where
    ``instance.name`` may be something else (a descriptor of another kind, an attribute
    lookup of the class's own)."""
    if kind.__getattribute__ is not object.__getattribute__:
        return None
    for klass in kind.__mro__:
        if name in vars(klass):
            method = vars(klass)[name]
            return method if type(method) is FunctionType else None
    return None
