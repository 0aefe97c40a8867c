"""Agents without a batch twin, asked robot by robot inside a batch decision.

Each is asked at its place in the Additive Dominating Structure, with the robot's
percept (a :class:`~smca.batch.percepts.RowPercept`) and its mind's own state, begun
for the cycle as deciding alone would begin it. What the twins' agents would have
written into that state by then (the senses' notes, the avoided kinds) is written only
if an agent looks: their own ``perceive`` runs for that robot then (see
:mod:`smca.core.robot_state`).

The answer joins the batch: an abstention leaves the robot to the agents below, an
action decides it, and the kinds the agent adds to ``state.avoid`` reach the guard.
Anything the twins cannot follow from there (a delegation, a proposal that only tunes,
a changed note a twin's agent reads, a kind taken out of the avoid set) makes the rest
of that robot's cycle run robot by robot, through the mind's own code from that point
on. Either way the robot makes exactly the moves, costs and random draws it would make
alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from sys import getrefcount
from typing import TYPE_CHECKING, Any

import numpy as np

from smca.batch.percepts import PerceptBatch, RowPercept
from smca.core.action import Action, Move
from smca.core.agent import Agent, MindState, Proposal, checked_proposal
from smca.core.errors import AgentError
from smca.core.layer import ask, raised
from smca.core.mind import Mind
from smca.core.percept import Percept
from smca.core.robot_state import NO_TRACE, DeferredState, defer, undefer
from smca.core.trace import CycleTrace

if TYPE_CHECKING:
    from smca.batch.group import MindGroup
    from smca.batch.plan import RowStep, Tier
    from smca.batch.state import BatchState

_MISSING = object()


class _Seen:
    """A robot whose per-cycle containers exist this cycle: how far the twins' perceive
    steps have been replayed into them, and what the twins assume of them."""

    __slots__ = ("avoid", "cursor", "watched")

    def __init__(self) -> None:
        self.cursor = 0
        self.avoid: set[str] = set()
        self.watched: dict[str, Any] = {}


class RowAsker:
    """Asks the agents without a twin of one group decision, robot by robot."""

    def __init__(self, group: MindGroup, state: BatchState) -> None:
        batch = state.batch
        m = len(batch)
        self.group = group
        self.state = state
        self.batch = batch
        self.cycle = batch.cycle
        self.members: list[int] = state._members.tolist()
        self.whole = bool(m == len(group.minds) and (state._members == group.order).all())
        """Whether row ``j`` is member ``j`` (the group's whole batch)."""
        self.minds = group.minds
        self.agents = group.agents
        self.robot_states = group.states
        self.percepts: list[Percept | None] = [None] * m
        self.states: list[MindState | None] = [None] * m
        self.fresh: list[int] = []
        """Rows whose state was a plain one at the start of this cycle."""
        self.seen: dict[int, _Seen] = {}
        self.step = 0
        """Perceive steps run so far (those before it may be replayed for a robot)."""
        self.solo: dict[int, Action] = {}
        """Rows decided robot by robot from some point on: their whole action."""
        self.solo_from_start: list[int] = []
        self.intended: dict[int, Action] = {}
        """Rows an agent without a twin decided with an action, which the batch's guard
        makes legal."""
        self.all_begun = False
        self._asking = 0
        """The row being asked (for the robot an error names)."""
        self._new_avoid: dict[frozenset[int], list[int]] = {}
        self._row_of: dict[int, int] | None = None

    # -- a robot's percept and state -----------------------------------------------
    def percept(self, row: int) -> Percept:
        """Row ``row``'s percept, the same object all cycle long."""
        percept = self.percepts[row]
        if percept is None:
            percept = self.percepts[row] = self._fresh_view(row)
        return percept

    def _fresh_view(self, row: int) -> Percept:
        """A view of row ``row``: last cycle's view of the same robot, pointed at this row,
        when nothing but the group holds it any more, or a new one."""
        views, member = self.group.views, self.members[row]
        view = views[member]
        if view is not None and getrefcount(view) == 3:  # views, ``view`` and the call
            view._at = (self.batch, row)
            view._counts = None
            return view
        view = views[member] = _new(RowPercept)
        view._at = (self.batch, row)
        return view

    def row_of(self, member: int) -> int | None:
        """The row of ``member`` in this decision, if it has one."""
        if self.whole:
            return member if member < len(self.members) else None
        if self._row_of is None:
            self._row_of = {m: r for r, m in enumerate(self.members)}
        return self._row_of.get(member)

    def begin(self, row: int) -> MindState:
        """The robot's state, begun for this cycle (its per-cycle containers deferred)."""
        state = self.states[row]
        if state is not None:
            return state
        state = self.states[row] = self.robot_states[self.members[row]]
        if type(state) is not DeferredState:  # not left out last cycle
            self._begin_anew(row, state)
            d = state.__dict__
            d["delegated"] = False
            d["selected_by"] = None
        # else: untouched since its last cycle, which left it own-initiative
        return state

    def _begin_anew(self, row: int, state: MindState) -> None:
        if defer(state, self.group, self.members[row]):
            self.fresh.append(row)
        else:  # a state of the user's own class: begin it all now
            state.begin_cycle(self.cycle)
            self._fill(row, state)

    def percept_of(self, member: int) -> Percept | None:
        """The percept member ``member`` had in this decision (a new view)."""
        row = self.row_of(member)
        return None if row is None else _view(self.batch, row)

    def materialize(self, row: int) -> None:
        """Create the robot's per-cycle containers as deciding alone would have them now
        (called, through its group, by :class:`~smca.core.robot_state.DeferredState` on
        first use)."""
        state = self.states[row]
        if state is None:  # not asked in this decision: left out since an earlier one
            state = self.states[row] = self.robot_states[self.members[row]]
        d = state.__dict__
        d["scratch"], d["avoid"], d["body"], d["requests"] = {}, set(), {}, []
        undefer(state)
        self._fill(row, state)

    def _fill(self, row: int, state: MindState) -> None:
        self.seen[row] = _Seen()
        self._catch_up(row, state)

    def _catch_up(self, row: int, state: MindState) -> None:
        """Run, robot by robot, the twins' perceive steps this robot's containers miss."""
        seen = self.seen[row]
        if seen.cursor < self.step:
            percept = self.percept(row)
            agents = self.agents[self.members[row]]
            steps = self.group.perceive_steps
            for index in range(seen.cursor, self.step):
                position, kernel = steps[index]
                if kernel is not None:
                    _perceive(agents[position], percept, state)
            seen.cursor = self.step
        self._note(seen, state)

    def _note(self, seen: _Seen, state: MindState) -> None:
        d = state.__dict__
        seen.avoid = set(d["avoid"])
        scratch = d["scratch"]
        seen.watched = {key: scratch.get(key, _MISSING) for key in self.group.watched}

    def _diverged(self, row: int, state: MindState) -> bool:
        """Whether the agent just asked changed the robot's state in a way the twins
        cannot follow; kinds it added to ``avoid`` go to the batch."""
        seen = self.seen.get(row)
        if seen is None:
            return False
        d = state.__dict__
        avoid = d["avoid"]
        if avoid != seen.avoid:
            if not avoid >= seen.avoid:
                return True
            codes = frozenset(self.state.avoid_codes(avoid - seen.avoid))
            if codes:
                self._new_avoid.setdefault(codes, []).append(row)
            seen.avoid = set(avoid)
        scratch = d["scratch"]
        return any(scratch.get(key, _MISSING) is not value for key, value in seen.watched.items())

    def _flush_avoid(self) -> None:
        for codes, rows in self._new_avoid.items():
            self.state.avoid(codes, np.array(rows, dtype=np.int64))
        self._new_avoid.clear()

    # -- the steps -----------------------------------------------------------------
    def perceive(self, step: int, position: int) -> None:
        """Perceive step ``step``: the agent at ``position`` takes in every robot's percept."""
        self.step = step
        self.all_begun = True
        agents, members, seen = self.agents, self.members, self.seen
        row = 0
        try:
            for row in range(len(members)):
                state = self.states[row] or self.begin(row)
                if row in seen:
                    self._catch_up(row, state)
                agent = agents[members[row]][position]
                _perceive(agent, self.percept(row), state)
                if row in seen and self._diverged(row, state) and row not in self.solo_from_start:
                    self.solo_from_start.append(row)
        except AgentError as error:
            self._named(error, row)
            raise
        self._flush_avoid()

    def perceived(self, steps: int) -> None:
        """After the perceive steps: robots that left the batch while perceiving decide."""
        self.step = steps
        for row in self.solo_from_start:
            try:
                self._alone(row, 0, None, None, 0.0)
            except AgentError as error:
                self._named(error, row)
                raise

    def ask(self, tier: Tier, step: RowStep, cost: np.ndarray) -> None:
        """The agents of ``step`` answer for every pending robot, in order."""
        rows = self.state.pending.nonzero()[0].tolist()
        if len(rows) == len(self.members):
            self.all_begun = True
        decided: list[int] = []
        moves: list[int] = []
        try:
            if len(step.positions) == 1 and not step.layer_wide:
                self._ask_one(tier, step, cost, rows, decided, moves)
            else:
                self._ask_each(tier, step, cost, rows, decided, moves)
        except AgentError as error:
            self._named(error, self._asking)
            raise
        self._flush_avoid()
        if decided:
            self.state.decide(np.array(decided, dtype=np.int64), np.array(moves, dtype=np.int64))

    def _named(self, error: AgentError, row: int) -> None:
        """Name the robot of ``row`` in ``error``, as deciding alone names it."""
        if error.robot is None:
            error.robot = int(self.batch.index[row])

    def _state(self, row: int) -> MindState:
        """Row ``row``'s state, begun (or caught up) for this step."""
        robot_state = self.states[row]
        if robot_state is None:
            robot_state = self.begin(row)
        elif row in self.seen:
            self._catch_up(row, robot_state)
        return robot_state

    def _ask_one(
        self,
        tier: Tier,
        step: RowStep,
        cost: np.ndarray,
        rows: list[int],
        decided: list[int],
        moves: list[int],
    ) -> None:
        """One agent answers for each robot of ``rows``. The usual answer, an abstention
        that changed nothing, costs only the call: the robot's percept is one spare view
        whose row is moved on from robot to robot (a list item, not an attribute) while
        no agent keeps it, and its state is read from the group's list."""
        members, seen, states, percepts = self.members, self.seen, self.states, self.percepts
        robot_states, batch = self.robot_states, self.batch
        agents = self.group.column(step.positions[0])
        proposers = self.group.proposers(step.positions[0])
        spare: RowPercept | None = None
        cursor = [batch, 0]  # where the spare view reads: the batch and the row asked
        row = -1
        try:
            for row in rows:
                member = members[row]
                robot_state = states[row]
                if robot_state is None:
                    robot_state = states[row] = robot_states[member]
                    if type(robot_state) is not DeferredState:  # not left out last cycle
                        self._begin_anew(row, robot_state)
                        d = robot_state.__dict__
                        d["delegated"] = False
                        d["selected_by"] = None
                    # else: untouched since its last cycle, which left it own-initiative
                elif row in seen:
                    self._catch_up(row, robot_state)
                percept = percepts[row]
                if percept is None:
                    percept = spare
                    if percept is None:
                        percept = spare = _new(RowPercept)
                        percept._at = cursor
                        percept._counts = None
                    elif percept._counts is not None:
                        percept._counts = None
                    cursor[1] = row
                try:
                    proposal = proposers[member](percept, robot_state)
                except AgentError:
                    raise
                except Exception as exc:  # a user's agent may raise anything
                    raise raised(agents[member], robot_state.cycle, exc, "propose") from exc
                if percept is spare and getrefcount(spare) != 3:  # spare, percept, the call
                    spare._at = (batch, row)  # kept: this robot's percept from now on
                    percepts[row] = spare
                    spare = None
                if proposal is None:
                    if type(robot_state) is DeferredState:
                        continue  # abstained and wrote nothing: the usual case
                    d = robot_state.__dict__
                    if d["delegated"] is False and d["selected_by"] is None and row not in seen:
                        continue  # abstained and changed nothing
                    result = None
                else:
                    agent = agents[member]
                    result = agent, checked_proposal(agent, proposal, robot_state.cycle)
                if percept is spare:  # the rest of this robot's cycle may hand it on
                    spare._at = (batch, row)
                    percepts[row] = spare
                    spare = None
                self._answer(tier, step, cost, row, robot_state, result, decided, moves)
        except AgentError:
            self._asking = row
            raise

    def _ask_each(
        self,
        tier: Tier,
        step: RowStep,
        cost: np.ndarray,
        rows: list[int],
        decided: list[int],
        moves: list[int],
    ) -> None:
        """The agents of ``step`` (several, or the layer's own ``arbitrate``) answer for
        each robot of ``rows``."""
        for row in rows:
            self._asking = row
            robot_state = self._state(row)
            result = self._arbitrate(self.members[row], tier, step, self.percept(row), robot_state)
            self._answer(tier, step, cost, row, robot_state, result, decided, moves)

    def _answer(
        self,
        tier: Tier,
        step: RowStep,
        cost: np.ndarray,
        row: int,
        robot_state: MindState,
        result: tuple[Agent, Proposal] | None,
        decided: list[int],
        moves: list[int],
    ) -> None:
        """Row ``row``'s answer at ``step`` joins the batch, or the rest of its cycle runs
        robot by robot."""
        member = self.members[row]
        minds = self.minds
        d = robot_state.__dict__
        diverged = (
            d["delegated"]
            or d["selected_by"] is not None
            or (row in self.seen and self._diverged(row, robot_state))
        )
        if result is None:
            if diverged:
                if step.rest is None:
                    self._alone(row, tier.index + 1, None, None, cost[row])
                else:
                    rest = minds[member]._plan[tier.index].volunteers[step.rest :]
                    self._alone(row, tier.index, None, None, cost[row], rest)
            return
        agent, proposal = result
        mind = minds[member]
        if proposal.adjust:
            mind._apply_adjustments(agent, proposal)
            if any(not key.startswith("body.") for key in proposal.adjust):
                self.group.dirty.add(member)
        if proposal.delegate is not None:
            mind.check_delegation(agent.name, proposal.delegate, self.cycle)
            self._alone(row, tier.index + 1, proposal.delegate, agent.name, cost[row])
        elif proposal.action is not None:
            action = proposal.action
            if not isinstance(action, Action):
                raise AgentError(agent.name, self.cycle, "proposed an action that is not an Action")
            if diverged:
                self._alone_from_action(row, action, cost[row])
            else:
                decided.append(row)
                moves.append(action.move)
                self.intended[row] = action
        else:
            self._alone(row, tier.index + 1, None, None, cost[row])

    def _arbitrate(
        self, member: int, tier: Tier, step: RowStep, percept: Percept, state: MindState
    ) -> tuple[Agent, Proposal] | None:
        if step.layer_wide:
            plan = self.minds[member]._plan[tier.index]
            result = plan.layer.arbitrate(plan.volunteers, percept, state)
            return result
        agents = self.agents[member]
        for position in step.positions:
            agent = agents[position]
            proposal = ask(agent, percept, state)
            if proposal is not None:
                return agent, proposal
        return None

    # -- robots that leave the batch -----------------------------------------------
    def _ready(self, row: int) -> tuple[Mind, MindState, Percept]:
        state = self.states[row] or self.begin(row)
        if row not in self.seen:
            self.materialize(row)
        else:
            self._catch_up(row, state)
        return self.minds[self.members[row]], state, self.percept(row)

    def _alone(
        self,
        row: int,
        start: int,
        selected: str | None,
        selector: str | None,
        cost: float,
        rest: Sequence[Agent] | None = None,
    ) -> None:
        """The rest of row ``row``'s cycle, robot by robot, from layer ``start`` of its
        mind's plan on."""
        mind, state, percept = self._ready(row)
        record = CycleTrace(self.cycle)
        intended, cost = mind._descend(
            percept, state, record, start, selected, selector, float(cost), rest
        )
        self.solo[row] = mind._conclude(percept, state, record, intended, cost)
        self.state.decide(row, Move.STAY)  # out of the batch; STAY draws nothing at its guard

    def _alone_from_action(self, row: int, action: Action, cost: float) -> None:
        mind, state, percept = self._ready(row)
        record = CycleTrace(self.cycle)
        self.solo[row] = mind._conclude(percept, state, record, action, float(cost))
        self.state.decide(row, Move.STAY)

    # -- the end of the decision ---------------------------------------------------
    def conclude(self, moves: np.ndarray, cost: np.ndarray) -> dict[int, Action]:
        """Fold the robots decided alone into ``moves`` and ``cost``, and return the full
        action of every row that asked the body for something or was decided alone."""
        actions = dict(self.solo)
        for row, action in self.solo.items():
            moves[row] = action.move
            cost[row] = action.decision_cost
        for row in set(self.intended) | set(self.seen):
            if row in self.solo:
                continue
            body = self.states[row].__dict__.get("body") or {}
            intended = self.intended.get(row)
            if body or (intended is not None and intended.power_level is not None):
                move = Move(int(moves[row]))
                actions[row] = Mind.action(move, intended, body, float(cost[row]))
        for row in self.fresh:  # from now on read from this decision, as the others
            state = self.states[row]
            if type(state) is DeferredState:
                state.__dict__.pop("last_percept", None)
                state.__dict__.pop("last_trace", None)
        for row in self.seen:  # plain states: what they would hold after this cycle
            state = self.states[row]
            state.last_percept = self.percept(row)
            state.last_trace = NO_TRACE
        robot_states, members = self.robot_states, self.members
        for row, state in enumerate(() if self.all_begun else self.states):
            if state is None:  # not asked this cycle
                state = robot_states[members[row]]
                if type(state) is not DeferredState:
                    state.last_percept = self.percept(row)
                    state.last_trace = NO_TRACE
        self.percepts = [None] * len(members)  # their views may serve again next cycle
        return actions


def _view(batch: PerceptBatch, row: int) -> RowPercept:
    """``batch.percept(row)``, spelled out."""
    view = _new(RowPercept)
    view._at = (batch, row)
    return view


_new = object.__new__


def _perceive(agent: Agent, percept: Percept, state: MindState) -> None:
    try:
        agent.perceive(percept, state)
    except AgentError:
        raise
    except Exception as exc:  # a user's agent may raise anything
        raise raised(agent, state.cycle, exc, "perceive") from exc
