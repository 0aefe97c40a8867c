"""smca.testing: drawn percepts and the checks researchers run on their own agents."""

from __future__ import annotations

import numpy as np
import pytest

from smca.batch import BatchKernel, register_kernel
from smca.core import BORDER, Agent, Guard, Layer, Mind, MindError, Move, Proposal
from smca.minds import LADDER, build_mind
from smca.reactive import reactive_agents
from smca.reflexive import ReflexiveAgent, Wander, reflexive_agents
from smca.testing import (
    batch_from_percepts,
    check_agent,
    check_batch_twin,
    check_mind,
    percept_from_rows,
)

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
        Proposal(reason="go", action="N"),
        Proposal.act("east", "go"),
        Proposal.act(1.7, "go"),
        Proposal.act(9, "go"),
        Proposal(reason="go", delegate=3),
        Proposal(reason=None, action=None),
        Proposal(reason="go", adjust=["x"]),
        Proposal.tune("go", {"body.teleport": True}),
        Proposal.tune("go", {"bad.colour": "red"}),
        ValueError("boom"),
    ],
    ids=[
        "string",
        "move",
        "non-action",
        "string-move",
        "float-move",
        "move-code-out-of-range",
        "int-delegate",
        "non-string-reason",
        "adjust-not-a-mapping",
        "unknown-body-request",
        "untunable-own-parameter",
        "raises",
    ],
)
def test_check_agent_fails_for_a_bad_agent(answer):
    with pytest.raises(AssertionError):
        check_agent(Bad(answer), percepts())


def test_check_agent_passes_for_a_well_behaved_custom_agent():
    check_agent(Bad(Proposal.act(Move.E, "east")), percepts())
    check_agent(Bad(Proposal.act(3, "east, by its code")), percepts())
    check_agent(Bad(None), percepts())


def test_a_move_code_becomes_its_move():
    assert Proposal.act(3, "east").action.move is Move.E
    assert Proposal.act(np.int64(0), "stay").action.move is Move.STAY


@pytest.mark.parametrize("method", ["perceive", "reset", "on_end"])
def test_check_agent_fails_for_an_agent_whose_other_methods_raise(method):
    agent = type("Raising", (Bad,), {method: lambda self, *args: 1 / 0})(None)
    with pytest.raises(AssertionError, match=f"{method}\\(\\) raised ZeroDivisionError"):
        check_agent(agent, percepts())


def test_check_agent_fails_for_a_delegate_outside_what_it_dominates():
    agent = Bad(Proposal.select("wander", "go"))
    agent.dominates = ("seek_ore",)
    with pytest.raises(AssertionError, match="may not dominate"):
        check_agent(agent, percepts())


def test_check_agent_and_layer_name_an_init_that_skipped_the_base_class():
    class NoSuper(Agent):
        level = "reactive"

        def __init__(self):
            self.threshold = 3

    with pytest.raises(AssertionError, match="must call super\\(\\).__init__"):
        check_agent(NoSuper(), percepts())
    with pytest.raises(MindError, match="NoSuper has no name and no dominates.*super"):
        Layer("reactive", [NoSuper()])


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


# -- batch twins -------------------------------------------------------------------------


class StayWhenWeak(ReflexiveAgent):
    """Stays put at or below ``below`` energy (moving costs more than standing)."""

    def __init__(self, name=None, *, below=30.0, **kw):
        super().__init__(name, **kw)
        self.below = below

    def propose(self, percept, state):
        if percept.energy <= self.below:
            return Proposal.act(Move.STAY, "weak: rest")
        return None


class StayWhenWeakKernel(BatchKernel):
    agent_class = StayWhenWeak

    def parameters(self, agent):
        return float(agent.below)

    def propose(self, slots, state):
        for slot in slots:
            below = np.array(slot.values)[slot.ids]
            rows = (state.pending & (state.batch.energy <= below)).nonzero()[0]
            state.decide(rows, np.zeros(rows.size, dtype=np.int64))


class StayWhenWeakWrongly(StayWhenWeak):
    """The same agent, given a twin with the wrong comparison."""


class WrongKernel(StayWhenWeakKernel):
    agent_class = StayWhenWeakWrongly

    def propose(self, slots, state):
        rows = (state.pending & (state.batch.energy < slots[0].values[0])).nonzero()[0]
        state.decide(rows, np.zeros(rows.size, dtype=np.int64))


register_kernel(StayWhenWeakKernel())
register_kernel(WrongKernel())


def resting_mind(agent_class, robot):
    reflexive = reflexive_agents()
    reflexive.insert(1, agent_class(below=float(10 * (robot % 4))))
    return Mind([Layer("reflexive", reflexive), Layer("reactive", reactive_agents())], seed=robot)


def cycles_of_batches(n=4):
    """Drawn 5x5 windows for six robots over ``n`` cycles, energies 0..50 in steps of 10."""
    fives = [rows for rows in WINDOWS if len(rows) == 5]
    return [
        batch_from_percepts(
            [
                percept_from_rows(fives[(robot + cycle) % len(fives)], cycle=cycle, energy=e)
                for robot, e in enumerate(np.arange(6) * 10.0)
            ]
        )
        for cycle in range(n)
    ]


def test_batch_from_percepts_gives_back_each_percept():
    percepts = [
        percept_from_rows(rows, energy=e) for rows, e in zip(WINDOWS[:2], (5, 9), strict=True)
    ]
    batch = batch_from_percepts(percepts)
    assert len(batch) == 2 and list(batch.index) == [0, 1]
    for row, percept in enumerate(percepts):
        again = batch.percept(row)
        assert (again.energy, again.heading, again.radius) == (percept.energy, percept.heading, 2)
        assert (again.window == percept.window).all() and (again.robots == percept.robots).all()


def test_batch_from_percepts_refuses_mixed_radii_and_nothing():
    with pytest.raises(ValueError, match="one radius"):
        batch_from_percepts([percept_from_rows(WINDOWS[0]), percept_from_rows(WINDOWS[2])])
    with pytest.raises(ValueError, match="at least one"):
        batch_from_percepts([])


def test_check_batch_twin_passes_for_standard_minds_and_a_registered_twin():
    check_batch_twin(lambda robot: build_mind("reactive", seed=robot), cycles_of_batches())
    check_batch_twin(lambda robot: resting_mind(StayWhenWeak, robot), cycles_of_batches())


def test_check_batch_twin_names_the_first_difference():
    with pytest.raises(AssertionError, match=r"cycle 0, robot 0: one by one STAY, in batch N"):
        check_batch_twin(
            lambda robot: resting_mind(StayWhenWeakWrongly, robot), cycles_of_batches()
        )


def test_check_batch_twin_names_agents_without_a_twin():
    class Restless(Wander):
        def propose(self, percept, state):
            return Proposal.act(Move.N, "restless")

    def make(robot):
        reflexive = [a for a in reflexive_agents() if not isinstance(a, Wander)]
        reflexive.insert(-1, Restless())
        return Mind([Layer("reflexive", reflexive)], seed=robot)

    with pytest.raises(AssertionError, match="no batch twin for restless"):
        check_batch_twin(make, cycles_of_batches(1))
