"""Stable-Baselines3 DQN trains on the classic adapter as it is (no wrappers of ours)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("gymnasium", reason="the RL adapters need the rl extra")
pytest.importorskip("pettingzoo", reason="the RL adapters need the rl extra")
sb3 = pytest.importorskip("stable_baselines3", reason="stable-baselines3 is not installed")
torch = pytest.importorskip("torch")

from stable_baselines3.common.env_checker import check_env as sb3_check_env  # noqa: E402

from fungus_world.envs import FungusWorldEnv  # noqa: E402


@pytest.fixture(autouse=True)
def one_thread():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def test_sb3_checker_accepts_the_env():
    sb3_check_env(FungusWorldEnv({"size": 10}), warn=True)


def test_dqn_trains_and_predicts_valid_moves():
    env = FungusWorldEnv({"size": 10}, max_cycles=100)
    model = sb3.DQN(
        "MlpPolicy",
        env,
        learning_starts=50,
        buffer_size=500,
        batch_size=16,
        train_freq=4,
        policy_kwargs={"net_arch": [32]},
        device="cpu",
        seed=0,
    )
    model.learn(total_timesteps=300)
    assert model.num_timesteps == 300
    assert model.replay_buffer.size() == 300
    obs, _ = env.reset(seed=0)
    for _ in range(5):
        action, _ = model.predict(obs, deterministic=True)
        assert env.action_space.contains(int(action))
        obs, _, terminated, truncated, _ = env.step(action)
        assert not (terminated or truncated)
    batch = np.stack([env.observation_space.sample() for _ in range(4)])
    actions, _ = model.predict(batch, deterministic=True)
    assert actions.shape == (4,) and np.all((actions >= 0) & (actions < 9))


@pytest.mark.parametrize("control", ["receiver", "transmitter"])
def test_dqn_trains_on_the_radio_link(control):
    from fungus_world.envs import RadioLinkEnv

    env = RadioLinkEnv({"slots": 50}, control=control, window=11)
    sb3_check_env(env, warn=True)
    model = sb3.DQN(
        "MlpPolicy",
        env,
        learning_starts=50,
        buffer_size=500,
        batch_size=16,
        policy_kwargs={"net_arch": [32]},
        device="cpu",
        seed=0,
    )
    model.learn(total_timesteps=200)
    assert model.num_timesteps == 200
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(int(action))
