"""Agents without a batch twin, asked robot by robot inside a batch decision.

Each is asked at its place in the Additive Dominating Structure, with the robot's
percept (a :class:`~smca.batch.percepts.RowPercept` of its own, which the agent may
keep) and its mind's own state. Before a robot's first question its state is begun for
the cycle exactly as deciding alone begins it (:meth:`MindState.begin_cycle`) and holds
what the twins' perceiving agents have written by then: each twin's kernel writes it
(:meth:`BatchKernel.write`) or, for a kernel that has no writer, its agent perceives
robot by robot.

Where one agent is asked for every robot (the usual place of a user's agent, first in
its layer, all of whose robots run one ``propose``), each robot's state is begun, its
view made, its agent asked and the answer checked in one loop, while the robot's objects
are at hand: at a thousand robots a pass over them costs more in memory traffic than
in work. The usual answer, an abstention that changed nothing the twins read, costs no
more; any other is taken robot by robot after the loop, in robot order, and where an
agent raises, the robots before it are settled first, as deciding one by one settles
them. The decision holds Python's cyclic collector off
(:func:`smca.collector.collector_paused`).
A state's per-cycle containers are cleared in place, as :meth:`MindState.begin_cycle`
clears them; where the loop left them holding just the robot's notes and the descent's
flags as beginning sets them (its agent abstained and wrote nothing) and the next
cycle's notes are the same object, they hold what beginning would leave and only the
state's ``cycle`` is set (:attr:`Members.left`): at a thousand robots, touching each
robot's containers costs more than the rest of its begin.

The answer joins the batch: an abstention leaves the robot to the agents below, an
action decides it, and the kinds the agent adds to ``state.avoid`` reach the guard.
Anything the twins cannot follow from there (a delegation, a proposal that only tunes,
a changed note a twin's agent reads, a kind taken out of the avoid set) makes the rest
of that robot's cycle run robot by robot, through the mind's own steps from that point
on (:meth:`Mind.follow`, :meth:`Mind.descend`, :meth:`Mind.conclude`). Either way the
robot makes exactly the moves, costs and random draws it would make alone.

After the decision every robot of the group holds its percept in ``state.last_percept``
and the cycle in ``state.cycle``, as deciding alone leaves them; ``state.last_trace`` is
:data:`~smca.batch.state.NO_TRACE`.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable, Mapping, Sequence
from itertools import compress, repeat
from operator import attrgetter, eq, is_, is_not, itemgetter, methodcaller, ne
from typing import Any

import numpy as np

from smca.batch.contract import Notes, Slot
from smca.batch.members import Members
from smca.batch.percepts import RowPercept, row_view, row_views
from smca.batch.plan import GroupPlan, RowStep, Tier
from smca.batch.state import NO_TRACE, BatchState
from smca.core.action import Action, Move
from smca.core.agent import Agent, MindState, Proposal, checked_proposal
from smca.core.errors import AgentError, agent_failure, call_agent
from smca.core.layer import ask
from smca.core.mind import Mind
from smca.core.trace import CycleTrace

_ABSENT = object()
"""Noted for a robot whose ``scratch`` lacks an entry the twins read."""
_NO_NOTES: dict[str, Any] = {}
"""The notes of a robot no perceive step so far wrote a ``scratch`` entry for."""


class RowAsker:
    """Asks the agents without a twin of one group decision, robot by robot."""

    def __init__(
        self, members: Members, plan: GroupPlan, state: BatchState, slots: Sequence[Slot | None]
    ) -> None:
        batch = state.batch
        m = len(batch)
        self.members = members
        self.plan = plan
        self.state = state
        self.slots = slots
        self.batch = batch
        self.cycle = batch.cycle
        self.member: list[int] = state.members.tolist()
        """Row ``j`` is member ``member[j]``."""
        self._in_order = m == len(members) and bool((state.members == members.order).all())
        """Whether row ``j`` is member ``j``, for every member."""
        self.views: list[RowPercept | None] = [None] * m
        self.states: list[MindState | None] = [None] * m
        """Row ``j``'s state once begun for this cycle."""
        self.avoided: list[frozenset[str]] = [frozenset()] * m
        """What the twins take row ``j``'s ``state.avoid`` to hold (for begun rows)."""
        self.noted: list[Any] = [()] * m
        """The ``scratch`` entries twins read (``plan.watched``), as the twins left them."""
        self._watched = _reader(plan.watched)
        self.step = 0
        """Perceive steps run so far."""
        self.solo: dict[int, Action] = {}
        """Rows decided robot by robot from some point on: their whole action."""
        self.solo_from_start: list[int] = []
        self.intended: dict[int, Action] = {}
        """Rows an agent without a twin decided with an action, which the batch's guard
        makes legal."""
        self._new_avoid: dict[frozenset[int], list[int]] = {}
        self._begun = 0
        """How many rows have their state begun (``states`` not ``None``)."""
        self._viewed = 0
        """How many rows have their view."""
        self._gathered: list[Notes] | None = None
        """The perceive steps' notes for the pending rows, where gathered and not used."""
        self._told: list[int] | None = None
        """Where the one loop left every robot as the cycle leaves it (its percept in
        ``last_percept``, ``last_trace`` :data:`NO_TRACE`) but these rows."""
        self._bodied: list[int] = []
        """Rows the one loop saw ask the body for something."""

    # -- a robot's percept and state -----------------------------------------------
    def view(self, row: int) -> RowPercept:
        """Row ``row``'s percept, the same object all cycle long."""
        view = self.views[row]
        if view is None:
            view = self.views[row] = row_view(self.batch, row)
            self._viewed += 1
        return view

    def _views(self, rows: list[int]) -> None:
        """Make sure each of ``rows`` has its percept view."""
        views = self.views
        if self._viewed == len(views):
            return
        missing = rows if self._viewed == 0 else [row for row in rows if views[row] is None]
        if missing:
            self._viewed += len(missing)
            _scatter(views, missing, row_views(self.batch, missing))

    def begin(self, rows: list[int], steps: list[Notes] | None = None) -> None:
        """Begin the states of ``rows`` not begun yet, and write into them what the
        perceive steps run so far wrote (``steps``: their notes for ``rows``, where
        already gathered)."""
        states = self.states
        fresh = rows if self._begun == 0 else [row for row in rows if states[row] is None]
        if not fresh:
            return
        self._begun += len(fresh)
        _forget(self.members, self.member, fresh)
        begun = self._of_members(self.members.states, fresh)
        _scatter(states, fresh, begun)
        if self.step:
            if steps is None or fresh is not rows:
                steps = self._notes_so_far(fresh, begun)
            if steps is not None:
                self._begin_noted(fresh, begun, steps)
                return
        _each(methodcaller("begin_cycle", self.cycle), begun)
        for index in range(self.step):
            self._write(index, fresh, begun)
        self._note(fresh, begun)

    def _of_members(self, values: list[Any], rows: list[int]) -> list[Any]:
        """``values`` (one per member) of the members of ``rows``."""
        if self._in_order and len(rows) == len(values):
            return list(values)
        return list(map(values.__getitem__, map(self.member.__getitem__, rows)))

    def _notes_so_far(self, rows: list[int], states: list[MindState]) -> list[Notes] | None:
        """Every perceive step's notes so far for ``rows`` (of ``states``), where each is
        a twin's that gives its :class:`~smca.batch.contract.Notes` and every state is a
        plain :class:`MindState` (a state of its own kind begins as its class says)."""
        if not self.members.plain and not all(map(is_, map(type, states), repeat(MindState))):
            return None
        steps = []
        for position, kernel in self.plan.perceive_steps[: self.step]:
            notes = None if kernel is None else kernel.notes(self.slots[position], self.state, rows)
            if notes is None:
                return None
            steps.append(notes)
        return steps

    def _begin_noted(self, rows: list[int], states: list[MindState], steps: list[Notes]) -> None:
        """Begin ``states`` (of ``rows``) with every twin's notes so far (``steps``) in
        one step per robot, and note what they hold from the notes themselves: the few
        distinct notes are composed once, not once per robot."""
        if self._begin_alike(rows, states, steps):
            return
        columns = [c for notes in steps for c in (notes.scratch, notes.avoid) if c is not None]
        varying = [c for c in columns if not all(map(is_, c, repeat(c[0])))]
        if not varying:  # every robot noted alike
            keys: list[Any] = [0] * len(rows)
        elif len(varying) == 1:
            keys = list(map(id, varying[0]))
        else:
            keys = list(zip(*(map(id, column) for column in varying), strict=True))
        # Rows of one key share their notes' objects, so any one of them stands for all.
        standing = dict(zip(keys, range(len(rows)), strict=True))
        read = self._watched
        composed: dict[Any, tuple[dict[str, Any], frozenset[str], Any]] = {}
        for key, at in standing.items():
            scratch: dict[str, Any] = {}
            avoid: set[str] = set()
            for notes in steps:
                if notes.scratch is not None:
                    scratch.update(notes.scratch[at])
                if notes.avoid is not None:
                    avoid.update(notes.avoid[at])
            noted = () if read is None else _read_or_absent(read, scratch)
            composed[key] = (scratch, frozenset(avoid), noted)
        mine = list(map(composed.__getitem__, keys))
        _begin(states, self.cycle, map(_zeroth, mine), map(_second, mine))
        _scatter(self.avoided, rows, list(map(_second, mine)))
        if read is not None:
            _scatter(self.noted, rows, list(map(_third, mine)))

    def _begin_alike(self, rows: list[int], states: list[MindState], steps: list[Notes]) -> bool:
        """:meth:`_begin_noted` where the notes are alike (:func:`_alike_notes`): each
        robot's scratch begins as a copy of its own notes, nothing composed. Whether it
        applied."""
        alike = _alike_notes(steps, len(rows))
        if alike is None:
            return False
        column, avoid = alike
        _begin(states, self.cycle, column, repeat(avoid))
        self._noted_alike(rows, column, avoid)
        return True

    def _noted_alike(self, rows: list[int], column: Sequence[Any], avoid: frozenset[str]) -> None:
        """Note what the twins take the states of ``rows`` to hold, begun with the
        scratch notes ``column`` (one per row) and the avoid notes ``avoid``."""
        _scatter(self.avoided, rows, [avoid] * len(rows))
        self._noted_from(rows, column)

    def _noted_from(self, rows: list[int], column: Sequence[Any]) -> None:
        """Note the ``scratch`` entries the twins read of the states of ``rows``, begun
        with the scratch notes ``column`` (one per row)."""
        read = self._watched
        if read is not None:
            try:
                noted = list(map(read, column))
            except KeyError:  # some robot's notes lack an entry
                noted = [_read_or_absent(read, notes) for notes in column]
            _scatter(self.noted, rows, noted)

    def _write(self, index: int, rows: list[int], states: list[MindState]) -> None:
        """What the twin of perceive step ``index`` wrote, written into ``states`` (of
        ``rows``): by its kernel, or by each robot's agent perceiving."""
        position, kernel = self.plan.perceive_steps[index]
        if kernel.writes_states:
            kernel.write(self.slots[position], self.state, rows, states)
            return
        agents, member, cycle = self.members.column(position), self.member, self.cycle
        row = -1
        try:
            for row, state in zip(rows, states, strict=True):
                call_agent(agents[member[row]], "perceive", cycle, self.view(row), state)
        except AgentError as error:
            self._named(error, row)
            raise

    def _note(self, rows: list[int], states: list[MindState]) -> None:
        """Note what the twins take ``states`` (of ``rows``) to hold. Robots' avoid sets
        are usually one set (the same kinds avoided by every agent of a position): then
        one copy serves them all."""
        avoids = list(map(_avoid_of, states))
        first = frozenset(avoids[0]) if avoids else frozenset()
        if all(map(eq, repeat(first), avoids)):
            _scatter(self.avoided, rows, [first] * len(rows))
        else:
            _scatter(self.avoided, rows, list(map(frozenset, avoids)))
        read = self._watched
        if read is not None:
            try:
                notes = list(map(read, map(_scratch_of, states)))
            except KeyError:  # some robot's scratch lacks an entry
                notes = [_read_or_absent(read, state.scratch) for state in states]
            _scatter(self.noted, rows, notes)

    def _diverged(self, row: int, state: MindState) -> bool:
        """Whether the agent just asked changed the robot's state in a way the twins
        cannot follow; kinds it added to ``avoid`` go to the batch."""
        if state.delegated or state.selected_by is not None:
            return True
        avoid, avoided = state.avoid, self.avoided[row]
        if avoid != avoided:
            if not avoid >= avoided:
                return True
            codes = frozenset(self.state.avoid_codes(avoid - avoided))
            if codes:
                self._new_avoid.setdefault(codes, []).append(row)
            self.avoided[row] = frozenset(avoid)
        return self._watched is not None and not _same(
            self._watched, state.scratch, self.noted[row]
        )

    def _flush_avoid(self) -> None:
        for codes, rows in self._new_avoid.items():
            self.state.avoid(codes, np.array(rows, dtype=np.int64))
        self._new_avoid.clear()

    def _named(self, error: AgentError, row: int) -> None:
        """Name the robot of ``row`` in ``error``, as deciding alone names it."""
        if error.robot is None and row >= 0:
            error.robot = int(self.batch.index[row])

    # -- perceiving ----------------------------------------------------------------
    def perceive(self, index: int, position: int) -> None:
        """Perceive step ``index``, of an agent without a twin: the agent at ``position``
        of every robot takes in its percept."""
        self.step = index
        rows = range(len(self.member))
        self.begin(rows)
        agents, member, states = self.members.column(position), self.member, self.states
        cycle = self.cycle
        solo = set(self.solo_from_start)
        row = -1
        try:
            for row in rows:
                state = states[row]
                call_agent(agents[member[row]], "perceive", cycle, self.view(row), state)
                if row not in solo and self._diverged(row, state):
                    solo.add(row)
                    self.solo_from_start.append(row)
        except AgentError as error:
            self._named(error, row)
            raise
        self.step = index + 1
        self._flush_avoid()

    def perceived_by_twin(self, index: int) -> None:
        """After a twin's perceive step ``index``: what it wrote, in the begun states."""
        self.step = index + 1
        if not self._begun:
            return
        begun = [row for row, state in enumerate(self.states) if state is not None]
        if begun:
            states = [self.states[row] for row in begun]
            self._write(index, begun, states)
            self._note(begun, states)

    def perceived(self, steps: int) -> None:
        """After the perceive steps: robots whose perceiving left the batch decide."""
        self.step = steps
        row = -1
        try:
            for row in self.solo_from_start:
                self._alone(row, 0, None, None, 0.0, CycleTrace(self.cycle))
        except AgentError as error:
            self._named(error, row)
            raise

    # -- asking --------------------------------------------------------------------
    def ask(self, tier: Tier, step: RowStep, cost: np.ndarray) -> None:
        """The agents of ``step`` answer for every pending robot, in order."""
        rows = self.state.pending.nonzero()[0].tolist()
        decided: list[int] = []
        moves: list[int] = []
        one = len(step.positions) == 1 and not step.layer_wide
        if not (
            one and self._begun == 0 and self._begin_and_ask(tier, step, cost, rows, decided, moves)
        ):
            self.begin(rows, self._gathered)
            if one:
                self._ask_one(tier, step, cost, rows, decided, moves)
            else:
                self._ask_each(tier, step, cost, rows, decided, moves)
        self._flush_avoid()
        if decided:
            self.state.decide(np.array(decided, dtype=np.int64), np.array(moves, dtype=np.int64))

    def _begin_and_ask(
        self,
        tier: Tier,
        step: RowStep,
        cost: np.ndarray,
        rows: list[int],
        decided: list[int],
        moves: list[int],
    ) -> bool:
        """Begin and ask every robot of ``rows``, none begun yet, in one loop: each
        robot's state begun (:func:`_begin`), its percept view made, its agent asked,
        and its answer checked, while the robot's objects are at hand. For one agent per
        robot whose members all run one ``propose``, states begun with notes alike
        (:func:`_alike_notes`); whether it applied. Answers other than an abstention
        that changed nothing the twins read are taken robot by robot after the loop, in
        robot order (:meth:`_settle`)."""
        self._gathered = None
        position = step.positions[0]
        propose = self.members.proposer(position)
        if propose is None or not self.members.plain:
            return False
        states = self._of_members(self.members.states, rows)
        steps = self._notes_so_far(rows, states) if self.step else []
        alike = None if steps is None else _alike_notes(steps, len(rows))
        if alike is None:
            self._gathered = steps
            return False
        column, avoid = alike
        members = self.members
        m = len(rows)
        kept = avoid == members.left_avoid  # else no state holds these kinds yet
        marks = self._of_members(members.left, rows) if kept else [None] * m
        # A marked robot's notes are the object it was marked with, a dict then as now.
        if not all(map(is_, map(type, compress(column, map(is_not, marks, column))), repeat(dict))):
            self._gathered = steps
            return False
        if kept:
            avoid = members.left_avoid  # one object while the kinds stay
        else:  # every mark is of the old kinds, those of robots of other batches too
            members.left_avoid = avoid
            members.left[:] = repeat(None, len(members.left))
        agents = self._of_members(members.column(position), rows)
        self._begun = m
        _scatter(self.states, rows, states)
        _scatter(self.avoided, rows, [avoid] * m)
        read = self._watched
        was = self._of_members(members.left_views, rows)
        then = self._of_members(members.left_cycles, rows)
        tell = m == len(self.member) and self._last_asked(tier, step)
        left: list[Any] = [None] * m
        views = row_views(self.batch, rows)
        suspects: list[tuple[int, Agent, MindState, Proposal | None]] = []
        flag = suspects.append
        bodied = self._bodied
        cycle, none = self.cycle, NO_TRACE
        for row, state, agent, notes, mark, last, at, view in zip(
            rows, states, agents, column, marks, was, then, views, strict=True
        ):
            if mark is not notes or state.last_percept is not last or state.cycle != at:
                scratch = state.scratch  # else it holds what begin_cycle and its notes leave
                scratch.clear()
                scratch.update(notes)
                kinds = state.avoid
                kinds.clear()
                kinds.update(avoid)
                if state.body:
                    state.body.clear()
                if state.requests:
                    state.requests.clear()
                state.delegated = False
                state.selected_by = None
                state.intent = None
            state.cycle = cycle
            try:
                proposal = propose(agent, view, state)
            except BaseException as exc:
                error = agent_failure(agent, "propose", cycle, exc)
                _forget(members, self.member, rows)
                if not isinstance(error, AgentError):
                    raise  # an interrupt: at once
                _scatter(self.views, rows, views)
                self._noted_from(rows, column)
                self._settle(tier, step, cost, suspects, decided, moves)
                self._named(error, row)
                raise error  # noqa: B904  (its cause is set)
            if (
                proposal is None
                and not state.delegated
                and state.selected_by is None
                and state.avoid == avoid
            ):
                try:
                    unchanged = state.scratch == notes
                except (ValueError, TypeError):  # a value without a plain truth
                    unchanged = False
                if unchanged or read is None or _same_as_notes(read, state.scratch, notes):
                    if tell:  # nothing asks this robot again: the cycle's end, told now
                        state.last_percept = view
                        if state.last_trace is not none:
                            state.last_trace = none
                        if state.body:
                            bodied.append(row)
                        elif (  # nothing to reset at its next begin: marked
                            unchanged
                            and not state.requests
                            and state.delegated is False
                            and state.intent is None
                        ):
                            left[row] = notes  # rows: 0..m-1 here
                    continue
            flag((row, agent, state, proposal))
        _scatter(self.views, rows, views)
        self._viewed = m
        if suspects or not tell:
            self._noted_from(rows, column)
        # Last cycle's views of these robots, no longer their last_percept, are freed
        # here, one after the other, where each was freed inside the loop before.
        if self._in_order and m == len(members.left):
            members.left[:] = left
            members.left_views = views
            members.left_cycles = [cycle] * m
        else:
            at_members = list(map(self.member.__getitem__, rows))
            _each(members.left.__setitem__, at_members, left)
            _each(members.left_views.__setitem__, at_members, views)
            _each(members.left_cycles.__setitem__, at_members, repeat(cycle))
        if tell:
            self._told = [suspect[0] for suspect in suspects]
        if suspects:
            self._settle(tier, step, cost, suspects, decided, moves)
        return True

    def _last_asked(self, tier: Tier, step: RowStep) -> bool:
        """Whether ``step`` of ``tier`` is the plan's last step that asks robot by robot:
        after it only twins decide, and twins read no robot's state."""
        later = False
        for each in self.plan.tiers:
            for other in each.steps:
                if later and other.kernel is None:
                    return False
                if other is step and each is tier:
                    later = True
        return later

    def _ask_one(
        self,
        tier: Tier,
        step: RowStep,
        cost: np.ndarray,
        rows: list[int],
        decided: list[int],
        moves: list[int],
    ) -> None:
        """One agent answers for each robot of ``rows`` (begun already, or of states of
        their own kinds: else :meth:`_begin_and_ask`). The usual answers, abstentions
        that changed nothing the twins read, are asked for in one loop and checked
        together; any other answer is taken robot by robot, in robot order. Where an
        agent raises, the robots before it are settled first, as robot by robot."""
        position = step.positions[0]
        self._views(rows)
        agents = self._of_members(self.members.column(position), rows)
        views, states = _picked(self.views, rows), _picked(self.states, rows)
        propose = self.members.proposer(position)
        proposals: list[Proposal | None] = []
        failure: AgentError | None = None
        answer = proposals.append
        try:
            if propose is not None:
                for agent, view, state in zip(agents, views, states, strict=True):
                    answer(propose(agent, view, state))
            else:
                for agent, view, state in zip(agents, views, states, strict=True):
                    answer(agent.propose(view, state))
        except BaseException as exc:
            error = agent_failure(agents[len(proposals)], "propose", self.cycle, exc)
            if not isinstance(error, AgentError):
                raise  # an interrupt: at once
            failure, failed = error, rows[len(proposals)]
        asked = len(proposals)
        if asked < len(rows):
            rows, agents, states = rows[:asked], agents[:asked], states[:asked]
        if proposals.count(None) < asked or not self._untouched(rows, states):
            answers = zip(rows, agents, states, proposals, strict=True)
            self._settle(tier, step, cost, answers, decided, moves)
        if failure is not None:
            self._named(failure, failed)
            raise failure

    def _untouched(self, rows: list[int], states: list[MindState]) -> bool:
        """Whether each of ``states`` (of ``rows``, whose agents abstained) holds what the
        twins take it to hold: not delegated, no selector, the avoid set and the watched
        ``scratch`` entries as noted. The checks of :meth:`_settle`, over every robot at
        once; ``False`` sends the robots there."""
        if any(map(_delegated_of, states)):
            return False
        if not all(map(is_, map(_selected_by_of, states), repeat(None))):
            return False
        avoided, avoids = _picked(self.avoided, rows), list(map(_avoid_of, states))
        if avoided and _alike(avoided):
            if any(map(ne, avoids, repeat(avoided[0]))):
                return False
        elif any(map(ne, avoids, avoided)):
            return False
        read = self._watched
        if read is None:
            return True
        try:
            return all(map(eq, map(read, map(_scratch_of, states)), _picked(self.noted, rows)))
        except (KeyError, ValueError, TypeError):  # a lost entry, a value without a plain truth
            return False

    def _settle(
        self,
        tier: Tier,
        step: RowStep,
        cost: np.ndarray,
        answers: Iterable[tuple[int, Agent, MindState, Proposal | None]],
        decided: list[int],
        moves: list[int],
    ) -> None:
        """The ``(row, agent, state, proposal)`` answers of one agent per robot, robot
        by robot: an abstention that changed what the twins read takes the rest of the
        cycle robot by robot, a proposal is checked and joins the batch or leaves it."""
        avoided, noted, read, cycle = self.avoided, self.noted, self._watched, self.cycle
        row = -1
        try:
            for row, agent, state, proposal in answers:
                if proposal is None:
                    if read is not None:
                        try:
                            same = read(state.scratch) == noted[row]
                        except (KeyError, ValueError, TypeError):
                            same = False  # _diverged looks closer
                    else:
                        same = True
                    if (
                        not same
                        or state.delegated
                        or state.selected_by is not None
                        or state.avoid != avoided[row]
                    ) and self._diverged(row, state):
                        self._resume(row, tier, step, cost[row])
                    continue
                proposal = checked_proposal(agent, proposal, cycle)
                self._answer(row, tier, agent, proposal, cost[row], decided, moves)
        except AgentError as error:
            self._named(error, row)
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
        minds, agents = self.members.minds, self.members.agents
        member, states = self.member, self.states
        row = -1
        try:
            for row in rows:
                state, view = states[row], self.view(row)
                if step.layer_wide:
                    plan = minds[member[row]].plan[tier.index]
                    result = plan.layer.arbitrate(plan.volunteers, view, state)
                else:
                    result = _first(agents[member[row]], step.positions, view, state)
                if result is None:
                    if self._diverged(row, state):
                        self._resume(row, tier, step, cost[row])
                    continue
                self._answer(row, tier, *result, cost[row], decided, moves)
        except AgentError as error:
            self._named(error, row)
            raise

    def _answer(
        self,
        row: int,
        tier: Tier,
        agent: Agent,
        proposal: Proposal,
        cost: float,
        decided: list[int],
        moves: list[int],
    ) -> None:
        """Row ``row``'s winning proposal at ``tier``: an action the twins can follow
        joins the batch, anything else takes the rest of the cycle robot by robot."""
        state = self.states[row]
        follows = not self._diverged(row, state)
        record = CycleTrace(self.cycle)
        outcome = self._follow(row, tier.level, agent, proposal, record)
        if follows and isinstance(outcome, Action):
            decided.append(row)
            moves.append(outcome.move)
            self.intended[row] = outcome
        else:
            self._carry(row, tier.index, agent, outcome, cost, record)

    def _follow(
        self, row: int, level: str, agent: Agent, proposal: Proposal, record: CycleTrace
    ) -> Action | str | None:
        member = self.member[row]
        outcome = self.members.minds[member].follow(level, agent, proposal, record)
        if any(not key.startswith("body.") for key in proposal.adjust):
            self.members.dirty.add(member)  # the kernels read parameters again
        return outcome

    def _resume(self, row: int, tier: Tier, step: RowStep, cost: float) -> None:
        """Row ``row`` abstained after changing what the twins read: the rest of its
        layer's volunteers and the layers below, robot by robot."""
        record = CycleTrace(self.cycle)
        if step.rest is not None:
            state = self.states[row]
            plan = self.members.minds[self.member[row]].plan[tier.index]
            rest = plan.volunteers[step.rest :]
            state.delegated, state.selected_by = False, None
            result = plan.layer.arbitrate(rest, self.view(row), state) if rest else None
            if result is not None:
                agent, proposal = result
                outcome = self._follow(row, tier.level, agent, proposal, record)
                self._carry(row, tier.index, agent, outcome, cost, record)
                return
        self._alone(row, tier.index + 1, None, None, cost, record)

    # -- robots that leave the batch -----------------------------------------------
    def _carry(
        self,
        row: int,
        index: int,
        agent: Agent,
        outcome: Action | str | None,
        cost: float,
        record: CycleTrace,
    ) -> None:
        """The rest of row ``row``'s cycle after layer ``index`` chose ``outcome``."""
        if isinstance(outcome, Action):
            self._conclude(row, record, outcome, cost)
        elif outcome is not None:
            self._alone(row, index + 1, outcome, agent.name, cost, record)
        else:
            self._alone(row, index + 1, None, None, cost, record)

    def _alone(
        self,
        row: int,
        start: int,
        selected: str | None,
        selector: str | None,
        cost: float,
        record: CycleTrace,
    ) -> None:
        """The rest of row ``row``'s cycle, robot by robot, from layer ``start`` of its
        mind's plan on."""
        mind = self.members.minds[self.member[row]]
        view = self.view(row)
        intended, cost = mind.descend(view, record, start, selected, selector, float(cost))
        self._conclude(row, record, intended, cost)

    def _conclude(self, row: int, record: CycleTrace, intended: Action | None, cost: float) -> None:
        mind = self.members.minds[self.member[row]]
        self.solo[row] = mind.conclude(self.view(row), record, intended, float(cost))
        self.state.decide(row, Move.STAY)  # out of the batch; STAY draws nothing at its guard

    # -- the end of the decision ---------------------------------------------------
    def conclude(self, moves: np.ndarray, cost: np.ndarray) -> dict[int, Action]:
        """Fold the robots decided alone into ``moves`` and ``cost``, leave every robot's
        state as the cycle leaves it, and return the full action of every row that asked
        the body for something or was decided alone."""
        actions = dict(self.solo)
        for row, action in self.solo.items():
            moves[row] = action.move
            cost[row] = action.decision_cost
        states, intended = self.states, self.intended
        m = len(states)
        told = self._told
        if told is not None:  # the one loop told every robot but these
            asked: Iterable[int] = told
            bodies = list(map(_body_of, map(states.__getitem__, told)))
        elif self._begun == m:
            asked = range(m)
            bodies = list(map(_body_of, states)) if any(map(_body_of, states)) else []
        else:
            asked = [row for row in range(m) if states[row] is not None]
            bodies = list(map(_body_of, map(states.__getitem__, asked)))
        for row in intended.keys() | set(compress(asked, bodies)) | set(self._bodied):
            if row in self.solo:
                continue
            body, mine = states[row].body, intended.get(row)
            if body or (mine is not None and mine.power_level is not None):
                move = Move(int(moves[row]))
                actions[row] = Mind.action(move, mine, body, float(cost[row]))
        if told is not None:
            rest = list(map(states.__getitem__, told))
            _each(setattr, rest, repeat("last_percept"), map(self.views.__getitem__, told))
            _each(setattr, rest, repeat("last_trace"), repeat(NO_TRACE))
            return actions
        if self._viewed < m:
            self._views(list(range(m)))
        if self._begun < m:
            untouched = [row for row in range(m) if states[row] is None]
            left = self._of_members(self.members.states, untouched)
            _each(setattr, left, repeat("cycle"), repeat(self.cycle))
            _scatter(states, untouched, left)
        _each(setattr, states, repeat("last_percept"), self.views)
        if not all(map(is_, map(_last_trace_of, states), repeat(NO_TRACE))):
            _each(setattr, states, repeat("last_trace"), repeat(NO_TRACE))
        return actions


def _first(
    agents: list[Agent], positions: tuple[int, ...], percept: RowPercept, state: MindState
) -> tuple[Agent, Proposal] | None:
    """The first of the agents at ``positions`` that proposes, and its proposal."""
    for position in positions:
        agent = agents[position]
        proposal = ask(agent, percept, state)
        if proposal is not None:
            return agent, proposal
    return None


_avoid_of = attrgetter("avoid")
_delegated_of = attrgetter("delegated")
_selected_by_of = attrgetter("selected_by")
_last_trace_of = attrgetter("last_trace")
_zeroth = itemgetter(0)
_second = itemgetter(1)
_third = itemgetter(2)
_body_of = attrgetter("body")
_scratch_of = attrgetter("scratch")


def _each(function: Callable[..., Any], *iterables: Iterable[Any]) -> None:
    """``function`` called on each item of ``iterables``, in a loop that runs in C: the
    loops over every robot of a batch."""
    deque(map(function, *iterables), maxlen=0)


def _begin(
    states: list[MindState],
    cycle: int,
    scratches: Iterable[Mapping[str, Any]],
    avoids: Iterable[Iterable[str]],
) -> None:
    """:meth:`MindState.begin_cycle` of each of ``states``, its ``scratch`` cleared and
    filled with its notes in ``scratches`` and its ``avoid`` holding its kinds in
    ``avoids``: the fields begin_cycle sets, set in one loop, the containers cleared in
    place as begin_cycle clears them (tests hold the two equal, and the one loop of
    :meth:`RowAsker._begin_and_ask`, which sets them inline)."""
    for state, notes, kinds in zip(states, scratches, avoids, strict=False):  # one may repeat
        state.cycle = cycle
        scratch = state.scratch
        scratch.clear()
        scratch.update(notes)
        avoid = state.avoid
        avoid.clear()
        avoid.update(kinds)
        state.delegated = False
        state.selected_by = None
        state.intent = None
        state.body.clear()
        state.requests.clear()


def _forget(members: Members, member: list[int], rows: Iterable[int]) -> None:
    """Forget what the one loop knew of the states of ``rows``: begun some other way
    (or left by an error), each is cleared in full when it next begins."""
    _each(members.left.__setitem__, map(member.__getitem__, rows), repeat(None))


def _alike_notes(steps: Sequence[Notes], rows: int) -> tuple[Sequence[Any], frozenset[str]] | None:
    """Each of ``rows`` robots' scratch notes and the avoid notes they all share, where at
    most one step notes ``scratch`` entries and every robot gets the same avoid notes
    (the usual case: the border sense's notes, the hazard avoider's kinds); else
    ``None``. A robot's scratch then begins as a copy of its own notes."""
    scratches = [notes.scratch for notes in steps if notes.scratch is not None]
    avoids = [notes.avoid for notes in steps if notes.avoid is not None]
    if len(scratches) > 1 or not all(map(_alike, avoids)):
        return None
    avoid = frozenset().union(*(column[0] for column in avoids)) if avoids else frozenset()
    return (scratches[0] if scratches else [_NO_NOTES] * rows), avoid


def _picked(values: list[Any], rows: list[int]) -> list[Any]:
    """``values[row]`` for each of ``rows`` (``values`` itself for every row, in order)."""
    if len(rows) == len(values):
        return values
    return list(map(values.__getitem__, rows))


def _alike(values: Sequence[Any]) -> bool:
    """Whether every one of ``values`` is its first (rows noted alike share one object)."""
    return all(map(is_, values, repeat(values[0]))) if values else True


def _scatter(target: list[Any], rows: list[int], values: list[Any]) -> None:
    """``target[rows[i]] = values[i]`` for each ``i``."""
    if len(rows) == len(target):  # every row, in order: the usual case
        target[:] = values
        return
    for row, value in zip(rows, values, strict=True):
        target[row] = value


def _reader(keys: tuple[str, ...]) -> Callable[[dict[str, Any]], Any] | None:
    """What reads the ``scratch`` entries ``keys`` (``None`` for none)."""
    return itemgetter(*keys) if keys else None


def _same(read: Callable[[dict[str, Any]], Any], scratch: dict[str, Any], noted: Any) -> bool:
    """Whether ``scratch`` still holds the entries noted (equal values: the twins read
    them as values)."""
    try:
        return read(scratch) == noted
    except KeyError:
        return noted is _ABSENT
    except (ValueError, TypeError):  # values without a plain truth (arrays): by identity
        values = read(scratch)
        return type(noted) is tuple and all(map(is_, values, noted)) or values is noted


def _same_as_notes(
    read: Callable[[dict[str, Any]], Any], scratch: dict[str, Any], notes: dict[str, Any]
) -> bool:
    """Whether ``scratch`` holds the entries the twins read as ``notes`` holds them
    (``False`` where either lacks one or a value has no plain truth)."""
    try:
        return read(scratch) == read(notes)
    except (KeyError, ValueError, TypeError):
        return False


def _read_or_absent(read: Callable[[dict[str, Any]], Any], scratch: dict[str, Any]) -> Any:
    try:
        return read(scratch)
    except KeyError:
        return _ABSENT
