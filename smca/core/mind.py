"""A mind: a society of agents in layers, run top-down each cycle.

The Additive Dominating Structure in code: each cycle control starts at the top
layer. The layer's winning agent either hands control to a lower agent it may
dominate (``Proposal.delegate``), fixes the intended step (``Proposal.action``), or
only tunes lower agents and abstains from choosing. A chosen agent that abstains
leaves the choice to the rest of its layer; a layer that abstains hands control down.
Before all that, every agent that perceives takes in the percept; last, the reflexive
guard turns the intended step into a legal one.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any, NamedTuple

import networkx as nx
import numpy as np

from smca.core.action import Action, Move, as_move
from smca.core.agent import (
    BODY_PARAMETERS,
    Agent,
    Guard,
    MindState,
    Proposal,
    acts_unselected,
    body_problem,
)
from smca.core.dominance import build_dominance_graph, dominance_map
from smca.core.errors import AgentError, MindError, call_agent
from smca.core.layer import Layer
from smca.core.levels import LEVELS, level_rank
from smca.core.percept import Percept
from smca.core.trace import CycleTrace
from smca.core.tunable import DecisionCost, check_value

DEFAULT_DECISION_COSTS: Mapping[str, float] = {
    "reflexive": 0.0,
    "reactive": 0.0,
    "deliberative": 0.1,
    "learning": 0.0,
    "metacontrol": 0.1,
    "metacognition": 0.0,
}
"""Energy a layer costs each cycle it is consulted (or bypassed, see
:data:`CHARGE_BYPASSED_LAYERS`). Summed over a mind's layers they give
the notes' per-mind thinking costs (0, 0, 0.1, 0.1, 0.2, 0.2 for the reflexive ...
metacognition minds), after the artificial-economics idea that higher minds think dearer.
Our default; the SMCA papers give none."""

CHARGE_BYPASSED_LAYERS = True
"""Whether a layer that a higher layer bypasses (by selecting an agent below it) pays its
decision cost in that cycle. The notes price thinking per decision by the level of the
mind that decides (0, 0, 0.1, 0.1, 0.2, 0.2 for the reflexive ... metacognition minds):
the whole society stands behind each decision, so a metacognition mind whose K-line hands
control straight to a BDI agent still pays for its metacontrol and learning layers. With
False only the layers consulted pay, and a mind that skips its layers thinks cheaper
than the mind below it. Our reading of the notes; the SMCA papers give no rule."""


_MOVE_CHOICE = {move: f"move {move.name}" for move in Move}
"""What a trace notes of a chosen move."""


_PLAIN_ACTIONS: dict[tuple[Move, float], Action] = {}
"""Actions without power or radius requests by (move, cost): immutable, so minds share
them rather than build one per robot-cycle."""


class LayerPlan(NamedTuple):
    """One layer as a cycle consults it (see :attr:`Mind.plan`)."""

    layer: Layer
    level: str
    deciding: bool
    volunteers: tuple[Agent, ...]
    names: frozenset[str]


class Mind:
    """A cumulative society of layers, bottom (reflexive) first.

    Args:
        layers: one :class:`Layer` per level, bottom up, starting with ``reflexive``.
        name: what listings and traces call this mind.
        seed: seeds the mind's own random generator (``state.rng``).
        decision_costs: energy per consulted layer, by level name.
        charge_bypassed_layers: a layer bypassed by a higher layer's selection pays its
            cost too (default :data:`CHARGE_BYPASSED_LAYERS`); False charges only the
            layers consulted.
        record_trace: keep every cycle's :class:`CycleTrace` in ``self.trace``.
        trace_limit: keep at most this many cycles of trace (oldest dropped).
    """

    def __init__(
        self,
        layers: Sequence[Layer],
        *,
        name: str | None = None,
        seed: int | np.random.SeedSequence | None = None,
        decision_costs: Mapping[str, float] | None = None,
        charge_bypassed_layers: bool = CHARGE_BYPASSED_LAYERS,
        record_trace: bool = False,
        trace_limit: int = 100_000,
    ) -> None:
        self.layers = list(layers)
        self._check_layers()
        self.name = name or self.layers[-1].level
        self.decision_costs = dict(DEFAULT_DECISION_COSTS)
        if decision_costs:
            unknown = set(decision_costs) - set(LEVELS)
            if unknown:
                raise MindError(
                    f"decision_costs names unknown levels: {', '.join(sorted(unknown))}"
                )
            for level, cost in decision_costs.items():
                try:
                    self.decision_costs[level] = check_value(DecisionCost, cost, level)
                except ValueError as error:
                    raise MindError(f"decision_costs.{error}") from None
        if not isinstance(charge_bypassed_layers, bool):
            raise MindError("charge_bypassed_layers must be true or false")
        self.charge_bypassed_layers = charge_bypassed_layers
        self._dominates = {
            name: frozenset(targets) for name, targets in dominance_map(self.layers).items()
        }
        self._graph: nx.DiGraph | None = None
        self._agents: dict[str, Agent] = {a.name: a for layer in self.layers for a in layer}
        self.guard: Guard = next(a for a in self.layers[0] if isinstance(a, Guard))
        self._perceivers = tuple(
            a for a in self._agents.values() if type(a).perceive is not Agent.perceive
        )
        self._enders = tuple(
            a
            for a in self._agents.values()
            if type(a).on_end is not Agent.on_end or "on_end" in vars(a)
        )
        """The agents that do something when the episode ends (a mind of the standard
        reactive agents has none, and a run ends a thousand minds at a time)."""
        self._plan = self._top_down_plan()
        self.record_trace = record_trace
        self.trace_limit = trace_limit
        self.trace: list[CycleTrace] = []
        self.last_trace: CycleTrace | None = None
        self.seed = seed
        self.state = self._new_state()

    def _top_down_plan(self) -> tuple[LayerPlan, ...]:
        """What a cycle consults, built once: per layer, top down, whether it decides
        (it has agents besides the guard: only then does it cost) and the agents asked
        when no one above selected (not those whose propose acts only when selected)."""
        return tuple(
            LayerPlan(
                layer,
                layer.level,
                any(a is not self.guard for a in layer),
                tuple(a for a in layer if a is not self.guard and acts_unselected(a)),
                frozenset(a.name for a in layer),
            )
            for layer in reversed(self.layers)
        )

    def _new_state(self) -> MindState:
        state = MindState(self.seed)
        state.agents = MappingProxyType(self._agents)
        return state

    def _check_layers(self) -> None:
        if not self.layers:
            raise MindError("a mind needs at least the reflexive layer")
        ranks = [level_rank(layer.level) for layer in self.layers]
        if ranks != sorted(set(ranks)):
            raise MindError("layers must be given bottom up, one per level, without repeats")
        if self.layers[0].level != "reflexive":
            raise MindError("the bottom layer of a mind must be the reflexive layer")
        guards = [a.name for a in self.layers[0] if isinstance(a, Guard)]
        if len(guards) != 1:
            raise MindError(
                f"the reflexive layer needs exactly one Guard agent, found {len(guards)}"
            )

    # -- introspection -------------------------------------------------------------
    @property
    def graph(self) -> nx.DiGraph:
        """The dominance graph (agent -> agents it may dominate), a validated
        ``networkx.DiGraph`` built when first asked for."""
        if self._graph is None:
            self._graph = build_dominance_graph(self.layers)
        return self._graph

    def may_dominate(self, agent: str, other: str) -> bool:
        """Whether agent ``agent`` may hand control to ``other``."""
        return other in self._dominates.get(agent, ())

    def check_delegation(self, agent: str, delegate: str, cycle: int) -> None:
        """Raise the :class:`AgentError` of ``agent`` handing control to ``delegate``
        where the structure does not let it."""
        if not self.may_dominate(agent, delegate):
            raise AgentError(agent, cycle, f"delegated to {delegate!r}, which it may not dominate")

    @property
    def level(self) -> str:
        """The highest level in this mind."""
        return self.layers[-1].level

    @property
    def levels(self) -> list[str]:
        return [layer.level for layer in self.layers]

    def agent(self, name: str) -> Agent:
        try:
            return self._agents[name]
        except KeyError:
            raise KeyError(f"this mind has no agent named {name!r}") from None

    def agents(self) -> list[Agent]:
        return list(self._agents.values())

    def layer(self, level: str) -> Layer:
        for layer in self.layers:
            if layer.level == level:
                return layer
        raise KeyError(f"this mind has no {level} layer")

    # -- running -------------------------------------------------------------------
    def reset(self, seed: int | np.random.SeedSequence | None = None) -> None:
        """Start a new episode: fresh state and generator, agents forget their episode."""
        if seed is not None:
            self.seed = seed
        self.state = self._new_state()
        self.trace = []
        self.last_trace = None
        for agent in self._agents.values():
            call_agent(agent, "reset", self.state.cycle)

    def end(self, died: bool) -> None:
        """Tell every agent the body's episode is over (those that take note of it)."""
        for agent in self._enders:
            try:
                call_agent(agent, "on_end", self.state.cycle, self.state, died)
            except AgentError as error:
                last = self.state.last_percept
                if error.robot is None and last is not None:
                    error.robot = last.extras.get("robot")
                raise

    def decide(self, percept: Percept) -> Action:
        """Run one top-down cycle of the Additive Dominating Structure: :meth:`begin`,
        :meth:`perceive`, :meth:`descend` and :meth:`conclude`.

        An agent that raises or returns something unusable stops it with an
        :class:`AgentError` naming the agent, the cycle and the robot (the percept's
        ``extras["robot"]``, where the world numbers its robots).
        """
        try:
            record = self.begin(percept)
            if self._perceivers:
                self.perceive(percept)
            intended, cost = self.descend(percept, record)
            action = self.conclude(percept, record, intended, cost)
        except AgentError as error:
            if error.robot is None:
                error.robot = percept.extras.get("robot")
            raise
        self.last_trace = record
        if self.record_trace:
            self.trace.append(record)
            if len(self.trace) > self.trace_limit:
                del self.trace[: len(self.trace) - self.trace_limit]
        state = self.state
        state.last_percept = percept
        state.last_trace = record
        return action

    # -- the steps of a cycle ------------------------------------------------------
    @property
    def plan(self) -> tuple[LayerPlan, ...]:
        """What a cycle consults, layer by layer, top down (built once, read-only)."""
        return self._plan

    @property
    def perceivers(self) -> tuple[Agent, ...]:
        """The agents that take in every percept (they override ``perceive``), in order."""
        return self._perceivers

    def begin(self, percept: Percept) -> CycleTrace:
        """Begin the state's cycle (its per-cycle blackboard renewed); the cycle's trace."""
        self.state.begin_cycle(percept.cycle)
        return CycleTrace(percept.cycle)

    def perceive(self, percept: Percept) -> None:
        """Every perceiving agent takes in ``percept``, bottom up."""
        state = self.state
        for agent in self._perceivers:
            call_agent(agent, "perceive", state.cycle, percept, state)

    def descend(
        self,
        percept: Percept,
        record: CycleTrace,
        start: int = 0,
        selected: str | None = None,
        selector: str | None = None,
        cost: float = 0.0,
    ) -> tuple[Action | None, float]:
        """The layers of :attr:`plan` from ``start`` on: the intended action (``None``
        when every layer abstains) and the decision cost, ``cost`` included. ``selected``
        is an agent a higher layer (its ``selector``) chose."""
        state = self.state
        costs = self.decision_costs
        plan = self._plan
        for index in range(start, len(plan)):
            layer, level, deciding, volunteers, names = plan[index]
            if selected is not None:
                if selected not in names:
                    if deciding and self.charge_bypassed_layers:
                        cost += costs[level]  # bypassed by the selection above: still paid
                    continue
                candidates = (layer[selected],)
                state.delegated, state.selected_by = True, selector
            else:
                if not deciding:
                    continue
                candidates = volunteers
                state.delegated, state.selected_by = False, None
            cost += costs[level]
            result = layer.arbitrate(candidates, percept, state)
            if result is None and selected is not None:
                record.add(level, selected, "abstain", "nothing to do; its layer decides")
                others = [a for a in volunteers if a.name != selected]
                selected = None
                state.delegated, state.selected_by = False, None
                result = layer.arbitrate(others, percept, state) if others else None
            if result is None:
                continue
            agent, proposal = result
            outcome = self.follow(level, agent, proposal, record)
            if type(outcome) is str:
                selected, selector = outcome, agent.name
            elif outcome is not None:
                return outcome, cost
            else:
                selected = None
        return None, cost

    def follow(
        self, level: str, agent: Agent, proposal: Proposal, record: CycleTrace
    ) -> Action | str | None:
        """Carry out the proposal that won a layer: its adjustments first, then the
        intended :class:`Action`, or the name of the lower agent it hands control to
        (checked against the structure), or ``None`` when it only tuned."""
        for key, value in proposal.adjust.items():
            try:
                self.adjust(key, value, by=agent.name)
            except (TypeError, ValueError) as error:  # the parameter's range refused it
                detail = " ".join(str(error).split())
                raise AgentError(
                    agent.name, self.state.cycle, f"adjusts {key!r}: {detail}"
                ) from None
        delegate = proposal.delegate
        if delegate is not None:
            self.check_delegation(agent.name, delegate, self.state.cycle)
            record.add(level, agent.name, f"select {delegate}", proposal.reason)
            return delegate
        intended = proposal.action
        if intended is not None:  # checked by checked_proposal(): an Action with a Move
            record.add(level, agent.name, _MOVE_CHOICE[intended.move], proposal.reason)
            return intended
        changes = ", ".join(f"{k}={v}" for k, v in proposal.adjust.items()) or "nothing"
        record.add(level, agent.name, f"adjust {changes}", proposal.reason)
        return None

    def conclude(
        self, percept: Percept, record: CycleTrace, intended: Action | None, cost: float
    ) -> Action:
        """The guard's legal step for the intended one, and the cycle's action."""
        state = self.state
        intent = intended.move if intended is not None else Move.STAY
        state.intent = intent
        guard = self.guard
        legal, why = call_agent(guard, "legalise", state.cycle, percept, state, intent)
        move = legal if type(legal) is Move else as_move(legal)
        if move is None:
            raise AgentError(
                guard.name, state.cycle, f"legalise() did not return a Move: {legal!r}"
            )
        record.add("reflexive", guard.name, _MOVE_CHOICE[move], why)
        requests = state.requests
        for level, name, parameter, value, reason in requests:
            record.add(level, name, f"body {parameter}={value}", reason)
        action = self.action(move, intended, state.body, cost)
        record.action = action
        record.decision_cost = cost
        return action

    @staticmethod
    def action(move: Move, intended: Action | None, body: Mapping[str, Any], cost: float) -> Action:
        """The cycle's :class:`Action`: the legal ``move``, the intended action's power
        level (else the body's request) and the body's perception radius request."""
        power = intended.power_level if intended is not None else None
        if not body and power is None and type(cost) is float:  # the usual cycle: shared
            key = (move, cost)
            action = _PLAIN_ACTIONS.get(key)
            if action is None:
                if len(_PLAIN_ACTIONS) >= 4096:
                    _PLAIN_ACTIONS.clear()
                action = _PLAIN_ACTIONS[key] = Action(move=move, decision_cost=cost)
            return action
        if power is None:
            power = body.get("power_level")
        return Action(
            move=move,
            power_level=power,
            perception_radius=body.get("perception_radius"),
            decision_cost=cost,
        )

    def adjust(self, key: str, value: Any, by: str = "user") -> None:
        """Change ``"agent.param"`` (a tunable parameter) or ``"body.<request>"``; a
        value the parameter refuses raises ``ValueError`` (from a proposal, an
        :class:`AgentError` naming the agent)."""
        target, _, param = key.partition(".")
        if target == "body":
            if param not in BODY_PARAMETERS:
                raise AgentError(by, self.state.cycle, f"unknown body request {param!r}")
            problem = body_problem(param, value)
            if problem is not None:
                raise ValueError(problem)
            self.state.body[param] = value
            return
        if target not in self._agents:
            raise AgentError(by, self.state.cycle, f"adjusts {key!r}: no agent {target!r}")
        agent = self._agents[target]
        if param not in agent.tunable:
            raise AgentError(
                by, self.state.cycle, f"adjusts {key!r}: {param!r} is not tunable on {target!r}"
            )
        setattr(agent, param, value)

    def __repr__(self) -> str:
        return f"Mind({self.name!r}, levels={self.levels})"
