"""Intentions: the committed plan, and when new beliefs say to drop it.

A BDI robot commits to one option at a time: the desire, the target cell and the A*
path there. Each cycle it keeps following that path unless reconsideration finds a
reason to drop it: the target vanished (eaten by another robot, consumed), the plan
is stale, another desire became dominant, or a much better option appeared (the last
two are decided by the deliberation, see :mod:`smca.deliberative.deliberation`). A
path that is blocked, or that the robot left (the reactive seeker may take another
shortest way), is repaired: a new A* path to the same target, the same commitment.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, replace

from smca.core import MindState
from smca.deliberative.beliefs import Beliefs, Cell
from smca.deliberative.parameters import BDIParameters
from smca.deliberative.planning import path_cost
from smca.deliberative.utility import Option, kind_value, path_risk, utility


@dataclass(frozen=True, slots=True)
class Intention:
    """A committed plan.

    Attributes:
        option: what was chosen (desire, kind, target, path, utility at commitment).
        agent: the BDI agent that committed to it.
        committed: the cycle it was committed to.

    An exploration intention (``kind`` None) is fulfilled once its target has been
    seen after the commitment; any other once the robot is there.
    """

    option: Option
    agent: str
    committed: int

    @property
    def desire(self) -> str:
        return self.option.desire

    @property
    def kind(self) -> str | None:
        return self.option.kind

    @property
    def target(self) -> Cell:
        return self.option.target

    @property
    def path(self) -> tuple[Cell, ...]:
        return self.option.path

    def progress(self, position: Cell) -> int | None:
        """Index of ``position`` on the path (the latest one), ``None`` if off it."""
        for index in range(len(self.path) - 1, -1, -1):
            if self.path[index] == position:
                return index
        return None

    def remaining(self, position: Cell) -> tuple[Cell, ...]:
        """The path from ``position`` on (empty if off the path)."""
        index = self.progress(position)
        return () if index is None else self.path[index:]

    def next_cell(self, position: Cell) -> Cell | None:
        """The next cell to step to from ``position``, ``None`` if off the path or there."""
        rest = self.remaining(position)
        return rest[1] if len(rest) > 1 else None

    def achieved(self, beliefs: Beliefs) -> str | None:
        """Why the intention is fulfilled, or ``None``."""
        if self.kind is None and beliefs.last_seen(self.target) > self.committed:
            return f"{self.target} explored"
        if beliefs.position == self.target:
            return f"reached {self.target}"
        return None

    def gone(self, beliefs: Beliefs) -> str | None:
        """Why the target is no longer there (eaten, collected), or ``None``."""
        if self.kind is None or beliefs.kind_at(self.target) == self.kind:
            return None
        seen = beliefs.kind_at(self.target) or "unknown"
        return f"target gone: {self.kind.replace('_', ' ')} no longer at {self.target} (now {seen})"

    def stale(self, cycle: int, params: BDIParameters) -> str | None:
        """Why the commitment is too old to keep without choosing afresh, or ``None``."""
        age = cycle - self.committed
        return f"plan stale ({age} cycles old)" if age > params.max_plan_age else None

    def path_problem(self, beliefs: Beliefs, params: BDIParameters) -> str | None:
        """Why the path cannot be followed from here (off it, blocked), or ``None``."""
        rest = self.remaining(beliefs.position)
        if not rest:
            return f"off the planned path at {beliefs.position}"
        for cell in rest[1:]:
            if beliefs.known(cell):
                if not beliefs.passable(cell, params.impassable):
                    return f"path blocked at {cell} ({beliefs.kind_at(cell)})"
            elif not params.unknown_passable:
                return f"path crosses unknown cell {cell}"
        return None

    def invalidated(self, beliefs: Beliefs, params: BDIParameters) -> str | None:
        """Why the new beliefs invalidate the plan as it stands, or ``None``."""
        return (
            self.gone(beliefs)
            or self.stale(beliefs.cycle, params)
            or self.path_problem(beliefs, params)
        )

    def with_option(self, option: Option) -> Intention:
        """The same commitment along a new path (a repair, not a new choice)."""
        return replace(self, option=option)

    def as_option(self, beliefs: Beliefs, params: BDIParameters) -> Option:
        """The committed option valued afresh along the rest of its path."""
        rest = self.remaining(beliefs.position)
        cost = path_cost(rest, beliefs, params)
        risk = path_risk(rest, self.target, beliefs, params)
        value = self.option.value if self.kind is None else kind_value(self.kind, beliefs, params)
        return replace(
            self.option,
            path=rest,
            value=value,
            cost=cost,
            risk=risk,
            utility=utility(value, cost, risk, params),
        )


INTENTION_KEY = "intention"
"""Where a mind keeps its current :class:`Intention` in ``state.memory``."""
LOG_KEY = "bdi_log"
"""Where a mind keeps its recent :class:`Reconsideration` records in ``state.memory``."""
LOG_LENGTH = 200


DONE, DROPPED, REPLANNED = "done", "dropped", "replanned"


@dataclass(frozen=True, slots=True)
class Reconsideration:
    """A record that a plan was reconsidered: ``done``, ``dropped`` or ``replanned``."""

    cycle: int
    agent: str
    desire: str
    target: Cell
    why: str
    outcome: str

    def __str__(self) -> str:
        return f"cycle {self.cycle}: {self.outcome} {self.desire} -> {self.target} ({self.why})"


def current_intention(state: MindState) -> Intention | None:
    """The mind's committed plan, if any."""
    return state.memory.get(INTENTION_KEY)


def reconsiderations(state: MindState) -> deque[Reconsideration]:
    """The mind's recent plan reconsiderations, oldest first (metacognition may read them)."""
    log = state.memory.get(LOG_KEY)
    if log is None:
        log = state.memory[LOG_KEY] = deque(maxlen=LOG_LENGTH)
    return log


def commit(state: MindState, intention: Intention) -> None:
    """Make ``intention`` the mind's plan."""
    state.memory[INTENTION_KEY] = intention


def drop(state: MindState, by: str, why: str, *, outcome: str = DROPPED) -> None:
    """End the current plan and note why."""
    intention = state.memory.pop(INTENTION_KEY, None)
    if intention is not None:
        _note(state, by, intention, why, outcome)


def replan(state: MindState, by: str, option: Option, why: str) -> Intention:
    """Keep the commitment but follow ``option``'s new path; note why."""
    intention: Intention = state.memory[INTENTION_KEY]
    repaired = intention.with_option(option)
    state.memory[INTENTION_KEY] = repaired
    _note(state, by, intention, why, REPLANNED)
    return repaired


def _note(state: MindState, by: str, intention: Intention, why: str, outcome: str) -> None:
    reconsiderations(state).append(
        Reconsideration(state.cycle, by, intention.desire, intention.target, why, outcome)
    )
