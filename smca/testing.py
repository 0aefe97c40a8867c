"""Helpers for testing agents and minds without any world: percepts drawn as text,
and checks a researcher can run on their own agent subclasses."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from types import MappingProxyType

import numpy as np

from smca.core import (
    BORDER,
    LEVELS,
    Action,
    Agent,
    AgentError,
    Mind,
    MindState,
    Move,
    Percept,
    Proposal,
)
from smca.core.layer import ask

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
    """Raise ``AssertionError`` unless ``agent`` behaves as an SMCA agent should.

    It must have a name and a known level, and on each percept return ``None`` or a
    :class:`Proposal` whose fields have the right types.
    """
    assert isinstance(agent, Agent), f"{agent!r} is not an smca Agent"
    assert agent.name, "an agent needs a name"
    assert agent.level in LEVELS, f"{agent.name}: level {agent.level!r} is not one of {LEVELS}"
    for key in agent.tunable:
        assert hasattr(agent, key), f"{agent.name}: tunable {key!r} is not an attribute"
    state = MindState(seed)
    for percept in percepts:
        for delegated in (False, True):
            state.begin_cycle(percept.cycle)
            state.delegated = delegated
            try:
                proposal = ask(agent, percept, state)
            except AgentError as exc:
                raise AssertionError(str(exc)) from exc
            if proposal is None:
                continue
            assert isinstance(proposal.reason, str), f"{agent.name}: reason must be a string"
            assert proposal.delegate is None or isinstance(proposal.delegate, str)
            assert proposal.action is None or isinstance(proposal.action, Action)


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


__all__ = ["SYMBOLS", "check_agent", "check_mind", "percept_from_rows", "Proposal"]
