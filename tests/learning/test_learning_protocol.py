import re
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

import smca.learning
from smca.learning import (
    Learner,
    MADQRLConfig,
    MADQRLLearner,
    StateQuantiser,
    TabularQConfig,
    TabularQLearner,
    make_learner,
)

TABULAR = {
    "kind": "qlearning",
    "n_actions": 3,
    "quantiser": {"low": [-100.0, -10.0], "high": [-40.0, 30.0], "bins": [6, 8]},
}
MADQRL = {
    "kind": "madqrl",
    "n_actions": 3,
    "window": 2,
    "grid_side": 4,
    "hidden_units": 8,
    "replay_capacity": 16,
    "batch_size": 4,
}


def run_episode(learner: Learner, slots: int = 12) -> float:
    """Code that knows only the protocol: the learning layer's view of a learner."""
    learner.begin_episode()
    rng = np.random.default_rng(0)
    obs, total = np.array([-70.0, 10.0]), 0.0
    for _ in range(slots):
        action = learner.act(obs)
        nxt = obs + rng.normal(0, 2, 2)
        reward = float(nxt[1]) - action
        learner.observe(obs, action, reward, nxt, done=False)
        total += reward
        obs = nxt
    assert 0 <= learner.greedy(obs) < learner.n_actions
    assert learner.q_values(obs).shape == (learner.n_actions,)
    assert learner.memory_bytes() == sum(learner.memory_breakdown().values()) > 0
    learner.learning_rate = learner.learning_rate / 2
    learner.epsilon = 0.1
    return total


@pytest.mark.parametrize(("config", "kind"), [(TABULAR, TabularQLearner), (MADQRL, MADQRLLearner)])
def test_make_learner_picks_by_kind_and_both_satisfy_the_protocol(tmp_path, config, kind):
    learner = make_learner(config)
    assert type(learner) is kind
    assert isinstance(learner, Learner)
    run_episode(learner)
    learner.save(tmp_path / "ckpt")
    assert isinstance(kind.load(tmp_path / "ckpt"), Learner)


def test_make_learner_takes_config_objects_too():
    config = TabularQConfig(n_actions=2, quantiser=StateQuantiser.discrete([3]))
    assert isinstance(make_learner(config), TabularQLearner)
    assert isinstance(make_learner(MADQRLConfig(**MADQRL)), MADQRLLearner)


def test_something_else_is_not_a_learner():
    assert not isinstance(object(), Learner)


def test_an_unknown_kind_is_a_clear_error():
    with pytest.raises(ValidationError, match="qlearning.*madqrl"):
        make_learner({**TABULAR, "kind": "sarsa"})
    with pytest.raises(ValidationError, match="kind"):
        make_learner({"n_actions": 3})


@pytest.mark.parametrize(
    ("config", "field"),
    [
        ({**TABULAR, "alpha": 2.0}, "alpha"),
        ({**TABULAR, "table": "hashed"}, "table"),
        ({**TABULAR, "epsilon": {"start": 3.0}}, "epsilon.start"),
        ({**MADQRL, "optimizer": "rmsprop"}, "optimizer"),
        ({**MADQRL, "learning_rat": 0.1}, "learning_rat"),
    ],
)
def test_a_bad_field_is_named(config, field):
    with pytest.raises(ValidationError) as info:
        make_learner(config)
    assert field in str(info.value)


def test_the_learning_package_imports_neither_testbed_nor_experiments():
    package = Path(smca.learning.__file__).parent
    pattern = re.compile(r"^\s*(from|import)\s+(fungus_world|smca_experiments|experiments)\b", re.M)
    for source in package.glob("*.py"):
        assert not pattern.search(source.read_text()), source.name
