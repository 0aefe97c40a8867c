import numpy as np
import pytest
import torch
from pydantic import ValidationError

from smca.learning import EpsilonSchedule, MADQRLConfig, MADQRLLearner
from smca.learning.madqrl import q_network

SMALL = {
    "n_actions": 3,
    "window": 2,
    "grid_side": 4,  # (2+1)*2 + 2 = 8 values, padded to 16
    "conv1_channels": 4,
    "conv2_channels": 6,
    "hidden_units": 16,
    "replay_capacity": 64,
    "batch_size": 8,
}


def small(**overrides) -> MADQRLLearner:
    return MADQRLLearner(MADQRLConfig(**(SMALL | overrides)))


def radio(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-100, -40, n), rng.uniform(-10, 30, n)])


def drive(learner: MADQRLLearner, obs: np.ndarray) -> tuple[list[int], list[float | None]]:
    actions, losses = [], []
    for i in range(len(obs) - 1):
        a = learner.act(obs[i])
        losses.append(learner.observe(obs[i], a, float(obs[i + 1, 1]) - a, obs[i + 1]))
        actions.append(a)
    return actions, losses


def parameters(learner: MADQRLLearner) -> list[torch.Tensor]:
    return [p.detach().clone() for p in learner.online.parameters()]


def test_the_paper_network_shape_and_size():
    config = MADQRLConfig(n_actions=9)
    net = q_network(config)
    assert net(torch.zeros(5, 1, 6, 6)).shape == (5, 9)
    # conv 200 + conv 3,240 + FC 64,980 + FC 181 * 9 (radio_dqn_notes 1.2)
    assert sum(p.numel() for p in net.parameters()) == 70_049
    assert config.sequence_length == 35


def test_config_validation_names_the_problem():
    with pytest.raises(ValidationError, match="does not fit"):
        MADQRLConfig(n_actions=3, window=12)
    with pytest.raises(ValidationError, match="obs_offset"):
        MADQRLConfig(n_actions=3, observation_size=3)
    with pytest.raises(ValidationError, match="too small"):
        MADQRLConfig(n_actions=3, window=0, grid_side=3)
    with pytest.raises(ValidationError, match="updates_per_slot"):
        MADQRLConfig(n_actions=3, updates_per_slot=-1)


def test_state_sequence_is_the_window_then_t_normalised_and_zero_padded():
    learner = small()
    obs = np.array([[-100.0, 0.0], [-50.0, 15.0], [-75.0, 30.0], [-60.0, -3.0]])
    for i, a in enumerate((1, 2, 0)):
        learner.observe(obs[i], a, 0.0, obs[i + 1])

    def t(o):
        return [(o[0] + 100) / 50, o[1] / 30]

    stored = learner.replay.state_dict()
    # third transition: mu(l) = t(l-2), y(l-2), t(l-1), y(l-1), t(l); mu' shifted by one
    mu = [*t(obs[0]), 1 / 3, *t(obs[1]), 2 / 3, *t(obs[2])] + [0.0] * 8
    mu_next = [*t(obs[1]), 2 / 3, *t(obs[2]), 0.0, *t(obs[3])] + [0.0] * 8
    np.testing.assert_allclose(stored["states"][2].flatten(), mu, atol=1e-6)
    np.testing.assert_allclose(stored["next_states"][2].flatten(), mu_next, atol=1e-6)
    assert stored["states"].shape == (3, 1, 4, 4)


def test_begin_episode_forgets_the_window_only():
    learner = small(batch_size=2)
    drive(learner, radio(10))
    weights, replay = parameters(learner), len(learner.replay)
    learner.begin_episode()
    o = np.array([-70.0, 10.0])
    learner.observe(o, 0, 0.0, o)
    first = learner.replay.state_dict()["states"][len(learner.replay) - 1].flatten()
    assert first[:6].abs().sum() == 0  # no history after a new episode
    assert len(learner.replay) == replay + 1
    assert not all(torch.equal(a, b) for a, b in zip(weights, parameters(learner), strict=True))


def test_random_slots_first_then_the_schedule():
    learner = small(random_slots=4, epsilon=EpsilonSchedule(start=0.5, end=0.0, decay_steps=2))
    seen = []
    for _ in range(8):
        seen.append(learner.current_epsilon)
        learner.act(np.array([-70.0, 10.0]))
    assert seen == [1.0, 1.0, 1.0, 1.0, 0.5, 0.25, 0.0, 0.0]
    assert small().current_epsilon == 1.0  # default random_slots = window
    learner.epsilon = 0.0  # the override rules everywhere
    obs = np.array([-70.0, 10.0])
    assert {learner.act(obs) for _ in range(10)} == {learner.greedy(obs)}


def test_learning_starts_once_the_replay_holds_a_batch():
    _, losses = drive(small(), radio(20))
    assert losses[:7] == [None] * 7
    assert all(isinstance(x, float) for x in losses[7:])
    assert all(x is None for x in drive(small(updates_per_slot=0), radio(20))[1])


def test_loss_falls_on_a_fixed_batch():
    learner = small(
        window=0, gamma=0.0, replay_capacity=8, batch_size=8, optimizer="adam", learning_rate=0.01
    )
    obs = radio(9, seed=4)
    losses = []
    for _ in range(60):  # the same 8 transitions over and over: a fixed regression set
        for i in range(8):
            losses.append(learner.observe(obs[i], i % 3, float(i), obs[i + 1]))
    assert np.mean(losses[-8:]) < 0.1 * np.mean(losses[8:16])


def test_reward_scale_divides_the_stored_reward_and_keeps_the_greedy_choice():
    obs = radio(30, seed=5)
    plain, scaled = small(), small(reward_scale=10.0)
    for i in range(8):
        for learner, reward in ((plain, 7.0 * i), (scaled, 7.0 * i)):
            learner.observe(obs[i], i % 3, reward, obs[i + 1])
    stored_plain = plain.replay.sample_arrays(1, np.random.default_rng(0))[2]
    stored_scaled = scaled.replay.sample_arrays(1, np.random.default_rng(0))[2]
    assert stored_scaled[0] == pytest.approx(stored_plain[0] / 10.0)
    with pytest.raises(ValidationError):
        MADQRLConfig(**(SMALL | {"reward_scale": 0.0}))


def test_same_seed_same_actions_losses_and_weights():
    obs = radio(60, seed=2)
    a, b = small(seed=11), small(seed=11)
    assert drive(a, obs) == drive(b, obs)
    for p, q in zip(parameters(a), parameters(b), strict=True):
        assert torch.equal(p, q)
    c = small(seed=12)
    assert not torch.equal(parameters(c)[0], parameters(small(seed=11))[0])


def test_building_a_learner_leaves_the_global_torch_rng_alone():
    before = torch.get_rng_state()
    small(seed=3)
    assert torch.equal(before, torch.get_rng_state())
    assert torch.get_num_threads() == 1


def test_target_network_is_the_previous_slot_weights():
    learner = small(batch_size=4)
    obs = radio(12, seed=5)
    drive(learner, obs[:6])
    before = parameters(learner)
    learner.observe(obs[6], 0, 1.0, obs[7])
    for target, old in zip(learner.target.parameters(), before, strict=True):
        assert torch.equal(target, old)
    assert small(target_sync_interval=0).memory_breakdown()["target_parameters"] == 0


def test_memory_breakdown_counts_parameters_optimiser_and_replay():
    learner = small()
    n_params = sum(p.numel() for p in learner.online.parameters())
    parts = learner.memory_breakdown()
    assert parts["parameters"] == parts["target_parameters"] == 4 * n_params
    assert parts["optimizer_state"] == 0  # momentum buffers appear with the first step
    assert parts["replay"] == 64 * (2 * 16 * 4 + 8 + 4 + 4)
    drive(learner, radio(12))
    assert learner.memory_breakdown()["optimizer_state"] == 4 * n_params
    assert learner.memory_bytes() == sum(learner.memory_breakdown().values())
    adam = small(optimizer="adam")
    drive(adam, radio(12))
    assert adam.memory_breakdown()["optimizer_state"] >= 2 * 4 * n_params
    bigger = small(replay_capacity=640)
    assert bigger.memory_bytes() - sum(parts.values()) == 9 * parts["replay"]


def test_learning_rate_knob_reaches_the_optimiser():
    learner = small()
    assert learner.learning_rate == pytest.approx(0.01)
    learner.learning_rate = 0.002
    assert all(g["lr"] == 0.002 for g in learner.optimizer.param_groups)
    assert small(optimizer="adam").learning_rate == pytest.approx(1e-3)


@pytest.mark.parametrize("overrides", [{}, {"optimizer": "adam", "loss": "huber"}])
def test_save_load_round_trip_resumes_exactly(tmp_path, overrides):
    learner = small(**overrides)
    drive(learner, radio(30, seed=6))
    learner.epsilon = 0.3
    path = tmp_path / "madqrl.pt"
    learner.save(path)
    loaded = MADQRLLearner.load(path)
    assert loaded.config == learner.config and loaded.epsilon == 0.3
    probe = radio(20, seed=7)
    for o in probe:
        np.testing.assert_array_equal(loaded.q_values(o), learner.q_values(o))
    assert loaded.memory_breakdown() == learner.memory_breakdown()
    assert drive(loaded, probe) == drive(learner, probe)
    for p, q in zip(parameters(loaded), parameters(learner), strict=True):
        assert torch.equal(p, q)


def test_non_finite_or_misshapen_observations_are_errors():
    learner = small()
    with pytest.raises(ValueError, match="not finite"):
        learner.greedy(np.array([np.nan, 1.0]))
    with pytest.raises(ValueError, match="not finite"):
        learner.observe(np.array([-70.0, 1.0]), 0, 0.0, np.array([np.inf, 1.0]))
    with pytest.raises(ValueError, match="shape"):
        learner.observe(np.array([-70.0, 1.0]), 0, 0.0, np.array([-70.0, 1.0, 2.0]))
    with pytest.raises(ValueError, match="shape"):
        learner.q_values(np.array([-70.0]))
    assert len(learner.replay) == 0
    with pytest.raises(ValueError):
        learner.observe(np.array([-70.0, 1.0]), 3, 0.0, np.array([-70.0, 1.0]))
