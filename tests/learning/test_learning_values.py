"""The value learner: it learns what each collected kind pays and hands it to the BDI layer.

Checked on drawn percepts (the kind stepped onto, the recency-weighted update, nothing
learned without a collection) and in the classic world: where the world pays what the
BDI layer was told nothing changes, and where ore and golden ore pay the other way round
the BDI layer's values follow the payments and outlive the episode.
"""

from __future__ import annotations

import pytest

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import run_minds
from smca.core import Layer, Mind, MindState
from smca.deliberative import deliberative_agents
from smca.deliberative.parameters import BDIParameters
from smca.learning import ValueLearner
from smca.learning.values import collected_kind
from smca.minds import build_mind, standard_layer
from smca.testing import percept_from_rows

ORE_EAST = [".....", ".....", "..@o.", ".....", "....."]
OPEN = [".....", ".....", "..@..", ".....", "....."]
REVALUED = {"kinds": {"ore": {"score": 5.0}, "golden_ore": {"score": 1.0}}}


def bdi_state() -> tuple[MindState, BDIParameters]:
    agents = deliberative_agents()
    state = MindState()
    state.agents = {a.name: a for a in agents}
    return state, agents[0].params


def test_collected_kind_is_the_cell_stepped_onto():
    before = percept_from_rows(ORE_EAST, position=(5, 5))
    assert collected_kind(before, percept_from_rows(OPEN, position=(5, 6))) == "ore"
    assert collected_kind(before, percept_from_rows(OPEN, position=(5, 5))) is None
    assert collected_kind(before, percept_from_rows(OPEN, position=(4, 5))) == "empty"


def test_a_payment_moves_the_value_by_the_learning_rate():
    state, params = bdi_state()
    learner = ValueLearner(learning_rate=0.5)
    learner.perceive(percept_from_rows(ORE_EAST, position=(5, 5), score=0.0), state)
    learner.perceive(percept_from_rows(OPEN, position=(5, 6), score=5.0), state)
    assert params.score_values["ore"] == pytest.approx(1.0 + 0.5 * (5.0 - 1.0))
    assert learner.values == {"ore": pytest.approx(3.0)}
    assert params.score_values["golden_ore"] == 5.0  # nothing collected, nothing learned


def test_no_score_change_teaches_nothing():
    state, params = bdi_state()
    learner = ValueLearner()
    given = dict(params.score_values)
    learner.perceive(percept_from_rows(ORE_EAST, position=(5, 5)), state)
    learner.perceive(percept_from_rows(OPEN, position=(5, 6)), state)  # stepped, not paid
    assert params.score_values == given and learner.collections == 0


def test_a_fresh_bdi_society_is_given_the_learned_values():
    state, params = bdi_state()
    learner = ValueLearner(learning_rate=1.0)
    learner.values = {"golden_ore": 1.0}
    learner.perceive(percept_from_rows(OPEN), state)
    assert params.score_values["golden_ore"] == 1.0


def run_life(mind: Mind, world: dict, seed: int, cycles: int = 300) -> None:
    mind.reset(seed=seed)
    run_minds(
        FungusWorld(WorldConfig.from_mapping({**world, "robots": 1}), seed=seed), [mind], cycles
    )


def value_learner(mind: Mind) -> ValueLearner:
    return next(a for a in mind.agents() if isinstance(a, ValueLearner))


def test_where_the_world_pays_as_told_the_values_stay_exact():
    mind = build_mind("learning", seed=3)
    for seed in (1, 2):
        run_life(mind, {}, seed)
    learner = value_learner(mind)
    assert learner.collections > 0
    assert mind.agent("bdi_eat").params.score_values == BDIParameters().score_values


def test_revalued_world_values_follow_the_payments_across_lives():
    mind = Mind(
        [standard_layer(level) for level in ("reflexive", "reactive", "deliberative")]
        + [Layer("learning", [ValueLearner(learning_rate=0.5)])],
        seed=4,
    )
    for seed in (1, 2, 3):
        run_life(mind, REVALUED, seed)
    learner = value_learner(mind)
    params = mind.agent("bdi_eat").params
    assert "ore" in learner.values and learner.values["ore"] > 4.0
    assert params.score_values["ore"] == learner.values["ore"]
    if "golden_ore" in learner.values:
        assert learner.values["golden_ore"] < 3.0
