"""smca.testing: drawn percepts and the checks researchers run on their own agents."""

from __future__ import annotations

import pytest

from smca.core import BORDER, Agent, Guard, Layer, Mind, Move, Proposal
from smca.minds import LADDER, build_mind
from smca.reactive import reactive_agents
from smca.reflexive import Wander, reflexive_agents
from smca.testing import check_agent, check_mind, percept_from_rows

WINDOWS = [
    [".....", ".....", "..@..", ".....", "....."],
    ["XXXXX", "X#F.o", "X.@bm", "X.Rgc", "X.f.."],
    ["###", "#@#", "###"],
    ["RRR", "R@R", "RRR"],
    [".......", ".#...o.", "..b....", "...@...", "....F..", ".m.....", "......g"],
]


def percepts():
    out = []
    for cycle, rows in enumerate(WINDOWS):
        for energy, diseased, heading in ((90.0, False, Move.N), (20.0, True, Move.SW)):
            out.append(
                percept_from_rows(
                    rows, cycle=cycle, energy=energy, diseased=diseased, heading=heading
                )
            )
    return out


# -- percept_from_rows -------------------------------------------------------------------


def test_percept_from_rows_draws_the_window():
    p = percept_from_rows(["X#R", "o@b", "..."], energy=7, diseased=True, heading=Move.E, cycle=3)
    assert p.radius == 1 and p.window.shape == (3, 3)
    assert (p.energy, p.diseased, p.heading, p.cycle) == (7, True, Move.E, 3)
    assert p.kind_at(-1, -1) == BORDER
    assert p.kind_at(-1, 0) == "block"
    assert p.kind_at(-1, 1) == "empty"  # a robot stands on an empty cell
    assert p.kind_at(0, -1) == "ore"
    assert p.kind_at(0, 1) == "bad_fungus"
    assert p.robots.tolist() == [[False, False, True], [False, False, False], [False] * 3]
    assert p.blocked.tolist() == [[True, True, False], [False, False, False], [False] * 3]
    assert [p.is_free(-1, c) for c in (-1, 0, 1)] == [False, False, False]
    assert p.is_free(0, 1) and p.is_free(1, 0)
    assert not p.is_free(2, 0)  # outside the window
    assert p.offsets_of("ore").tolist() == [[0, -1]]
    assert p.sees("bad_fungus") and not p.sees("crystal")
    assert p.offsets_of("no_such_kind").shape == (0, 2)


@pytest.mark.parametrize("rows", [["..", ".@"], ["...", "...", "..@"], ["...", ".@", "..."]])
def test_percept_from_rows_refuses_bad_drawings(rows):
    with pytest.raises(ValueError):
        percept_from_rows(rows)


# -- check_agent / check_mind on the standard society ------------------------------------


@pytest.mark.parametrize(
    "agent", [*reflexive_agents(), *reactive_agents()], ids=lambda agent: agent.name
)
def test_check_agent_passes_for_every_standard_agent(agent):
    check_agent(agent, percepts())


@pytest.mark.parametrize("name", LADDER)
def test_check_mind_passes_for_every_standard_mind(name):
    check_mind(build_mind(name, seed=0), percepts())


# -- and on bad ones ---------------------------------------------------------------------


class Bad(Agent):
    """A reactive agent that answers whatever it is given."""

    level = "reactive"

    def __init__(self, answer, name="bad"):
        super().__init__(name)
        self.answer = answer

    def propose(self, percept, state):
        if isinstance(self.answer, Exception):
            raise self.answer
        return self.answer


@pytest.mark.parametrize(
    "answer",
    [
        "N",
        Move.N,
        Proposal(reason="go", action=Move.N),
        Proposal(reason="go", delegate=3),
        Proposal(reason=None, action=None),
        ValueError("boom"),
    ],
    ids=["string", "move", "non-action", "int-delegate", "non-string-reason", "raises"],
)
def test_check_agent_fails_for_a_bad_agent(answer):
    with pytest.raises(AssertionError):
        check_agent(Bad(answer), percepts())


def test_check_agent_passes_for_a_well_behaved_custom_agent():
    check_agent(Bad(Proposal.act(Move.E, "east")), percepts())
    check_agent(Bad(None), percepts())


def test_check_agent_fails_for_an_unknown_level():
    agent = Bad(None)
    agent.level = "telepathy"
    with pytest.raises(AssertionError, match="telepathy"):
        check_agent(agent, percepts())


def test_check_agent_fails_for_a_missing_tunable_attribute():
    class Sloppy(Bad):
        tunable = ("threshold",)

    with pytest.raises(AssertionError, match="threshold"):
        check_agent(Sloppy(None), percepts())


def test_check_agent_fails_for_a_nameless_agent_and_a_non_agent():
    agent = Bad(None)
    agent.name = ""
    with pytest.raises(AssertionError):
        check_agent(agent, percepts())
    with pytest.raises(AssertionError):
        check_agent(object(), percepts())


class RecklessGuard(Guard):
    """Lets every intended step through, blocked or not."""

    def legalise(self, percept, state, move):
        return move, "trust me"


def test_check_mind_fails_for_a_mind_that_walks_into_a_block():
    mind = Mind([Layer("reflexive", [Wander(turn_probability=0.0), RecklessGuard()])], seed=0)
    boxed = percept_from_rows(["###", "#@#", "###"], heading=Move.N)
    with pytest.raises(AssertionError, match="blocked"):
        check_mind(mind, [boxed])


def test_check_mind_fails_for_a_mind_that_leaves_no_trace():
    class Silent(Mind):
        def decide(self, percept):
            action = super().decide(percept)
            self.last_trace = None
            return action

    mind = Silent([Layer("reflexive", reflexive_agents())], seed=0)
    with pytest.raises(AssertionError, match="trace"):
        check_mind(mind, percepts()[:1])


def test_percepts_used_here_cover_every_symbol():
    seen = set("".join("".join(rows) for rows in WINDOWS))
    assert seen >= set(".#XRFfbogcm@")
