"""Moves, actions and the proposal constructors."""

from __future__ import annotations

from types import MappingProxyType

import pytest
from hypothesis import given
from hypothesis import strategies as st

from smca.core import COMPASS, STAY, Action, Move, Proposal

EXPECTED_OFFSETS = {
    Move.STAY: (0, 0),
    Move.N: (-1, 0),
    Move.NE: (-1, 1),
    Move.E: (0, 1),
    Move.SE: (1, 1),
    Move.S: (1, 0),
    Move.SW: (1, -1),
    Move.W: (0, -1),
    Move.NW: (-1, -1),
}

compass_moves = st.sampled_from(COMPASS)


def test_move_values_follow_the_discrete_9_order():
    assert [m.name for m in Move] == ["STAY", "N", "NE", "E", "SE", "S", "SW", "W", "NW"]
    assert [int(m) for m in Move] == list(range(9))
    assert COMPASS == tuple(Move)[1:]
    assert Move.STAY not in COMPASS


@pytest.mark.parametrize("move", list(Move))
def test_offsets_are_row_column_steps_with_north_up(move):
    assert move.offset == EXPECTED_OFFSETS[move]


def test_compass_offsets_are_the_eight_distinct_neighbours():
    offsets = {m.offset for m in COMPASS}
    assert len(offsets) == 8
    assert all(max(abs(dr), abs(dc)) == 1 for dr, dc in offsets)


@pytest.mark.parametrize(
    ("move", "eighths", "expected"),
    [
        (Move.N, 1, Move.NE),
        (Move.N, 2, Move.E),
        (Move.N, 4, Move.S),
        (Move.N, -1, Move.NW),
        (Move.N, -2, Move.W),
        (Move.W, 2, Move.N),
        (Move.NW, 1, Move.N),
        (Move.E, 3, Move.SW),
        (Move.SE, 8, Move.SE),
        (Move.S, -9, Move.SE),
        (Move.STAY, 3, Move.STAY),
    ],
)
def test_rotated_turns_clockwise_in_eighths(move, eighths, expected):
    assert move.rotated(eighths) is expected


@given(compass_moves, st.integers(-20, 20), st.integers(-20, 20))
def test_rotations_compose(move, a, b):
    assert move.rotated(a).rotated(b) is move.rotated(a + b)
    assert move.rotated(a).rotated(-a) is move


@given(compass_moves)
def test_half_turn_reverses_and_quarter_turn_is_perpendicular(move):
    dr, dc = move.offset
    assert move.rotated(4).offset == (-dr, -dc)
    # A clockwise quarter turn of (dr, dc) in (row, column) coordinates is (dc, -dr).
    assert move.rotated(2).offset == (dc, -dr)


@pytest.mark.parametrize("move", list(Move))
def test_from_offset_inverts_offset(move):
    assert Move.from_offset(*move.offset) is move


@pytest.mark.parametrize(
    ("dr", "dc", "expected"),
    [(-5, 3, Move.NE), (7, 0, Move.S), (0, -2, Move.W), (4, -9, Move.SW), (0, 0, Move.STAY)],
)
def test_from_offset_uses_only_the_signs(dr, dc, expected):
    assert Move.from_offset(dr, dc) is expected


@given(st.integers(-50, 50), st.integers(-50, 50))
def test_from_offset_matches_signs_for_any_offset(dr, dc):
    move = Move.from_offset(dr, dc)
    sign = lambda x: (x > 0) - (x < 0)  # noqa: E731
    assert move.offset == (sign(dr), sign(dc))


def test_action_defaults_and_stay():
    action = Action()
    assert action.move is Move.STAY
    assert action.power_level is None
    assert action.perception_radius is None
    assert action.decision_cost == 0.0
    assert STAY == Action()
    with pytest.raises(AttributeError):
        action.move = Move.N  # frozen


def test_proposal_select_delegates_and_carries_adjustments():
    proposal = Proposal.select("seek_ore", "collect", **{"wander.turn_probability": 0.5})
    assert proposal.delegate == "seek_ore"
    assert proposal.reason == "collect"
    assert proposal.action is None
    assert dict(proposal.adjust) == {"wander.turn_probability": 0.5}


def test_proposal_select_without_adjustments_has_none():
    proposal = Proposal.select("seek_ore", "collect")
    assert dict(proposal.adjust) == {}


def test_proposal_act_fixes_the_step():
    proposal = Proposal.act(Move.SE, "go")
    assert proposal.action == Action(move=Move.SE)
    assert proposal.delegate is None
    assert dict(proposal.adjust) == {}
    assert proposal.reason == "go"


def test_proposal_tune_copies_the_changes():
    changes = {"seek_ore.avoid": (), "body.perception_radius": 3}
    proposal = Proposal.tune("retune", changes)
    changes["seek_ore.avoid"] = ("x",)
    assert dict(proposal.adjust) == {"seek_ore.avoid": (), "body.perception_radius": 3}
    assert proposal.delegate is None
    assert proposal.action is None


def test_plain_proposal_has_an_empty_read_only_adjust():
    proposal = Proposal(reason="nothing")
    assert isinstance(proposal.adjust, MappingProxyType)
    assert len(proposal.adjust) == 0
    with pytest.raises(TypeError):
        proposal.adjust["x.y"] = 1  # type: ignore[index]
