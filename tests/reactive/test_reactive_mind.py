"""The reactive mind: cure, eat, then collect by value, through the reflexive layer."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smca.core import COMPASS, Agent, Layer, Mind, Move, Proposal
from smca.minds import build_mind
from smca.reactive import reactive_agents
from smca.reflexive import reflexive_agents
from smca.testing import percept_from_rows

# window cells (7x7, robot at (3, 3)) whose first shortest step is unique
NW_CORNER, NE_CORNER, SE_CORNER, SW_CORNER = (0, 0), (0, 6), (6, 6), (6, 0)
EAST, WEST = (3, 4), (3, 2)


def window(**cells):
    """A 7x7 open window with ``char=(row, col)`` or ``char=[(row, col), ...]`` placed."""
    grid = [["."] * 7 for _ in range(7)]
    grid[3][3] = "@"
    for char, where in cells.items():
        for r, c in where if isinstance(where, list) else [where]:
            grid[r][c] = char
    return ["".join(row) for row in grid]


def decide(rows, **kw):
    mind = build_mind("reactive", seed=0)
    action = mind.decide(percept_from_rows(rows, **kw))
    return action.move, mind.last_trace


def test_diseased_with_medicine_and_ore_visible_takes_medicine():
    rows = window(m=NW_CORNER, o=EAST)
    move, trace = decide(rows, diseased=True, energy=90.0)
    assert move is Move.NW
    assert trace.dominant.agent == "seek_medicine"
    assert decide(rows, diseased=False, energy=90.0)[0] is Move.E


def test_medicine_outranks_food_even_when_hungry():
    rows = window(m=NW_CORNER, F=EAST)
    assert decide(rows, diseased=True, energy=10.0)[0] is Move.NW


def test_hungry_with_fungus_and_ore_visible_eats():
    rows = window(F=SE_CORNER, o=EAST)
    move, trace = decide(rows, energy=40.0)
    assert move is Move.SE
    assert trace.dominant.agent == "seek_standard_fungus"


def test_not_hungry_with_fungus_and_ore_visible_collects():
    rows = window(F=SE_CORNER, o=EAST)
    move, trace = decide(rows, energy=90.0)
    assert move is Move.E
    assert trace.dominant.agent == "seek_ore"


def test_standard_fungus_before_small_fungus():
    rows = window(F=SE_CORNER, f=EAST)
    assert decide(rows, energy=40.0)[0] is Move.SE
    assert decide(window(f=SE_CORNER, o=EAST), energy=40.0)[0] is Move.SE


def test_golden_ore_before_crystal_before_ore():
    everything = window(g=NE_CORNER, c=SW_CORNER, o=EAST)
    move, trace = decide(everything, energy=90.0)
    assert (move, trace.dominant.agent) == (Move.NE, "seek_golden_ore")
    move, trace = decide(window(c=SW_CORNER, o=EAST), energy=90.0)
    assert (move, trace.dominant.agent) == (Move.SW, "seek_crystal")
    move, trace = decide(window(o=SW_CORNER, c=NE_CORNER), energy=90.0)
    assert (move, trace.dominant.agent) == (Move.NE, "seek_crystal")
    move, trace = decide(window(o=SW_CORNER), energy=90.0)
    assert (move, trace.dominant.agent) == (Move.SW, "seek_ore")


def test_nothing_in_view_falls_back_to_the_reflexive_layer():
    move, trace = decide(window(), heading=Move.W, energy=90.0)
    assert trace.dominant.level == "reflexive"
    assert trace.dominant.agent == "wander"
    assert move is not Move.STAY


def test_the_reactive_mind_steps_around_bad_fungus_toward_food():
    rows = window(F=(1, 3), b=(2, 3))
    move, _ = decide(rows, energy=30.0, heading=Move.N)
    assert move in (Move.NE, Move.NW)


def test_the_reactive_mind_wanders_around_bad_fungus_too():
    rows = window(b=[(2, 2), (2, 3), (2, 4)])
    mind = build_mind("reactive", seed=0)
    mind.adjust("wander.turn_probability", 0.0)
    action = mind.decide(percept_from_rows(rows, heading=Move.N))
    assert action.move in (Move.E, Move.W)


@st.composite
def cluttered(draw):
    cells = draw(st.lists(st.sampled_from("....#RbFfogcm"), min_size=49, max_size=49))
    rows = ["".join(cells[r * 7 : (r + 1) * 7]) for r in range(7)]
    rows[3] = rows[3][:3] + "@" + rows[3][4:]
    return rows


@settings(max_examples=150, deadline=None)
@given(
    cluttered(),
    st.sampled_from(COMPASS),
    st.floats(0.0, 100.0),
    st.booleans(),
    st.integers(0, 2**16),
)
def test_the_reactive_mind_never_steps_into_a_block_robot_or_bad_fungus(
    rows, heading, energy, diseased, seed
):
    mind = build_mind("reactive", seed=seed)
    percept = percept_from_rows(rows, heading=heading, energy=energy, diseased=diseased)
    move = mind.decide(percept).move
    ok = {m for m in COMPASS if rows[3 + m.offset[0]][3 + m.offset[1]] not in "#Rb"}
    if ok:
        assert move in ok
    else:
        assert move is Move.STAY


def test_the_reactive_mind_collects_in_a_tiny_world():
    """Walk a real grid: the mind reaches the ore behind a wall without touching the wall."""
    grid = np.array(
        [
            list("....o...."),
            list("...###..."),
            list("........."),
            list("........."),
            list("........."),
        ]
    )
    pos, heading = (2, 4), Move.N
    mind = build_mind("reactive", seed=0)
    for cycle in range(12):
        rows = []
        for dr in range(-2, 3):
            row = ""
            for dc in range(-2, 3):
                r, c = pos[0] + dr, pos[1] + dc
                if (dr, dc) == (0, 0):
                    row += "@"
                elif 0 <= r < grid.shape[0] and 0 <= c < grid.shape[1]:
                    row += grid[r, c]
                else:
                    row += "X"
            rows.append(row)
        move = mind.decide(percept_from_rows(rows, heading=heading, cycle=cycle)).move
        r, c = pos[0] + move.offset[0], pos[1] + move.offset[1]
        assert grid[r, c] in ".o"
        if move is not Move.STAY:
            pos, heading = (r, c), move
        if grid[pos] == "o":
            break
    else:
        pytest.fail("the ore behind the wall was never reached")
    assert cycle == 3  # four steps: around the end of the wall and back


class _Deliberator(Agent):
    """A higher-layer stand-in that sends the robot straight ahead through a reflexive mover."""

    level = "deliberative"

    def __init__(self):
        reactive = [agent.name for agent in reactive_agents()]
        super().__init__("deliberator", dominates=[*reactive, "move_forward"])

    def propose(self, percept, state):
        return Proposal.select("move_forward", "straight ahead")


def test_bad_fungus_is_avoided_even_when_a_higher_layer_bypasses_the_reactive_agents():
    mind = Mind(
        [
            Layer("reflexive", reflexive_agents()),
            Layer("reactive", reactive_agents()),
            Layer("deliberative", [_Deliberator()]),
        ],
        seed=0,
        record_trace=True,
    )
    percept = percept_from_rows(["...", ".@.", "..."], heading=Move.N)
    assert mind.decide(percept).move is Move.N
    bad_ahead = percept_from_rows([".b.", ".@.", "..."], heading=Move.N)
    action = mind.decide(bad_ahead)
    assert action.move is not Move.N
    assert mind.last_trace.agents()[:2] == ["deliberator", "move_forward"]
