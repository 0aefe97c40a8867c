"""Learners of one's own: registered by kind, built from learner and mind configs, saved
and loaded in mind checkpoints, checked by smca.testing.check_learner."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

sys.path.insert(0, str(Path(__file__).parent))

from user_bandit import BanditConfig, BanditController, FullBandit  # noqa: E402

from smca.checkpoint import load_minds, save_minds  # noqa: E402
from smca.core import Layer, Mind  # noqa: E402
from smca.learning import (
    CheckpointError,
    ControllerLearner,
    TabularQLearner,
    make_learner,
    register_learner,
)
from smca.learning.registry import learner_class, learner_kinds
from smca.mindconfig import mind_spec_from_mapping  # noqa: E402
from smca.minds import standard_layer  # noqa: E402
from smca.testing import check_learner  # noqa: E402


def test_a_registered_kind_builds_from_a_learner_config():
    learner = make_learner({"kind": "full_bandit", "n_actions": 4, "alpha": 0.5})
    assert type(learner) is FullBandit and learner.learning_rate == 0.5
    assert "full_bandit" in learner_kinds() and learner_class("full_bandit") is FullBandit


def test_a_bad_field_of_a_registered_kind_is_named():
    with pytest.raises(ValidationError, match="alhpa"):
        make_learner({"kind": "full_bandit", "n_actions": 4, "alhpa": 0.5})


def test_an_unknown_kind_lists_the_registered_ones_too():
    with pytest.raises(ValidationError, match="'qlearning', 'madqrl'.*'full_bandit'"):
        make_learner({"kind": "fullbandit", "n_actions": 4})


def test_a_kind_without_a_config_class_gets_the_fields_as_keywords():
    @register_learner("keyword_bandit")
    class KeywordBandit(FullBandit):
        def __init__(self, n_actions: int, seed: int = 0) -> None:
            super().__init__(BanditConfig(n_actions=n_actions, seed=seed))

    assert make_learner({"kind": "keyword_bandit", "n_actions": 3}).n_actions == 3
    with pytest.raises(ValueError, match="keyword_bandit.*colour"):
        make_learner({"kind": "keyword_bandit", "n_actions": 3, "colour": "red"})


def test_a_class_missing_protocol_methods_is_refused_by_name():
    class Half:
        def act(self, observation):
            return 0

    with pytest.raises(TypeError, match="Half cannot be learner kind 'half'.*greedy, observe"):
        register_learner("half")(Half)
    with pytest.raises(AssertionError, match="lacks greedy, observe, begin_episode"):
        check_learner(Half)
    with pytest.raises(TypeError, match="Half is not a Learner: it lacks greedy"):
        ControllerLearner(learner=Half())


def test_a_kind_is_not_taken_twice():
    with pytest.raises(ValueError, match="built in"):
        register_learner("qlearning")(FullBandit)

    class Other(FullBandit):
        pass

    with pytest.raises(ValueError, match="already"):
        register_learner("full_bandit")(Other)


def test_check_learner_runs_a_good_learner_and_catches_a_bad_one():
    check_learner(FullBandit)
    check_learner(make_learner({"kind": "full_bandit", "n_actions": 3}), np.zeros(3))

    class Forgetful(FullBandit):
        @classmethod
        def load(cls, path):
            return cls(BanditConfig(n_actions=3))

    learner = Forgetful(BanditConfig(n_actions=3))
    learner.values[:] = [1.0, 2.0, 3.0]
    with pytest.raises(AssertionError, match="after save and load differ"):
        check_learner(learner, np.zeros(3))


def bandit_mind(seed: int = 0) -> Mind:
    spec = mind_spec_from_mapping(
        {
            "base": "learning",
            "layers": {
                "learning": {
                    "agents": [
                        {
                            "type": "ControllerLearner",
                            "learner": {"kind": "full_bandit", "n_actions": 7},
                        }
                    ]
                }
            },
        }
    )
    return spec.build(seed=seed)


def test_a_mind_config_names_the_kind_and_the_checkpoint_round_trips(tmp_path):
    mind = bandit_mind()
    learner = mind.agent("q_learner").learner
    assert type(learner) is FullBandit
    learner.values[:] = np.arange(7.0)
    learner.steps = 11
    save_minds([mind], tmp_path / "bandit.smca")
    fresh = bandit_mind()
    load_minds([fresh], tmp_path / "bandit.smca")
    loaded = fresh.agent("q_learner").learner
    assert type(loaded) is FullBandit and loaded is not learner
    assert loaded.values.tolist() == list(range(7)) and loaded.steps == 11


def test_a_checkpoint_of_another_learner_class_is_refused(tmp_path):
    save_minds([bandit_mind()], tmp_path / "bandit.smca")
    tabular = Mind(
        [standard_layer(level) for level in ("reflexive", "reactive", "deliberative")]
        + [Layer("learning", [ControllerLearner()])]
    )
    assert type(tabular.agent("q_learner").learner) is TabularQLearner
    with pytest.raises(
        CheckpointError, match="learned with FullBandit, this mind uses TabularQLearner"
    ):
        load_minds([tabular], tmp_path / "bandit.smca")


def test_an_unregistered_learner_class_is_saved_but_refused_on_load_with_the_fix(tmp_path):
    class Unregistered(FullBandit):
        pass

    def mind() -> Mind:
        learner = Unregistered(BanditConfig(n_actions=7))
        layers = [standard_layer(level) for level in ("reflexive", "reactive", "deliberative")]
        return Mind([*layers, Layer("learning", [ControllerLearner(learner=learner)])])

    save_minds([mind()], tmp_path / "mine.smca")
    with pytest.raises(
        CheckpointError, match="unknown learner class 'Unregistered'.*register_learner"
    ):
        load_minds([mind()], tmp_path / "mine.smca")


def test_the_controller_subclass_from_the_user_module_is_a_learning_agent():
    assert issubclass(BanditController, ControllerLearner)
