"""The radio-link Gymnasium adapter: same channel as the link scenario, one robot's choice."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium", reason="the RL adapters need the rl extra")
pytest.importorskip("pettingzoo", reason="the RL adapters need the rl extra")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from fungus_world.envs import RadioLinkEnv  # noqa: E402
from fungus_world.link import LinkConfig, run_link  # noqa: E402

SHORT = LinkConfig(slots=20)


def rollout(env, seed, action_seed=1):
    actions = np.random.default_rng(action_seed).integers(0, env.action_space.n, env.config.slots)
    obs, _ = env.reset(seed=seed)
    seen, rewards = [obs], []
    for action in actions:
        obs, reward, *_ = env.step(action)
        seen.append(obs)
        rewards.append(reward)
    return np.stack(seen), np.array(rewards)


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"control": "transmitter", "other": "random", "window": 11},
        {"render_mode": "ansi"},
    ],
)
def test_check_env_passes(kwargs):
    env = gym.make("fungus_world/RadioLink-v0", config={"slots": 20}, **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


def test_spaces_follow_the_control():
    receiver = RadioLinkEnv(SHORT)
    assert receiver.action_space == gym.spaces.Discrete(SHORT.moves + 1)
    assert receiver.observation_space.shape == (2,)
    transmitter = RadioLinkEnv(SHORT, control="transmitter", window=11)
    assert transmitter.action_space == gym.spaces.Discrete(SHORT.power_levels + 1)
    assert transmitter.observation_space.shape == (35,)  # MADQRL's mu(l) with W = 11


@pytest.mark.parametrize("control", ["receiver", "transmitter"])
def test_slots_equal_the_link_scenarios(control):
    """Replaying a random run of ``run_link`` through the env gives the same slots."""
    result = run_link(SHORT, seed=3, iterations=2, policy="random")
    levels = result.power_level.astype(int).ravel().tolist()
    moves = result.move.astype(int).ravel().tolist()
    mine, theirs = (moves, levels) if control == "receiver" else (levels, moves)
    other = iter(theirs)
    env = RadioLinkEnv(SHORT, control=control, other=lambda t: next(other))
    env.reset(options={"link_seed": 3})
    chosen = iter(mine)
    for it in range(2):
        if it:
            env.reset()
        rewards, infos = [], []
        for _ in range(SHORT.slots):
            _, reward, terminated, truncated, info = env.step(next(chosen))
            rewards.append(reward)
            infos.append(info)
            assert not terminated
        assert truncated
        utility = result.utility_b if control == "receiver" else result.utility_a
        assert np.array_equal(rewards, utility[it])
        for name in ("sinr_db", "rssi_dbm", "delivered_bits", "transmit_energy_j", "distance_m"):
            assert np.array_equal([i[name] for i in infos], getattr(result, name)[it]), name
        expected = result.iteration(it)
        for name, value in info["summary"].items():
            assert value == pytest.approx(expected[name], rel=1e-12), name


def test_rewards_are_the_controlled_robots_utility():
    cfg = LinkConfig(slots=20, transmitter_utility="sinr")
    env = RadioLinkEnv(cfg, control="transmitter", reward_scale=0.5)  # B stays
    env.reset(seed=0)
    _, reward, _, _, info = env.step(4)
    assert info["power_level"] == 4 and info["move"] == 0 and not info["moved"]
    assert reward == pytest.approx(0.5 * (info["sinr_db"] - cfg.power_cost_db * 4))
    env = RadioLinkEnv(cfg, control="receiver")  # A at full power
    env.reset(seed=0)
    _, reward, _, _, info = env.step(1)
    assert info["power_level"] == cfg.power_levels
    assert reward == pytest.approx(info["sinr_db"] - cfg.move_cost_db * info["moved"])


def test_observation_is_the_normalised_state_sequence():
    env = RadioLinkEnv(SHORT, window=2)
    obs0, info0 = env.reset(seed=2)
    t0 = [(info0["rssi_dbm"] + 100) / 50, info0["sinr_db"] / 30]
    assert obs0.shape == (8,) and np.allclose(obs0, [0, 0, 0, 0, 0, 0, *t0])
    obs1, _, _, _, info1 = env.step(3)
    t1 = [(info1["rssi_dbm"] + 100) / 50, info1["sinr_db"] / 30]
    assert np.allclose(obs1, [0, 0, 0, *t0, 3 / 9, *t1])
    obs2, *_ = env.step(0)
    assert np.allclose(obs2[:6], [*t0, 3 / 9, *t1, 0.0])
    assert obs2.dtype == np.float32 and obs2 in env.observation_space


def test_same_seed_same_episode_other_seed_another():
    obs_a, rew_a = rollout(RadioLinkEnv(SHORT, other="random"), seed=8)
    obs_b, rew_b = rollout(RadioLinkEnv(SHORT, other="random"), seed=8)
    assert np.array_equal(obs_a, obs_b) and np.array_equal(rew_a, rew_b)
    obs_c, rew_c = rollout(RadioLinkEnv(SHORT, other="random"), seed=9)
    assert not np.array_equal(rew_a, rew_c)


def test_unseeded_reset_keeps_the_map_seeded_reset_draws_one():
    env = RadioLinkEnv(SHORT)
    _, first = env.reset(seed=0)
    _, again = env.reset()
    assert again["link_seed"] == first["link_seed"]
    _, other = env.reset(seed=1)
    assert other["link_seed"] != first["link_seed"]
    _, chosen = env.reset(options={"link_seed": 42})
    assert chosen["link_seed"] == 42


def test_episode_ends_after_the_slots():
    env = RadioLinkEnv(SHORT, render_mode="ansi")
    env.reset(seed=0)
    assert env.render().startswith("slot 0/20")
    for slot in range(1, SHORT.slots + 1):
        _, _, terminated, truncated, info = env.step(0)
        assert not terminated and truncated == (slot == SHORT.slots)
    assert info["summary"]["slots"] == SHORT.slots
    assert env.render().startswith("slot 20/20")
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="control"):
        RadioLinkEnv(SHORT, control="both")
    with pytest.raises(ValueError, match="other"):
        RadioLinkEnv(SHORT, other="greedy")
    with pytest.raises(ValueError, match="other_action"):
        RadioLinkEnv(SHORT, other_action=SHORT.power_levels + 1)
    with pytest.raises(ValueError, match="window"):
        RadioLinkEnv(SHORT, window=-1)
    env = RadioLinkEnv(SHORT)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="0..8"):
        env.step(9)
    env = RadioLinkEnv(SHORT, other=lambda t: 99)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="other robot"):
        env.step(0)
