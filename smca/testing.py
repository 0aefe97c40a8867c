"""Helpers for testing agents and minds without any world: percepts drawn as text,
and checks a researcher can run on their own agent subclasses."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import MappingProxyType

import numpy as np

from smca.batch import PerceptBatch
from smca.batch.checks import check_batch_mind, check_batch_twin, check_kernel
from smca.batch.percepts import batch_from_percepts
from smca.core import (
    BORDER,
    LEVELS,
    Action,
    Agent,
    AgentError,
    Mind,
    MindError,
    MindState,
    Move,
    Percept,
    Proposal,
)
from smca.core.agent import BODY_PARAMETERS, check_initialised
from smca.core.errors import call_agent
from smca.core.layer import ask
from smca.learning.checks import check_learner

SYMBOLS: Mapping[str, str] = MappingProxyType(
    {
        ".": "empty",
        "#": "block",
        "F": "standard_fungus",
        "f": "small_fungus",
        "b": "bad_fungus",
        "o": "ore",
        "g": "golden_ore",
        "c": "crystal",
        "m": "medicine",
        "X": BORDER,
    }
)
"""Characters of a drawn window -> kind name. ``@`` is the robot, ``R`` another robot
standing on an empty cell."""

BLOCKING = frozenset({"block", BORDER})


def percept_from_rows(
    rows: Sequence[str],
    *,
    energy: float = 50.0,
    energy_cap: float = 100.0,
    diseased: bool = False,
    heading: Move = Move.N,
    cycle: int = 0,
    position: tuple[int, int] = (0, 0),
    score: float = 0.0,
    symbols: Mapping[str, str] = SYMBOLS,
) -> Percept:
    """A percept whose window is drawn as text, the robot ``@`` in the middle."""
    size = len(rows)
    if size % 2 == 0 or any(len(row) != size for row in rows):
        raise ValueError("draw an odd-sized square window")
    kinds = list(dict.fromkeys(symbols.values()))
    legend = {name: code for code, name in enumerate(kinds)}
    window = np.zeros((size, size), dtype=np.int8)
    robots = np.zeros((size, size), dtype=bool)
    for r, row in enumerate(rows):
        for c, char in enumerate(row):
            if char in "@R":
                window[r, c] = legend["empty"]
                robots[r, c] = char == "R"
            else:
                window[r, c] = legend[symbols[char]]
    radius = size // 2
    if rows[radius][radius] != "@":
        raise ValueError("the robot '@' must be in the middle of the window")
    blocked = np.isin(window, [legend[k] for k in BLOCKING if k in legend])
    return Percept(
        cycle=cycle,
        position=position,
        heading=heading,
        energy=energy,
        energy_cap=energy_cap,
        diseased=diseased,
        window=window,
        blocked=blocked,
        robots=robots,
        legend=MappingProxyType(legend),
        radius=radius,
        score=score,
    )


def check_agent(agent: Agent, percepts: Sequence[Percept], seed: int = 0) -> None:
    """Raise ``AssertionError`` unless ``agent`` behaves as an SMCA agent should: it
    catches what a mind would stop a run for.

    It must have been initialised as an :class:`Agent` (name, dominates), have a known
    level and its tunable attributes, and on each percept take it in (``perceive``) and
    return ``None`` or a :class:`Proposal` a mind accepts: a move that is a :class:`Move`
    or its code, a delegate it may dominate, adjustments of tunable parameters; its
    ``reset`` and ``on_end`` must not raise either.
    """
    assert isinstance(agent, Agent), f"{agent!r} is not an smca Agent"
    try:
        check_initialised(agent)
    except MindError as error:
        raise AssertionError(str(error)) from None
    assert agent.name, "an agent needs a name"
    assert agent.level in LEVELS, f"{agent.name}: level {agent.level!r} is not one of {LEVELS}"
    for key in agent.tunable:
        assert hasattr(agent, key), f"{agent.name}: tunable {key!r} is not an attribute"
    state = MindState(seed)
    perceives = type(agent).perceive is not Agent.perceive
    try:
        _call(agent, "reset", state)
        for percept in percepts:
            state.begin_cycle(percept.cycle)
            if perceives:
                _call(agent, "perceive", state, percept, state)
            for delegated in (False, True):
                state.delegated = delegated
                proposal = ask(agent, percept, state)
                if proposal is not None:
                    _check_reach(agent, proposal, state.cycle)
        _call(agent, "on_end", state, state, False)
    except AgentError as error:
        raise AssertionError(str(error)) from error


def _call(agent: Agent, method: str, state: MindState, *args: object) -> None:
    call_agent(agent, method, state.cycle, *args)


def _check_reach(agent: Agent, proposal: Proposal, cycle: int) -> None:
    """What a mind checks of a proposal against the agent's place in it."""
    if (
        proposal.delegate is not None
        and agent.dominates is not None
        and proposal.delegate not in agent.dominates
    ):
        raise AgentError(
            agent.name, cycle, f"delegated to {proposal.delegate!r}, which it may not dominate"
        )
    for key in proposal.adjust:
        target, dot, parameter = str(key).partition(".")
        if not dot:
            raise AgentError(agent.name, cycle, f"adjusts {key!r}: write 'agent.parameter'")
        if target == "body" and parameter not in BODY_PARAMETERS:
            raise AgentError(agent.name, cycle, f"unknown body request {parameter!r}")
        if target == agent.name and parameter not in agent.tunable:
            raise AgentError(
                agent.name, cycle, f"adjusts {key!r}: {parameter!r} is not tunable on {target!r}"
            )


def check_mind(mind: Mind, percepts: Sequence[Percept]) -> None:
    """Raise unless ``mind`` decides a legal :class:`Action` with a trace on each percept."""
    for percept in percepts:
        action = mind.decide(percept)
        assert isinstance(action, Action), f"{mind.name} returned {action!r}"
        trace = mind.last_trace
        assert trace is not None and trace.entries, f"{mind.name} left no trace"
        if action.move is not Move.STAY:
            dr, dc = action.move.offset
            assert percept.is_free(dr, dc), f"{mind.name} stepped into a blocked cell"


LEGEND: Mapping[str, int] = MappingProxyType(
    {
        name: code
        for code, name in enumerate(
            (
                "empty",
                "block",
                "standard_fungus",
                "small_fungus",
                "bad_fungus",
                "ore",
                "golden_ore",
                "crystal",
                "medicine",
                BORDER,
            )
        )
    }
)
"""The classic world's kinds, in its code order: the legend of :func:`random_batch`."""
_WEIGHTS = np.array([60, 10, 4, 4, 4, 4, 2, 2, 2, 0], dtype=float)


def random_batch(seed: int, robots: int, radius: int = 3, cycle: int = 0) -> PerceptBatch:
    """A :class:`~smca.batch.PerceptBatch` of ``robots`` random windows (items,
    blocks, other robots, a third of them at the world's edge or in a corner), energies,
    headings and illnesses: percepts no world would arrange, to check a batch twin on."""
    rng = np.random.default_rng(seed)
    w = 2 * radius + 1
    windows = rng.choice(len(LEGEND), size=(robots, w, w), p=_WEIGHTS / _WEIGHTS.sum())
    windows = windows.astype(np.int8)
    for row in range(robots):
        if rng.random() < 0.35:
            edge = int(rng.integers(radius + 1))
            if rng.random() < 0.5:
                windows[row, :edge] = LEGEND[BORDER]
            else:
                windows[row, :, w - edge :] = LEGEND[BORDER]
    windows[:, radius, radius] = LEGEND["empty"]
    blocked = np.isin(windows, [LEGEND["block"], LEGEND[BORDER]])
    others = (rng.random((robots, w, w)) < 0.1) & ~blocked
    others[:, radius, radius] = False
    return PerceptBatch(
        cycle=cycle,
        index=np.arange(robots),
        positions=rng.integers(0, 50, size=(robots, 2)),
        headings=rng.integers(1, 9, size=robots),
        energy=rng.uniform(0, 100, size=robots).round(),
        energy_cap=np.full(robots, 100.0),
        diseased=rng.random(robots) < 0.3,
        windows=windows,
        blocked=blocked,
        robots=others,
        legend=LEGEND,
        radius=radius,
        score=np.zeros(robots),
    )


__all__ = [
    "LEGEND",
    "SYMBOLS",
    "batch_from_percepts",
    "check_agent",
    "check_batch_mind",
    "check_batch_twin",
    "check_kernel",
    "check_learner",
    "check_mind",
    "percept_from_rows",
    "random_batch",
    "Proposal",
]
