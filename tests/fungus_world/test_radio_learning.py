"""One model of MADQRL's settings, filled by the presets, and one learner configuration
that the link and the field read."""

from fungus_world.field import FieldConfig
from fungus_world.link import LinkConfig
from fungus_world.link.config import LINK_PRESETS
from fungus_world.radio_learning import (
    PAPER_LEARNING,
    PAPER_MADQRL,
    RADIO_LEARNING,
    TUNED_LEARNING,
    MADQRLLearning,
    TableLearning,
)
from smca.learning import MADQRLConfig
from smca.learning.madqrl import MADQRLSettings


def test_one_settings_model_that_the_presets_fill():
    # the learner's config is the settings plus what one robot's learner alone knows
    assert issubclass(MADQRLConfig, MADQRLSettings) and issubclass(MADQRLLearning, MADQRLSettings)
    own = set(MADQRLConfig.model_fields) - set(MADQRLSettings.model_fields)
    assert own == {"kind", "n_actions", "epsilon", "seed"}
    assert set(MADQRLLearning.model_fields) - set(MADQRLSettings.model_fields) == {
        "transmitter",
        "receiver",
    }
    # the presets are tables of values over the model, naming only its fields
    assert set(PAPER_MADQRL) <= set(MADQRLLearning.model_fields)
    assert set(TUNED_LEARNING["madqrl"]) <= set(MADQRLLearning.model_fields)
    assert set(TUNED_LEARNING["qlearning"]) <= set(TableLearning.model_fields)
    assert RADIO_LEARNING.madqrl.model_dump(exclude_unset=True).keys() == PAPER_MADQRL.keys()
    tuned = LinkConfig.preset("tuned").learning.madqrl
    for key, value in TUNED_LEARNING["madqrl"].items():
        got = getattr(tuned, key)
        assert (got.model_dump() if hasattr(got, "model_dump") else got) == value
    assert LINK_PRESETS["tuned"]["learning"]["madqrl"] is TUNED_LEARNING["madqrl"]
    assert set(PAPER_LEARNING) <= set(type(RADIO_LEARNING).model_fields)
    assert set(PAPER_LEARNING["qlearning_compact"]) <= set(TableLearning.model_fields)


def test_the_link_and_the_field_read_one_learner_configuration():
    from fungus_world.field.mindconfig import FIELD_LEARNING_CHANGES
    from fungus_world.link.presets import deep_merge

    link, field = LinkConfig(), FieldConfig()
    assert link.learning == RADIO_LEARNING
    # the field reads it too, with its own changes laid over it in one named table
    assert field.minds.learning.model_dump() == deep_merge(
        RADIO_LEARNING.model_dump(), FIELD_LEARNING_CHANGES
    )
    a = link.learner_config("a", "madqrl", 0)
    b = link.learner_config("b", "madqrl", 0)
    fa = field.minds.learning.learner_config("madqrl", "transmitter", 50, 0)
    fb = field.minds.learning.learner_config("madqrl", "receiver", 9, 0)
    assert (a.gamma, a.learning_rate, a.reward_scale) == (fa.gamma, fa.learning_rate, 1.0)
    assert (b.gamma, b.reward_scale) == (fb.gamma, 20.0)
    assert fb.learning_rate == FIELD_LEARNING_CHANGES["madqrl"]["receiver"]["step"]
    assert a.replay_capacity is None and fb.replay_capacity is None  # E unbounded: the paper
    assert LinkConfig.preset("tuned").learner_config("a", "madqrl", 0).replay_capacity == 2000


def test_the_tuned_tables_reach_their_robots_and_the_tuned_preset_keeps_its_own():
    link = LinkConfig()
    a, b = (link.learner_config(r, "qlearning-compact", 0) for r in ("a", "b"))
    assert (a.alpha, a.gamma, b.alpha, b.gamma) == (0.1, 0.0, 0.1, 0.8)
    mu = link.learner_config("b", "qlearning", 0)
    assert (mu.alpha, mu.gamma) == (0.5, 0.5)  # the IIT-Lab values: no try did better
    tuned = LinkConfig.preset("tuned").learner_config("b", "qlearning-compact", 0)
    assert (tuned.alpha, tuned.gamma) == (0.2, 0.5)
