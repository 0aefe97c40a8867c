"""The experience memory E: unbounded as Algorithm 1 (within the memory limit), a ring
otherwise, and an unbounded learner equal to one whose ring never fills."""

import numpy as np
import pytest

from smca.learning import CheckpointError, EpsilonSchedule, MADQRLConfig, MADQRLLearner
from smca.learning.madqrl import check_run_memory
from smca.learning.replay import FIRST_ALLOCATION, ReplayMemory
from smca.limits import use_limits

SMALL = {
    "n_actions": 3,
    "window": 2,
    "grid_side": 3,
    "conv1_kernel": 2,
    "conv2_kernel": 2,
    "hidden_units": 8,
    "batch_size": 1,
    "momentum": 0.0,
    "learning_starts": 1,
    "epsilon": EpsilonSchedule(start=0.5, end=0.1, decay_steps=50),
}


def _fill(memory: ReplayMemory, n: int) -> None:
    state = np.zeros(memory.state_shape, np.float32)
    for i in range(n):
        state[...] = i
        memory.add(state, i % 3, float(i), state)


def test_an_unbounded_memory_keeps_every_transition():
    memory = ReplayMemory(None, (1, 2, 2))
    _fill(memory, FIRST_ALLOCATION + 5)  # past the first allocation: it grew
    assert len(memory) == memory.added == FIRST_ALLOCATION + 5
    assert memory.nbytes == len(memory) * memory.transition_bytes  # what E holds
    states, actions, rewards, _, _ = memory.sample_arrays(4000, np.random.default_rng(0))
    assert rewards.min() == 0.0 and rewards.max() == FIRST_ALLOCATION + 4  # oldest kept
    ring = ReplayMemory(10, (1, 2, 2))
    _fill(ring, 25)
    assert len(ring) == 10 and ring.nbytes == 10 * ring.transition_bytes
    assert ring.sample_arrays(200, np.random.default_rng(0))[2].min() == 15.0  # oldest gone


def test_an_unbounded_memory_refuses_to_outgrow_the_limit():
    memory = ReplayMemory(None, (1, 6, 6))
    with use_limits(max_learner_bytes=FIRST_ALLOCATION * memory.transition_bytes + 100):
        _fill(memory, FIRST_ALLOCATION)
        with pytest.raises(MemoryError, match="max_learner_bytes"):
            _fill(memory, 1)
    config = MADQRLConfig(**SMALL, replay_capacity=None)
    with use_limits(max_learner_bytes=10**6), pytest.raises(ValueError, match="bound E"):
        check_run_memory(config, 10**5)  # refused before the run, in one line
    check_run_memory(config, 100)


def test_unbounded_e_learns_as_a_ring_that_never_fills():
    a = MADQRLLearner(MADQRLConfig(**SMALL, replay_capacity=None, seed=4))
    b = MADQRLLearner(MADQRLConfig(**SMALL, replay_capacity=5000, seed=4))
    rng = np.random.default_rng(1)
    obs = rng.normal(size=2)
    for _ in range(300):
        nxt = rng.normal(size=2)
        action = a.act(obs)
        assert b.act(obs) == action
        assert a.observe(obs, action, float(nxt[0]), nxt) == b.observe(
            obs, action, float(nxt[0]), nxt
        )
        obs = nxt
    assert a.memory_breakdown()["replay"] == 300 * a.replay.transition_bytes
    assert b.memory_breakdown()["replay"] == 5000 * b.replay.transition_bytes


def test_an_unbounded_memory_survives_a_checkpoint(tmp_path):
    learner = MADQRLLearner(MADQRLConfig(**SMALL, replay_capacity=None, seed=2))
    obs = np.zeros(2)
    for i in range(40):
        learner.observe(obs, learner.act(obs), float(i), obs + 0.1)
    learner.save(tmp_path / "m.pt")
    back = MADQRLLearner.load(tmp_path / "m.pt")
    assert len(back.replay) == 40 and back.replay.capacity is None
    state = back.replay.state_dict()
    state["next"] = 3  # an unbounded memory always writes next after its last transition
    with pytest.raises(ValueError, match="unbounded replay"):
        back.replay.load_state_dict(state)
    assert issubclass(CheckpointError, ValueError)


def test_an_unbounded_memory_read_back_is_bounded_by_the_limit(tmp_path):
    learner = MADQRLLearner(MADQRLConfig(**SMALL, replay_capacity=None, seed=2))
    for i in range(1000):
        learner.replay.add(np.zeros((1, 3, 3), np.float32), i % 3, float(i), np.zeros((1, 3, 3)))
    learner.save(tmp_path / "m.pt")
    network = 16 * learner.config.parameter_count  # weights, target, optimiser state
    limit = network + 10 * learner.replay.transition_bytes
    assert limit // learner.replay.transition_bytes < 1000
    with use_limits(max_learner_bytes=limit):
        with pytest.raises(CheckpointError, match="holds 1000 rows"):
            MADQRLLearner.load(tmp_path / "m.pt")  # refused before a value is read
    assert len(MADQRLLearner.load(tmp_path / "m.pt").replay) == 1000
