"""The link's robots are SMCA minds from the factory the field's robots come from, and
the learner driving them is a config value."""

import numpy as np
import pytest

import fungus_world.field.minds as field_minds
import fungus_world.radio_minds as radio_minds
from fungus_world.link import LinkConfig, LinkScenario, run_link
from smca.core import Mind
from smca.learning import MADQRLLearner, TabularQLearner
from smca.learning.radio_agents import ReceiverMobilityLearner, TransmitPowerLearner
from smca.learning.uniform import UniformChoice
from smca.reflexive.guard import StrictGuard


@pytest.mark.parametrize(
    ("arm", "learner_class"),
    [
        ("madqrl", MADQRLLearner),
        ("qlearning", TabularQLearner),
        ("qlearning-compact", TabularQLearner),
        ("random", UniformChoice),
    ],
)
def test_a_and_b_are_minds_whose_learner_is_the_arm(arm, learner_class):
    scenario = LinkScenario(LinkConfig.preset("paper", {"slots": 5}), arm, seed=1)
    a, b = scenario.mind_a, scenario.mind_b
    assert isinstance(a, Mind) and isinstance(b, Mind)
    assert a.levels == b.levels == ["reflexive", "learning"]
    assert isinstance(a.guard, StrictGuard) and isinstance(b.guard, StrictGuard)
    (power,), (mover,) = a.layer("learning").agents, b.layer("learning").agents
    assert isinstance(power, TransmitPowerLearner) and isinstance(mover, ReceiverMobilityLearner)
    assert type(power.learner) is learner_class and type(mover.learner) is learner_class
    scenario.run_iteration()
    assert power.learner.steps == mover.learner.steps == 5  # one decision a slot each


def test_full_power_minds_have_no_learning_layer():
    scenario = LinkScenario(LinkConfig.preset("paper", {"slots": 4}), "full-power", seed=1)
    assert scenario.mind_a.levels == ["reflexive"] and scenario.learner_a is None
    result = run_link(LinkConfig.preset("paper", {"slots": 4}), "full-power", seed=1)
    assert np.all(result.power_level == 50) and np.all(result.move == 0)


def test_the_learner_swaps_by_config_in_the_link_and_in_the_field():
    assert field_minds.radio_mind is radio_minds.radio_mind  # one factory for both
    config = LinkConfig.preset("paper", {"slots": 3, "learner_b": {"madqrl": {"hidden_units": 7}}})
    b = LinkScenario(config, "madqrl", seed=0).mind_b.layer("learning").agents[0]
    assert b.learner.config.hidden_units == 7
    mind = field_minds.field_mind("learning", "qlearning-compact", seed=0)
    assert all(type(a.learner) is TabularQLearner for a in mind.layer("learning").agents)


def test_b_s_guard_refuses_a_move_off_its_plot():
    cfg = LinkConfig.preset("paper", {"slots": 60, "roam_radius_m": 10.0})
    result = run_link(cfg, "random", seed=2, iterations=1)
    # within 10 m of its start B can make at most one move away and must come back
    home = result.distance_m[0, 0]
    assert np.all(np.abs(result.distance_m[0] - home) <= 20.0 + 1e-9)
    assert (result.move[0] != 0).sum() < 60  # some moves were refused: B stayed
