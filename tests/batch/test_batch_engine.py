"""Batch decisions: the same moves, costs and random draws as deciding robot by robot."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smca.batch import BatchMinds, PerceptBatch, decide_batch, kernel_for
from smca.core import Layer, Mind, Move
from smca.minds import build_mind
from smca.reactive import AvoidHarm, SeekCrystal, SeekKind, SeekOre, SeekStandardFungus
from smca.reflexive import CollisionGuard, MoveForward, SenseBoundary, Wander, reflexive_agents
from smca.testing import LEGEND, check_batch_twin, random_batch


def one_by_one(minds, batch):
    actions = [mind.decide(batch.percept(row)) for row, mind in enumerate(minds)]
    return np.array([a.move for a in actions]), np.array([a.decision_cost for a in actions])


def assert_same(make_mind, m=12, radius=3, cycles=6, seed=0):
    """Twin minds (same seeds) decide the same batches one by one and in batch."""
    batches = [random_batch(seed * 1000 + cycle, m, radius, cycle) for cycle in range(cycles)]
    check_batch_twin(lambda robot: make_mind(seed + robot), batches)


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    radius=st.integers(0, 3),
    mind=st.sampled_from(["reflexive", "reactive"]),
)
def test_standard_minds_decide_the_same_in_batch(seed, radius, mind):
    assert_same(lambda s: build_mind(mind, seed=s), radius=radius, seed=seed)


def test_many_robots_one_batch():
    assert_same(lambda s: build_mind("reactive", seed=s), m=300, cycles=3, seed=7)


def test_decision_costs_follow_each_minds_costs():
    costs = {"reflexive": 0.25, "reactive": 0.5}
    assert_same(lambda s: build_mind("reactive", seed=s, decision_costs=costs), seed=3)


def test_parameters_may_differ_from_robot_to_robot():
    def make(seed):
        mind = build_mind("reactive", seed=seed)
        mind.adjust("seek_standard_fungus.hungry_below", float(seed % 5) * 25)
        mind.adjust("seek_ore.avoid", ("bad_fungus", "crystal") if seed % 2 else ())
        mind.agent("wander").turn_probability = (seed % 3) / 2
        return mind

    assert_same(make, m=30, seed=11)


def test_custom_societies_of_builtin_agents():
    def make(seed):
        reactive = [
            AvoidHarm(kinds=("bad_fungus", "small_fungus")),
            SeekKind("seek_shiny", kinds=("crystal", "golden_ore", "ore")),
            SeekStandardFungus(hungry_below=80.0, avoid=()),
            SeekKind("seek_poison", kinds=("bad_fungus",)),
        ]
        layers = [Layer("reflexive", reflexive_agents()), Layer("reactive", reactive)]
        return Mind(layers, seed=seed)

    assert_same(make, m=30, seed=5)


def test_a_mind_without_a_wanderer_stays_unless_it_seeks():
    def make(seed):
        reflexive = [SenseBoundary(), MoveForward(), CollisionGuard()]
        layers = [Layer("reflexive", reflexive), Layer("reactive", [SeekOre()])]
        return Mind(layers, seed=seed)

    assert_same(make, seed=2)


def test_settings_changed_after_building_are_read_on_refresh():
    alone = [build_mind("reactive", seed=i) for i in range(10)]
    together = [build_mind("reactive", seed=i) for i in range(10)]
    plan = BatchMinds(together)
    for mind in alone + together:
        mind.adjust("seek_standard_fungus.hungry_below", 100.0)
    plan.refresh()
    batch = random_batch(1, 10, 3)
    np.testing.assert_array_equal(plan.decide(batch).moves, one_by_one(alone, batch)[0])


class Hesitant(SeekOre):
    """A user's subclass: it overrides the per-robot method."""

    def propose(self, percept, state):
        return None


class Shiny(SeekOre):
    """A user's subclass that only changes a class attribute: it keeps its batch twin."""

    kinds = ("crystal",)


def test_a_subclass_that_overrides_propose_has_no_batch_twin():
    assert kernel_for(SeekOre()) is not None
    assert kernel_for(Shiny()) is kernel_for(SeekOre())
    assert kernel_for(Hesitant()) is None

    class Picky(SeekCrystal):
        def wants(self, percept, state):
            return percept.energy > 10

    assert kernel_for(Picky()) is None


def test_agents_without_twins_are_asked_inside_the_batch():
    def make(seed, agent):
        layers = [Layer("reflexive", reflexive_agents()), Layer("reactive", [agent])]
        return Mind(layers, seed=seed)

    minds = [make(0, Hesitant()), make(1, Shiny()), build_mind("reactive", seed=2)]
    minds.append(build_mind("reactive", seed=3, record_trace=True))
    twins = [make(0, Hesitant()), make(1, Shiny()), build_mind("reactive", seed=2)]
    twins.append(build_mind("reactive", seed=3, record_trace=True))
    plan = BatchMinds(minds)
    assert plan.batched.tolist() == [True, True, True, False]
    assert plan.reasons == {3: "it records its decision trace (record_trace=True)"}
    batch = random_batch(4, 4, 3)
    decision = plan.decide(batch)
    np.testing.assert_array_equal(decision.moves, one_by_one(twins, batch)[0])
    assert sorted(decision.actions) == [3]
    assert minds[0].last_trace is None and minds[3].last_trace is not None


def test_wide_windows_are_decided_one_by_one():
    minds = [build_mind("reactive", seed=i) for i in range(5)]
    twins = [build_mind("reactive", seed=i) for i in range(5)]
    batch = random_batch(9, 5, 4)
    decision = BatchMinds(minds).decide(batch)
    np.testing.assert_array_equal(decision.moves, one_by_one(twins, batch)[0])
    assert sorted(decision.actions) == list(range(5))


def test_decide_batch_is_a_one_off_batch_decision():
    minds = [build_mind("reflexive", seed=i) for i in range(8)]
    twins = [build_mind("reflexive", seed=i) for i in range(8)]
    batch = random_batch(3, 8, 2)
    moves, costs = decide_batch(minds, batch)
    expected_moves, expected_costs = one_by_one(twins, batch)
    np.testing.assert_array_equal(moves, expected_moves)
    np.testing.assert_array_equal(costs, expected_costs)


def test_percept_of_a_row_is_the_robots_percept():
    batch = random_batch(0, 3, 2, cycle=7)
    percept = batch.percept(1)
    assert percept.cycle == 7 and percept.radius == 2
    assert percept.position == tuple(batch.positions[1].tolist())
    assert percept.heading is Move(int(batch.headings[1]))
    assert percept.energy == batch.energy[1] and percept.diseased == batch.diseased[1]
    np.testing.assert_array_equal(percept.window, batch.windows[1])
    np.testing.assert_array_equal(percept.robots, batch.robots[1])
    assert percept.extras["robot"] == 1
    assert len(batch.percepts()) == 3


def test_decide_needs_one_mind_index_per_row():
    plan = BatchMinds([build_mind("reflexive", seed=0)])
    with pytest.raises(ValueError, match="one mind index per row"):
        plan.decide(random_batch(0, 2, 1), np.array([0]))


def test_guard_tie_breaks_draw_from_each_robots_generator():
    # A robot heading into a wall with two equally close ways out draws which one.
    rows = ["#####", "#...#", "#.@.#", "#...#", "#####"]
    codes = {".": LEGEND["empty"], "#": LEGEND["block"], "@": LEGEND["empty"]}
    window = np.array([[codes[ch] for ch in row] for row in rows], dtype=np.int8)
    window[1, 2] = LEGEND["block"]  # north is blocked: NE and NW are equally close
    m = 40
    batch = PerceptBatch(
        cycle=0,
        index=np.arange(m),
        positions=np.zeros((m, 2), dtype=int),
        headings=np.full(m, Move.N.value),
        energy=np.full(m, 90.0),
        energy_cap=np.full(m, 100.0),
        diseased=np.zeros(m, dtype=bool),
        windows=np.repeat(window[None], m, axis=0),
        blocked=np.repeat((window == LEGEND["block"])[None], m, axis=0),
        robots=np.zeros((m, 5, 5), dtype=bool),
        legend=LEGEND,
        radius=2,
    )

    def make(seed):
        agents = [SenseBoundary(), Wander(turn_probability=0.0), CollisionGuard()]
        return Mind([Layer("reflexive", agents)], seed=seed)

    minds, twins = [make(i) for i in range(m)], [make(i) for i in range(m)]
    moves = BatchMinds(minds).decide(batch).moves
    np.testing.assert_array_equal(moves, one_by_one(twins, batch)[0])
    assert set(moves.tolist()) == {Move.NE.value, Move.NW.value}
