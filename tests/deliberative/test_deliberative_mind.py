"""A BDI mind at work: the deliberative layer chooses, the lower layers carry it out."""

from __future__ import annotations

import pytest

from smca.core import Agent, AgentError, Layer, Mind, Move, Proposal, validate_dominance_graph
from smca.deliberative import BDIParameters, deliberative_agents
from smca.deliberative.agents import mover_for
from smca.deliberative.intentions import current_intention, reconsiderations
from smca.deliberative.parameters import PARAMETER_NAMES
from smca.reactive import reactive_agents
from smca.reflexive import reflexive_agents
from smca.testing import check_agent, percept_from_rows

BDI_NAMES = [
    "bdi_cure",
    "bdi_eat",
    "bdi_collect_golden_ore",
    "bdi_collect_crystal",
    "bdi_collect_ore",
    "bdi_explore",
]


def test_the_standard_society_shares_one_set_of_parameters():
    agents = deliberative_agents()
    assert [a.name for a in agents] == BDI_NAMES
    assert len({id(a.params) for a in agents}) == 1
    assert all(a.level == "deliberative" and a.tunable == PARAMETER_NAMES for a in agents)


def test_the_dominance_graph_validates_and_points_to_the_layers_used(bdi_mind):
    mind = bdi_mind()
    validate_dominance_graph(mind.graph)
    graph = mind.graph
    assert set(graph.successors("bdi_eat")) >= {
        "seek_standard_fungus",
        "seek_small_fungus",
        "move_forward",
        "move_back_left",
    }
    assert not graph.has_edge("bdi_eat", "seek_ore")
    assert graph.has_edge("bdi_cure", "seek_medicine")
    assert graph.has_edge("bdi_collect_crystal", "seek_crystal")
    assert set(graph.successors("bdi_explore")) == {"avoid_harm"} | {
        f"move_{d}"
        for d in (
            "forward forward_right right back_right backward back_left left forward_left".split()
        )
    }


def test_every_bdi_agent_passes_the_agent_check(window):
    percepts = [
        percept_from_rows(window(F=(1, 5), o=(5, 1)), energy=24.0),
        percept_from_rows(window(m=(0, 0), b=(3, 4)), diseased=True),
        percept_from_rows(window(g=(6, 6), c=(0, 3)), energy=90.0),
        percept_from_rows(window()),
    ]
    for agent in deliberative_agents():
        check_agent(agent, percepts)


def test_hungry_it_eats_through_the_reactive_seeker(bdi_mind, window):
    mind = bdi_mind()
    # standard fungus 2 steps NE, ore right next to the robot
    action = mind.decide(percept_from_rows(window(F=(1, 5), o=(3, 4)), energy=24.0))
    bdi, reactive, guard = mind.last_trace.entries
    assert (bdi.agent, bdi.choice) == ("bdi_eat", "select seek_standard_fungus")
    assert bdi.reason.startswith("hungry (energy 24 < 30): standard fungus at (-2, 2), 2 steps")
    assert "utility 14.0" in bdi.reason  # 10 x (1 + 36/60) - 2
    assert (reactive.agent, reactive.choice) == ("seek_standard_fungus", "move NE")
    assert guard.agent == "collision_guard" and action.move is Move.NE


def test_hungry_it_prefers_standard_fungus_to_a_nearer_small_one(bdi_mind, window):
    mind = bdi_mind()
    action = mind.decide(percept_from_rows(window(F=(0, 6), f=(3, 2)), energy=24.0))
    assert mind.last_trace.entries[0].choice == "select seek_standard_fungus"
    assert action.move is Move.NE


def test_diseased_it_cures_before_eating(bdi_mind, window):
    mind = bdi_mind()
    action = mind.decide(percept_from_rows(window(m=(1, 1), F=(3, 4)), diseased=True, energy=50.0))
    bdi, reactive, _ = mind.last_trace.entries
    assert (bdi.agent, bdi.choice, reactive.agent) == (
        "bdi_cure",
        "select seek_medicine",
        "seek_medicine",
    )
    assert bdi.reason.startswith("diseased: medicine at (-2, -2), 2 steps")
    assert action.move is Move.NW


def test_diseased_without_medicine_it_explores_for_some(bdi_mind, window):
    mind = bdi_mind()
    action = mind.decide(percept_from_rows(window(o=(3, 4)), diseased=True, energy=50.0))
    bdi = mind.last_trace.entries[0]
    assert bdi.agent == "bdi_cure" and bdi.choice.startswith("select move_")
    assert "explore toward" in bdi.reason and "(no medicine known)" in bdi.reason
    assert action.move is not Move.STAY


def test_it_never_steps_on_bad_fungus_toward_a_target(bdi_mind, window):
    for seed in range(5):
        mind = bdi_mind(seed)
        rows = window(b=[(2, 4), (3, 4), (4, 4)], F=(3, 6))
        action = mind.decide(percept_from_rows(rows, energy=20.0))
        assert action.move not in (Move.NE, Move.E, Move.SE)


def test_a_remembered_target_out_of_view_is_followed_by_reflexive_movers(bdi_mind, window):
    mind = bdi_mind()
    mind.decide(percept_from_rows(window(g=(3, 6)), position=(10, 10), energy=70.0))
    assert current_intention(mind.state).target == (10, 13)
    # four cells west the golden ore is out of view (radius 3): only beliefs know it
    action = mind.decide(
        percept_from_rows(window(), position=(10, 6), energy=68.0, heading=Move.N, cycle=1)
    )
    bdi, mover, _ = mind.last_trace.entries
    assert action.move in (Move.NE, Move.E, Move.SE)  # along an A* path east
    name = mover_for(Move.N, action.move)  # heading north: east is "right"
    assert bdi.agent == "bdi_collect_golden_ore" and bdi.choice == f"select {name}"
    assert f"remembered, out of view, A* step {action.move.name} via {name}" in bdi.reason
    assert "golden ore at (10, 13), 7 steps" in bdi.reason
    assert (mover.level, mover.agent) == ("reflexive", name)


@pytest.mark.parametrize(
    ("heading", "mover"),
    [
        (Move.N, "move_right"),
        (Move.E, "move_forward"),
        (Move.NE, "move_forward_right"),
        (Move.S, "move_left"),
        (Move.W, "move_backward"),
        (Move.SW, "move_back_left"),
    ],
)
def test_the_mover_is_chosen_relative_to_the_heading(heading, mover):
    assert mover_for(heading, Move.E) == mover


def test_a_plan_whose_target_vanishes_is_dropped_for_a_new_choice(bdi_mind, window):
    mind = bdi_mind()
    first = window(g=(0, 6), c=(6, 0))  # golden ore NE (worth 20), crystal SW (worth 12)
    mind.decide(percept_from_rows(first, position=(10, 10), energy=70.0))
    assert mind.last_trace.entries[0].agent == "bdi_collect_golden_ore"
    assert current_intention(mind.state).target == (7, 13)
    gone = window(c=(6, 0))  # another robot took the golden ore
    action = mind.decide(percept_from_rows(gone, position=(10, 10), energy=68.0, cycle=1))
    bdi = mind.last_trace.entries[0]
    assert bdi.agent == "bdi_collect_crystal" and bdi.choice == "select seek_crystal"
    assert bdi.reason.startswith(
        "reconsidered (target gone: golden ore no longer at (7, 13) (now empty)); "
    )
    assert "crystal at (13, 7), 3 steps" in bdi.reason
    assert current_intention(mind.state).target == (13, 7)
    last = reconsiderations(mind.state)[-1]
    assert (last.outcome, last.desire, last.target) == ("dropped", "collect_golden_ore", (7, 13))
    assert action.move is Move.SW


def test_a_committed_plan_gives_way_only_to_a_clearly_better_option(bdi_mind, window):
    for margin, expected in ((2.0, (0, 3)), (0.0, (0, -2))):
        mind = bdi_mind(params=BDIParameters(switch_margin=margin))
        mind.decide(percept_from_rows(window(g=(3, 6)), energy=70.0))
        assert current_intention(mind.state).target == (0, 3)
        # a second golden ore one step nearer appears: utility 18 against 17
        mind.decide(percept_from_rows(window(g=[(3, 6), (3, 1)]), energy=68.0, cycle=1))
        assert current_intention(mind.state).target == expected
    assert "better option: golden ore at (0, -2)" in mind.last_trace.entries[0].reason


class Boss(Agent):
    """A stand-in metacontrol agent that always hands control to one BDI agent."""

    level = "metacontrol"

    def __init__(self, pick: str) -> None:
        super().__init__("boss")
        self.pick = pick

    def propose(self, percept, state):
        return Proposal.select(self.pick, f"boss wants {self.pick}")


def mind_with_boss(pick: str) -> Mind:
    return Mind(
        [
            Layer("reflexive", reflexive_agents()),
            Layer("reactive", reactive_agents()),
            Layer("deliberative", deliberative_agents()),
            Layer("metacontrol", [Boss(pick)]),
        ],
        seed=0,
    )


def test_selected_by_a_higher_layer_it_pursues_its_desire_whatever_the_energy(window):
    mind = mind_with_boss("bdi_collect_ore")
    action = mind.decide(percept_from_rows(window(o=(3, 5), F=(1, 3)), energy=20.0))
    boss, bdi, reactive, _ = mind.last_trace.entries
    assert boss.choice == "select bdi_collect_ore"
    assert bdi.agent == "bdi_collect_ore" and bdi.choice == "select seek_ore"
    assert bdi.reason.startswith("chosen by boss: ore at (0, 2), 2 steps")
    assert reactive.agent == "seek_ore" and action.move in (Move.NE, Move.E, Move.SE)


def test_on_its_own_initiative_an_agent_acts_only_for_the_dominant_desire(bdi_mind, window):
    mind = bdi_mind()
    mind.decide(percept_from_rows(window(o=(3, 5), F=(1, 3)), energy=20.0))
    assert mind.last_trace.entries[0].agent == "bdi_eat"  # bdi_collect_ore abstained


def test_a_cure_agent_selected_while_healthy_leaves_the_choice_to_its_layer(window):
    mind = mind_with_boss("bdi_cure")
    action = mind.decide(percept_from_rows(window(F=(1, 3)), energy=20.0))
    entries = mind.last_trace.entries
    assert (entries[1].agent, entries[1].choice) == ("bdi_cure", "abstain")
    assert (entries[2].agent, entries[2].choice) == ("bdi_eat", "select seek_standard_fungus")
    assert action.move is Move.N


def test_beliefs_are_revised_even_in_cycles_the_deliberative_layer_is_skipped(window):
    class Skipper(Boss):
        def __init__(self) -> None:
            super().__init__("seek_ore")
            self.dominates = (*BDI_NAMES, "seek_ore")

    mind = Mind(
        [
            Layer("reflexive", reflexive_agents()),
            Layer("reactive", reactive_agents()),
            Layer("deliberative", deliberative_agents()),
            Layer("metacontrol", [Skipper()]),
        ],
        seed=0,
    )
    mind.decide(percept_from_rows(window(o=(3, 5), F=(0, 0)), position=(5, 5), cycle=4))
    assert [e.level for e in mind.last_trace.entries] == ["metacontrol", "reactive", "reflexive"]
    beliefs = mind.state.memory["beliefs"]
    assert beliefs.cycle == 4 and beliefs.cells_of("standard_fungus") == [(2, 2)]


def test_thresholds_are_tunable_through_the_mind(bdi_mind, window):
    rows = window(F=(2, 3), g=(1, 5))  # fungus 1 step N (worth 16), golden ore 2 steps NE
    mind = bdi_mind()
    mind.decide(percept_from_rows(rows, energy=24.0))
    assert mind.last_trace.entries[0].agent == "bdi_eat"
    mind.adjust("bdi_eat.e_low", 20)
    assert mind.agent("bdi_collect_ore").e_low == 20  # one society, one threshold
    assert mind.agent("bdi_eat").parameters()["e_low"] == 20
    mind.decide(percept_from_rows(rows, energy=24.0, cycle=1))
    assert mind.last_trace.entries[0].agent == "bdi_collect_golden_ore"  # no longer hungry
    with pytest.raises(ValueError):
        mind.adjust("bdi_eat.e_low", 99)  # above e_high
    assert mind.agent("bdi_eat").e_low == 20
    with pytest.raises(AgentError):
        mind.adjust("bdi_eat.appetite", 1)


def test_a_reset_forgets_beliefs_and_intentions(bdi_mind, window):
    mind = bdi_mind()
    mind.decide(percept_from_rows(window(g=(3, 6)), energy=70.0))
    assert "beliefs" in mind.state.memory and current_intention(mind.state) is not None
    mind.reset()
    assert "beliefs" not in mind.state.memory and current_intention(mind.state) is None
