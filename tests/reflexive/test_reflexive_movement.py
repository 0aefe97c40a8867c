"""Relative movers, Wander and boundary sensing."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from smca.core import COMPASS, Agent, Layer, Mind, MindState, Move, Proposal
from smca.minds import build_mind
from smca.reflexive import (
    CollisionGuard,
    MoveBackLeft,
    MoveBackRight,
    MoveBackward,
    MoveForward,
    MoveForwardLeft,
    MoveForwardRight,
    MoveLeft,
    MoveRight,
    SenseBoundary,
    Wander,
    reflexive_agents,
)
from smca.reflexive.base import RELATIVE
from smca.reflexive.movement import MOVERS, relative_move
from smca.testing import percept_from_rows

OPEN = [".....", ".....", "..@..", ".....", "....."]

HEADING_E = {
    MoveForward: Move.E,
    MoveForwardRight: Move.SE,
    MoveRight: Move.S,
    MoveBackRight: Move.SW,
    MoveBackward: Move.W,
    MoveBackLeft: Move.NW,
    MoveLeft: Move.N,
    MoveForwardLeft: Move.NE,
}
HEADING_N = {
    MoveForward: Move.N,
    MoveForwardRight: Move.NE,
    MoveRight: Move.E,
    MoveBackRight: Move.SE,
    MoveBackward: Move.S,
    MoveBackLeft: Move.SW,
    MoveLeft: Move.W,
    MoveForwardLeft: Move.NW,
}
HEADING_SW = {
    MoveForward: Move.SW,
    MoveForwardRight: Move.W,
    MoveRight: Move.NW,
    MoveBackRight: Move.N,
    MoveBackward: Move.NE,
    MoveBackLeft: Move.E,
    MoveLeft: Move.SE,
    MoveForwardLeft: Move.S,
}


def delegated_state(seed=0):
    state = MindState(seed)
    state.delegated = True
    return state


@pytest.mark.parametrize(
    ("heading", "table"), [(Move.E, HEADING_E), (Move.N, HEADING_N), (Move.SW, HEADING_SW)]
)
def test_movers_step_relative_to_the_heading(heading, table):
    percept = percept_from_rows(OPEN, heading=heading)
    for cls, expected in table.items():
        assert relative_move(heading, cls.direction) is expected
        proposal = cls().propose(percept, delegated_state())
        assert proposal is not None and proposal.action is not None
        assert proposal.action.move is expected, cls.__name__


def test_there_is_one_mover_per_relative_direction():
    assert {cls.direction for cls in MOVERS} == set(RELATIVE)
    assert len(MOVERS) == 8
    assert [m().name for m in MOVERS][:3] == ["move_forward", "move_forward_right", "move_right"]


@given(st.sampled_from(COMPASS))
def test_relative_directions_are_consistent_for_every_heading(heading):
    dr, dc = heading.offset
    assert relative_move(heading, "forward") is heading
    assert relative_move(heading, "backward").offset == (-dr, -dc)
    left, right = relative_move(heading, "left"), relative_move(heading, "right")
    assert left.offset == tuple(-x for x in right.offset)
    # right is a clockwise quarter turn: (dr, dc) -> (dc, -dr) in (row, column)
    assert right.offset == (dc, -dr)
    moves = {relative_move(heading, d) for d in RELATIVE}
    assert moves == set(COMPASS)


@pytest.mark.parametrize("cls", MOVERS)
def test_movers_act_only_when_delegated(cls):
    percept = percept_from_rows(OPEN, heading=Move.E)
    assert cls().propose(percept, MindState(0)) is None
    assert cls().propose(percept, delegated_state()) is not None


def test_a_blocked_mover_still_asks_for_its_step_and_a_boxed_one_stays():
    blocked_north = ["##.", ".@.", "..."]  # heading E, left is N: blocked
    proposal = MoveLeft().propose(
        percept_from_rows(blocked_north, heading=Move.E), delegated_state()
    )
    assert proposal.action.move is Move.N
    assert "blocked" in proposal.reason
    boxed = ["###", "#@#", "###"]
    proposal = MoveForward().propose(percept_from_rows(boxed), delegated_state())
    assert proposal.action.move is Move.STAY


class Boss(Agent):
    """A reactive stand-in that hands control to one reflexive agent."""

    level = "reactive"

    def __init__(self, target):
        super().__init__("boss")
        self.target = target

    def propose(self, percept, state):
        return Proposal.select(self.target, f"use {self.target}")


def boss_mind(target):
    return Mind([Layer("reflexive", reflexive_agents()), Layer("reactive", [Boss(target)])], seed=0)


def test_a_delegated_mover_drives_the_mind():
    mind = boss_mind("move_left")
    action = mind.decide(percept_from_rows(OPEN, heading=Move.E))
    assert action.move is Move.N
    assert mind.last_trace.agents() == ["boss", "move_left", "collision_guard"]
    assert mind.last_trace.entries[1].choice == "move N"


def test_a_delegated_mover_that_is_blocked_is_turned_by_the_guard():
    # heading E, left is N: N is blocked, NE free, NW blocked -> the guard turns to NE.
    rows = ["##.", ".@.", "..."]
    mind = boss_mind("move_left")
    action = mind.decide(percept_from_rows(rows, heading=Move.E))
    assert action.move is Move.NE
    assert mind.last_trace.entries[1].choice == "move N"
    assert "changed path to NE" in mind.last_trace.entries[-1].reason


# -- SenseBoundary -----------------------------------------------------------------------


def sense(rows):
    state = MindState(0)
    agent, percept = SenseBoundary(), percept_from_rows(rows)
    agent.perceive(percept, state)
    assert agent.propose(percept, state) is None  # never acts
    return state.scratch


def test_in_the_middle_with_no_border_in_view():
    scratch = sense(["#....", ".....", "..@#.", ".....", "....#"])
    assert scratch == {"at_border": False, "in_middle": True, "toward_middle": None}


def test_border_in_view_but_not_adjacent():
    scratch = sense(["XXXXX", ".....", "..@..", ".....", "....."])
    assert scratch["at_border"] is False
    assert scratch["in_middle"] is False
    assert scratch["toward_middle"] is Move.S


@pytest.mark.parametrize(
    ("rows", "away"),
    [
        (["XXXXX", "XXXXX", "..@..", ".....", "....."], Move.S),
        ([".....", ".....", "..@..", "XXXXX", "XXXXX"], Move.N),
        (["XX...", "XX...", "XX@..", "XX...", "XX..."], Move.E),
        (["XXXXX", "XXXXX", "XX@..", "XX...", "XX..."], Move.SE),
        (["XXX", ".@.", "..."], Move.S),
        (["..X", ".@X", "..X"], Move.W),
    ],
)
def test_at_the_border_it_points_toward_the_middle(rows, away):
    scratch = sense(rows)
    assert scratch["at_border"] is True
    assert scratch["in_middle"] is False
    assert scratch["toward_middle"] is away


def test_blocks_are_not_the_border():
    scratch = sense(["###", "#@#", "###"])
    assert scratch["at_border"] is False and scratch["in_middle"] is True


# -- Wander ------------------------------------------------------------------------------


def test_wander_keeps_its_heading_when_it_does_not_turn():
    proposal = Wander(turn_probability=0.0).propose(
        percept_from_rows(OPEN, heading=Move.E), MindState(0)
    )
    assert proposal.action.move is Move.E
    assert proposal.reason == "keep heading"


def test_wander_always_turns_45_or_90_degrees_when_it_turns():
    percept = percept_from_rows(OPEN, heading=Move.E)
    moves = {
        Wander(turn_probability=1.0).propose(percept, MindState(seed)).action.move
        for seed in range(60)
    }
    assert moves == {Move.N, Move.NE, Move.SE, Move.S}


def test_wander_refuses_a_bad_turn_probability():
    for bad in (-0.1, 1.5):
        with pytest.raises(ValueError):
            Wander(turn_probability=bad)


@pytest.mark.parametrize("heading", COMPASS)
def test_a_reflexive_mind_turns_toward_the_middle_at_the_border(heading):
    mind = build_mind("reflexive", seed=0)
    mind.adjust("wander.turn_probability", 1.0)  # the border outranks random turns
    rows = ["XXXXX", "XXXXX", "..@..", ".....", "....."]
    action = mind.decide(percept_from_rows(rows, heading=heading))
    assert action.move is Move.S
    entry = mind.last_trace.dominant
    assert entry.agent == "wander" and "border" in entry.reason


def test_wander_at_a_corner_heads_diagonally_inward():
    mind = build_mind("reflexive", seed=0)
    rows = ["XXXXX", "XXXXX", "XX@..", "XX...", "XX..."]
    assert mind.decide(percept_from_rows(rows, heading=Move.NW)).move is Move.SE


def test_wander_is_tunable_by_a_higher_layer():
    assert Wander().tunable == ("turn_probability",)
    assert Wander().parameters() == {"turn_probability": 0.1}


def test_reflexive_agents_are_in_priority_order_with_the_guard_last():
    agents = reflexive_agents()
    assert isinstance(agents[0], SenseBoundary)
    assert isinstance(agents[-2], Wander)
    assert isinstance(agents[-1], CollisionGuard)
    assert {type(a) for a in agents[1:-2]} == set(MOVERS)
