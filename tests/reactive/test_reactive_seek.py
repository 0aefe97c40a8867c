"""Each Seek agent steers toward its nearest reachable target, through the reflexive layer."""

from __future__ import annotations

import pytest

from smca.core import MindState, Move
from smca.reactive import (
    AvoidHarm,
    SeekCrystal,
    SeekGoldenOre,
    SeekKind,
    SeekMedicine,
    SeekOre,
    SeekSmallFungus,
    SeekStandardFungus,
    reactive_agents,
)
from smca.reflexive import CollisionGuard
from smca.testing import percept_from_rows

# (agent class, drawing character, keyword arguments that switch its own drive on)
SEEKERS = [
    (SeekStandardFungus, "F", {"energy": 30.0}),
    (SeekSmallFungus, "f", {"energy": 30.0}),
    (SeekMedicine, "m", {"diseased": True}),
    (SeekOre, "o", {}),
    (SeekGoldenOre, "g", {}),
    (SeekCrystal, "c", {}),
]
IDS = [cls.__name__ for cls, _, _ in SEEKERS]


def draw(rows, char):
    return [row.replace("T", char) for row in rows]


def ask(agent, rows, char, delegated=False, **kw):
    percept = percept_from_rows(draw(rows, char), **kw)
    state = MindState(0)
    state.delegated = delegated
    return agent.propose(percept, state), percept, state


@pytest.mark.parametrize(("cls", "char", "drive"), SEEKERS, ids=IDS)
def test_seeker_takes_the_path_around_a_block(cls, char, drive):
    rows = [
        "..T..",
        "####.",
        "..@..",
        ".....",
        ".....",
    ]
    proposal, _, _ = ask(cls(), rows, char, **drive)
    assert proposal is not None
    assert proposal.action.move is Move.E
    assert "4 steps" in proposal.reason


@pytest.mark.parametrize(("cls", "char", "drive"), SEEKERS, ids=IDS)
def test_seeker_prefers_the_nearest_reachable_target(cls, char, drive):
    rows = [
        "..###..",
        "..#T#..",
        "..###..",
        "...@..T",
        ".......",
        ".......",
        ".......",
    ]
    # the closest target (2 steps as the crow flies) is walled in: go for the east one
    proposal, _, _ = ask(cls(), rows, char, **drive)
    assert proposal is not None
    assert "3 steps" in proposal.reason
    assert proposal.action.move in (Move.E, Move.SE)


@pytest.mark.parametrize(("cls", "char", "drive"), SEEKERS, ids=IDS)
def test_seeker_goes_to_the_closer_of_two_targets(cls, char, drive):
    rows = [
        ".....",
        ".....",
        "..@..",
        "...T.",
        "T....",
    ]
    proposal, _, _ = ask(cls(), rows, char, **drive)
    assert proposal.action.move is Move.SE
    assert "1 steps" in proposal.reason


@pytest.mark.parametrize(("cls", "char", "drive"), SEEKERS, ids=IDS)
def test_seeker_abstains_with_no_target_in_view(cls, char, drive):
    others = "".join(c for c in "FfmogcbR#" if c != char)
    rows = [others[:5], others[5:] + "." * (10 - len(others)), "..@..", ".....", "....."]
    assert ask(cls(), rows, char, **drive)[0] is None
    assert ask(cls(), rows, char, delegated=True, **drive)[0] is None


@pytest.mark.parametrize(("cls", "char", "drive"), SEEKERS, ids=IDS)
def test_seeker_abstains_when_every_target_is_out_of_reach(cls, char, drive):
    rows = ["..T..", "#####", "..@..", ".....", "....."]
    assert ask(cls(), rows, char, delegated=True, **drive)[0] is None


@pytest.mark.parametrize(("cls", "char", "drive"), SEEKERS, ids=IDS)
def test_seeker_never_steps_into_bad_fungus_on_the_straight_line(cls, char, drive):
    rows = [
        "..T..",
        "..b..",
        "..@..",
        ".....",
        ".....",
    ]
    proposal, percept, state = ask(cls(), rows, char, **drive)
    assert proposal.action.move in (Move.NE, Move.NW)
    assert "bad_fungus" in state.avoid
    # and the guard, told to go straight, steps around the bad fungus too
    move, _ = CollisionGuard().legalise(percept, state, Move.N)
    assert move in (Move.NE, Move.NW)


@pytest.mark.parametrize(("cls", "char", "drive"), SEEKERS, ids=IDS)
def test_a_wall_of_bad_fungus_makes_the_target_unreachable(cls, char, drive):
    rows = ["..T..", "bbbbb", "..@..", ".....", "....."]
    assert ask(cls(), rows, char, **drive)[0] is None


def test_avoid_is_tunable():
    rows = ["..o..", "..b..", "..@..", ".....", "....."]
    agent = SeekOre()
    assert "avoid" in agent.tunable
    agent.avoid = ()
    proposal, _, state = ask(agent, rows, "o")
    assert proposal.action.move is Move.N
    assert state.avoid == set()


def test_a_seeker_of_an_avoided_kind_still_seeks_it():
    agent = SeekKind("seek_bad", kinds=["bad_fungus"])
    proposal, _, _ = ask(agent, [".....", "..b..", "..@..", ".....", "....."], "b")
    assert proposal.action.move is Move.N


def test_seek_kind_needs_a_target_kind():
    with pytest.raises(ValueError):
        SeekKind("nothing")
    with pytest.raises(ValueError):
        SeekKind("nothing", kinds=[])


def test_seek_kind_accepts_several_kinds():
    agent = SeekKind("seek_food", kinds=["standard_fungus", "small_fungus"])
    rows = [".....", ".....", "..@..", "...f.", "F...."]
    proposal, _, _ = ask(agent, rows, "x")
    assert proposal.action.move is Move.SE
    assert "standard_fungus/small_fungus" in proposal.reason


# -- drives ------------------------------------------------------------------------------

FOOD_N = [".....", "..T..", "..@..", ".....", "....."]


@pytest.mark.parametrize(("cls", "char"), [(SeekStandardFungus, "F"), (SeekSmallFungus, "f")])
def test_fungus_seekers_act_on_their_own_only_when_hungry(cls, char):
    agent = cls(hungry_below=60.0)
    assert ask(agent, FOOD_N, char, energy=60.0)[0].action.move is Move.N  # at the threshold
    assert ask(agent, FOOD_N, char, energy=20.0)[0].action.move is Move.N
    assert ask(agent, FOOD_N, char, energy=60.5)[0] is None
    assert ask(agent, FOOD_N, char, energy=99.0)[0] is None


@pytest.mark.parametrize(("cls", "char"), [(SeekStandardFungus, "F"), (SeekSmallFungus, "f")])
def test_fungus_seekers_always_act_when_delegated(cls, char):
    agent = cls(hungry_below=60.0)
    proposal = ask(agent, FOOD_N, char, delegated=True, energy=99.0)[0]
    assert proposal.action.move is Move.N


def test_hunger_threshold_is_tunable():
    agent = SeekStandardFungus()
    assert agent.hungry_below == 60.0
    assert set(agent.tunable) == {"avoid", "hungry_below"}
    agent.hungry_below = 95.0
    assert ask(agent, FOOD_N, "F", energy=90.0)[0].action.move is Move.N


def test_medicine_is_sought_on_its_own_only_when_diseased():
    agent = SeekMedicine()
    assert ask(agent, FOOD_N, "m", diseased=False)[0] is None
    assert ask(agent, FOOD_N, "m", diseased=True)[0].action.move is Move.N
    assert ask(agent, FOOD_N, "m", delegated=True, diseased=False)[0].action.move is Move.N


@pytest.mark.parametrize(
    ("cls", "char"), [(SeekOre, "o"), (SeekGoldenOre, "g"), (SeekCrystal, "c")]
)
def test_collectors_always_want_their_target(cls, char):
    assert ask(cls(), FOOD_N, char, energy=1.0)[0].action.move is Move.N
    assert ask(cls(), FOOD_N, char, energy=100.0, diseased=True)[0].action.move is Move.N


def test_avoid_harm_marks_bad_fungus_and_never_acts():
    percept = percept_from_rows(draw(FOOD_N, "b"))
    state = MindState(0)
    agent = AvoidHarm()
    agent.perceive(percept, state)
    assert agent.propose(percept, state) is None
    assert state.avoid == {"bad_fungus"}


def test_standard_reactive_society_order():
    names = [a.name for a in reactive_agents()]
    assert names[names.index("seek_medicine") :] == [
        "seek_medicine",
        "seek_standard_fungus",
        "seek_small_fungus",
        "seek_golden_ore",
        "seek_crystal",
        "seek_ore",
    ]
