"""The ladder pilots count what the controller and the affect norms do in a measured life."""

from __future__ import annotations

from smca_experiments.ladder_pilots import PILOTS, SEEDS, build_pilot_mind, pilot_one
from smca_experiments.specs import RunSpec, spawn_seeds

from smca.learning import ControllerLearner, ValueLearner
from smca.metacontrol import AffectNorms


def test_pilot_seeds_are_not_the_maps():
    assert not set(SEEDS) & set(spawn_seeds(0, 30))
    assert all(len(p["minds"]) >= 2 for p in PILOTS.values())


def test_the_value_learner_alone_sits_on_the_deliberative_mind():
    agents = build_pilot_mind("deliberative+values", seed=1).agents()
    assert any(isinstance(a, ValueLearner) for a in agents)
    assert not any(isinstance(a, ControllerLearner | AffectNorms) for a in agents)


def test_norm_thresholds_are_set_and_every_norm_decision_is_counted():
    mind = build_pilot_mind("metacontrol", seed=1, norms={"hunger_threshold": 0.5})
    assert next(a for a in mind.agents() if isinstance(a, AffectNorms)).hunger_threshold == 0.5
    config = {"mind": "metacontrol", "cycles": 60, "train_episodes": 1}
    result = pilot_one(RunSpec("pilot", config, SEEDS[0]))
    norms = result["norms"]
    fired = sum(v for k, v in norms.items() if k not in ("content", "agrees"))
    assert fired + norms.get("content", 0) == result["life_expectancy"]
    assert 0 <= norms.get("agrees", 0) <= fired
    assert sum(result["choices"].values()) >= 1
