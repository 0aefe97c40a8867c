"""Agents, their proposals, and the mind's shared state.

An agent is a small object with a name, a level and one job. Each cycle the mind may
ask it for a :class:`Proposal`; it answers ``None`` to abstain and hand control down.
A subclass overrides :meth:`Agent.propose` and nothing else.
"""

from __future__ import annotations

import difflib
import numbers
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache
from types import MappingProxyType
from typing import Any, ClassVar, TypeVar

import numpy as np

from smca.core.action import Action, Move, as_move
from smca.core.errors import AgentError, MindError
from smca.core.percept import Percept

F = TypeVar("F")

NO_CHANGES: Mapping[str, Any] = MappingProxyType({})
"""The ``adjust`` of a proposal that changes nothing (one shared, read-only mapping)."""
_STEPS = {move: Action(move=move) for move in Move}
"""An :class:`Action` per move (actions are immutable, so proposals can share them)."""

BODY_PARAMETERS = ("perception_radius", "power_level", "reposition")
"""What an agent may ask of the body (``"body.<name>"`` adjustments, :meth:`MindState.request`)."""


def body_problem(parameter: str, value: Any) -> str | None:
    """What is wrong with asking the body for ``parameter`` = ``value`` (both requests
    are whole numbers, not negative: a radius, a power level), or None."""
    if not isinstance(value, numbers.Integral) or isinstance(value, bool):
        return f"{parameter} must be a whole number, got {value!r}"
    if value < 0:
        return f"{parameter} must not be negative, got {value}"
    return None


@dataclass(frozen=True, slots=True)
class Proposal:
    """What an agent offers the mind this cycle.

    A proposal dominates in one of two ways (or both): by ``delegate``-ing control to a
    lower agent it may dominate, or by ``adjust``-ing lower agents' parameters
    (``{"agent_name.param": value}``; ``"body.perception_radius"`` asks the body).
    A proposal with an ``action`` fixes the intended step, which the reflexive
    layer still turns into a legal move. ``reason`` is kept in the decision trace.
    """

    reason: str
    delegate: str | None = None
    action: Action | None = None
    adjust: Mapping[str, Any] = field(default_factory=lambda: NO_CHANGES)

    @classmethod
    def select(cls, agent: str, reason: str, **adjust: Any) -> Proposal:
        return cls(reason=reason, delegate=agent, adjust=dict(adjust))

    @classmethod
    def act(cls, move: Move | int, reason: str) -> Proposal:
        """Step ``move``: a :class:`Move` or its code, an int in 0..8 (``Discrete(9)``)."""
        if type(move) is Move:
            return cls(reason, None, _STEPS[move])
        converted = as_move(move)
        # Anything else is kept as given, for the mind to reject naming the agent.
        action = Action(move=move) if converted is None else _STEPS[converted]
        return cls(reason, None, action)

    @classmethod
    def tune(cls, reason: str, changes: Mapping[str, Any]) -> Proposal:
        return cls(reason=reason, adjust=dict(changes))


def checked_proposal(agent: Agent, proposal: object, cycle: int) -> Proposal | None:
    """What ``agent.propose`` returned, checked in the one place minds (and
    :func:`smca.testing.check_agent`) check it: ``None``, or a :class:`Proposal` whose
    fields have the right types, with a move code (an int in 0..8) turned into its
    :class:`Move`. Anything else is an :class:`AgentError` naming the agent and cycle."""
    if proposal is None:
        return None
    if type(proposal) is not Proposal and not isinstance(proposal, Proposal):
        raise AgentError(
            agent.name,
            cycle,
            f"returned {type(proposal).__name__} {_shown(proposal, typed=False)}; "
            f"propose() returns a Proposal or None",
        )
    action = proposal.action
    if action is not None and (
        type(action) is not Action
        or type(action.move) is not Move
        or not (action.power_level is None or type(action.power_level) is int)
    ):
        proposal = replace(proposal, action=_checked_action(agent, action, cycle))
    if type(proposal.reason) is not str:
        raise AgentError(
            agent.name, cycle, f"gave the reason {_shown(proposal.reason)}; a reason is a str"
        )
    delegate = proposal.delegate
    if delegate is not None and type(delegate) is not str:
        raise AgentError(
            agent.name, cycle, f"delegated to {_shown(delegate)}; name the agent (a str)"
        )
    adjust = proposal.adjust
    if type(adjust) is not MappingProxyType and not isinstance(adjust, Mapping):
        raise AgentError(
            agent.name, cycle, f"adjusts {_shown(adjust)}; adjust maps 'agent.param' to values"
        )
    return proposal


def _checked_action(agent: Agent, action: object, cycle: int) -> Action:
    if not isinstance(action, Action):
        move = as_move(action)
        if move is None:
            raise AgentError(
                agent.name,
                cycle,
                f"proposed the action {_shown(action)}; an action is an Action, a Move "
                f"or a move code (an int in 0..8)",
            )
        return Action(move=move)
    move = as_move(action.move)
    if move is None:
        raise AgentError(
            agent.name,
            cycle,
            f"proposed the move {_shown(action.move)}; a move is a Move or its code, an int "
            f"in 0..8 (0 stay, 1 N, 2 NE, ... 8 NW)",
        )
    power = action.power_level
    if power is not None and type(power) is not int:
        if isinstance(power, bool) or not isinstance(power, int | np.integer):
            raise AgentError(
                agent.name, cycle, f"proposed the power level {_shown(power)}; it is an int"
            )
        power = int(power)
    return replace(action, move=move, power_level=power)


def _shown(value: object, typed: bool = True) -> str:
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{text} (a {type(value).__name__})" if typed else text


def check_kind_names(agents: Iterable[Agent], legend: Mapping[str, int]) -> None:
    """Raise :class:`MindError` naming the first agent that refers to a cell kind the
    world's ``legend`` lacks (see :meth:`Agent.kind_names`), and the nearest kind."""
    for agent in agents:
        for kind in sorted(agent.kind_names()):
            if kind in legend:
                continue
            near = difflib.get_close_matches(kind, list(legend), n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise MindError(
                f"agent {agent.name!r} names the kind {kind!r}, which this world has not"
                f"{hint}; its kinds are {', '.join(legend)}"
            )


def check_initialised(agent: Agent) -> None:
    """Raise :class:`MindError` if ``agent``'s ``__init__`` skipped ``Agent.__init__``."""
    missing = [attribute for attribute in ("name", "dominates") if not hasattr(agent, attribute)]
    if missing:
        raise MindError(
            f"{type(agent).__name__} has no {' and no '.join(missing)}: its __init__ must "
            f"call super().__init__(...), which sets the agent's name and dominates"
        )


class MindState:
    """The blackboard a mind's agents share.

    ``memory`` lives for the whole episode (beliefs, plans, monitors); ``scratch`` is
    cleared every cycle (caches such as a path map). ``avoid`` lists kind names the
    reflexive layer must treat as blocked this cycle. ``delegated`` tells the agent
    being asked whether a higher layer chose it (so it should act on the higher
    layer's behalf) or it is acting on its own initiative.

    The per-cycle containers (``scratch``, ``avoid``, ``body``, ``requests``) are the
    state's own for the whole episode: each cycle begins by clearing them in place
    (:meth:`begin_cycle`), deciding alone or in batch. An agent that keeps one keeps
    the robot's current container, emptied when the next cycle begins; to keep what it
    held, keep a copy (``dict(state.scratch)``, ``set(state.avoid)``) or write it to
    ``memory``. Change them while an agent is being asked (``perceive``, ``propose``);
    a host that changes them between cycles calls ``BatchMinds.refresh`` (as
    :class:`~fungus_world.hosting.Simulation` does after its hook).
    """

    def __init__(self, seed: int | np.random.SeedSequence | None = None) -> None:
        self.rng = np.random.default_rng(seed)
        self.cycle = 0
        self.memory: dict[str, Any] = {}
        self.scratch: dict[str, Any] = {}
        self.avoid: set[str] = set()
        self.delegated = False
        self.selected_by: str | None = None
        self.intent: Move | None = None
        self.body: dict[str, Any] = {}
        self.requests: list[tuple[str, str, str, Any, str]] = []
        """This cycle's :meth:`request` calls: (level, agent, parameter, value, reason)."""
        self.last_percept: Percept | None = None
        self.last_trace: Any = None
        """The previous cycle's :class:`~smca.core.trace.CycleTrace` (who was in control)."""
        self.agents: Mapping[str, Agent] = MappingProxyType({})
        """The mind's agents by name, so higher layers can read lower layers' parameters."""

    def begin_cycle(self, cycle: int) -> None:
        """Begin cycle ``cycle``: the per-cycle containers cleared in place (the same
        objects all episode), the flags of the last cycle's descent reset."""
        self.cycle = cycle
        self.scratch.clear()
        self.avoid.clear()
        self.delegated = False
        self.selected_by = None
        self.intent = None
        self.body.clear()
        self.requests.clear()

    def request(self, agent: Agent, parameter: str, value: Any, reason: str = "") -> None:
        """Ask the body for ``parameter`` (one of :data:`BODY_PARAMETERS`) this cycle, without
        taking control: an agent that abstains can still set, say, the transmit power while
        a lower layer chooses the move. The request goes into the cycle's trace."""
        if parameter not in BODY_PARAMETERS:
            raise AgentError(agent.name, self.cycle, f"unknown body request {parameter!r}")
        problem = body_problem(parameter, value)
        if problem is not None:
            raise AgentError(agent.name, self.cycle, problem)
        self.body[parameter] = value
        self.requests.append((agent.level, agent.name, parameter, value, reason))


def only_when_selected(propose: F) -> F:
    """Mark a ``propose`` that abstains unless a higher layer selected its agent
    (``state.delegated``), as the relative movers and the senses do: a mind then does
    not ask it on its own initiative, which saves a call per agent and cycle. The mark
    belongs to the method, so a subclass that overrides ``propose`` without marking it
    again is asked as usual."""
    propose.only_when_selected = True  # type: ignore[attr-defined]
    return propose


def acts_unselected(agent: Agent) -> bool:
    """Whether ``agent`` may act on its own initiative (its ``propose`` is not marked
    :func:`only_when_selected`)."""
    return not getattr(type(agent).propose, "only_when_selected", False)


_ROLE = re.compile(r":[a-z]+(?::[a-z]+)?:`~?([^`<]*?)(?:\s*<[^>]*>)?`")
_LITERAL = re.compile(r"``([^`]*)``")


def plain_summary(doc: str | None) -> str:
    """The first paragraph of a docstring on one line, without reStructuredText markup
    (``:class:`~a.b.C``` becomes ``C``, a double-quoted literal its text)."""
    paragraph = (doc or "").strip().split("\n\n", 1)[0]
    text = " ".join(paragraph.split())
    text = _ROLE.sub(lambda m: m.group(1).rsplit(".", 1)[-1], text)
    return _LITERAL.sub(r"\1", text)


@lru_cache(maxsize=1024)
def _snake(name: str) -> str:
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).lower()


class Agent:
    """Base of every SMCA agent.

    Attributes:
        name: unique within a mind; defaults to the snake-cased class name.
        level: one of :data:`smca.core.levels.LEVELS`, fixed by each layer's base class.
        dominates: names of lower agents this agent may hand control to; ``None``
            means every agent of the next lower layer in the mind.
        tunable: attribute names a higher layer may change at run time.

    What an agent may keep between calls: a percept (percepts are immutable; a batch's
    view of one robot shows that robot's cycle for good) and anything it copied. The
    state's per-cycle containers are the robot's own, cleared in place when each cycle
    begins (:class:`MindState`): one kept from an earlier call holds this cycle's
    entries, not the ones it held then.
    """

    level: ClassVar[str] = ""
    tunable: ClassVar[tuple[str, ...]] = ()
    reads_trace: ClassVar[bool] = False
    """Whether the agent reads ``state.last_trace``, which batch deciding does not keep:
    minds holding one are decided robot by robot."""

    def __init__(self, name: str | None = None, *, dominates: Sequence[str] | None = None):
        self.name = name or _snake(type(self).__name__)
        self.dominates = tuple(dominates) if dominates is not None else None

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        """Offer a proposal for this cycle, or ``None`` to abstain."""
        raise NotImplementedError(f"{type(self).__name__} must override propose()")

    def perceive(self, percept: Percept, state: MindState) -> None:
        """Take in the percept before anyone decides; called every cycle on every agent
        that overrides it, whichever layer dominates (senses, belief revision, hazards)."""

    def reset(self) -> None:
        """Forget per-episode state; called when the mind is reset."""

    def on_end(self, state: MindState, died: bool) -> None:
        """Called once when the body's episode ends (death or time out)."""

    def kind_names(self) -> frozenset[str]:
        """The cell kinds this agent refers to by name, for a host to check against its
        world's legend before a run (a misspelt kind would leave the agent idle): by
        default the names in its ``kinds`` and ``avoid`` attributes."""
        names: set[str] = set()
        for attribute in ("kinds", "avoid"):
            value = getattr(self, attribute, None)
            if isinstance(value, tuple | list | set | frozenset):
                names.update(item for item in value if isinstance(item, str))
        return frozenset(names)

    def parameters(self) -> dict[str, Any]:
        """Current values of the tunable parameters."""
        return {key: getattr(self, key) for key in self.tunable}

    def describe(self) -> str:
        """One line for listings: the first paragraph of the class docstring, as plain
        text (reStructuredText roles and literals unwrapped)."""
        return plain_summary(type(self).__doc__) or type(self).__name__

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r})"


class Guard(Agent):
    """The reflexive agent that turns any intended step into a legal one.

    Every mind has exactly one guard in its reflexive layer; the mind calls it last,
    every cycle, whichever layer dominated.
    """

    level: ClassVar[str] = "reflexive"

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        return None

    def legalise(self, percept: Percept, state: MindState, move: Move) -> tuple[Move, str]:
        """The legal move closest to ``move``, and why it was chosen."""
        raise NotImplementedError
