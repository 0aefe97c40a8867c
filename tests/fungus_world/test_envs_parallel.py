"""The many-robot PettingZoo adapter of the classic world."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("gymnasium", reason="the RL adapters need the rl extra")
pettingzoo_test = pytest.importorskip("pettingzoo.test", reason="the RL adapters need the rl extra")

from fungus_world import WorldConfig  # noqa: E402
from fungus_world.envs import FungusWorldEnv, FungusWorldParallelEnv  # noqa: E402
from smca.core.action import Move  # noqa: E402

CONFIG = {"size": 10, "robots": 4}


def make(**kwargs):
    return FungusWorldParallelEnv(CONFIG, max_cycles=60, **kwargs)


def rollout(env, seed, steps=30):
    """Observations and rewards of seeded random actions, flattened in agent order."""
    rng = np.random.default_rng(3)
    obs, _ = env.reset(seed=seed)
    record = [np.concatenate([obs[a] for a in sorted(obs)])]
    rewards = []
    for _ in range(steps):
        if not env.agents:
            break
        actions = {agent: int(rng.integers(9)) for agent in env.agents}
        obs, reward, *_ = env.step(actions)
        record.append(np.concatenate([obs[a] for a in sorted(obs)]))
        rewards.append([reward[a] for a in sorted(reward)])
    return record, rewards


def test_parallel_api_test_passes():
    pettingzoo_test.parallel_api_test(make(), num_cycles=200)


def test_parallel_api_test_passes_with_deaths():
    env = FungusWorldParallelEnv({"size": 8, "robots": 3, "energy_start": 12.0})
    pettingzoo_test.parallel_api_test(env, num_cycles=50)


def test_parallel_seed_test_passes():
    pettingzoo_test.parallel_seed_test(make, num_cycles=100)


def test_same_seed_same_episode_other_seed_another():
    obs_a, rew_a = rollout(make(), seed=4)
    obs_b, rew_b = rollout(make(), seed=4)
    assert all(np.array_equal(a, b) for a, b in zip(obs_a, obs_b, strict=True))
    assert rew_a == rew_b
    obs_c, _ = rollout(make(), seed=5)
    assert not np.array_equal(obs_a[0], obs_c[0])


def test_agents_spaces_and_observations_match_the_single_env():
    env = make()
    assert env.possible_agents == ["robot_0", "robot_1", "robot_2", "robot_3"]
    single = FungusWorldEnv({"size": 10})
    for agent in env.possible_agents:
        assert env.action_space(agent) == single.action_space
        assert env.observation_space(agent) == single.observation_space
        assert env.observation_space(agent) is env.observation_space(agent)
    obs, infos = env.reset(seed=0)
    assert set(obs) == set(infos) == set(env.possible_agents)
    percepts = env.world.percepts()
    for i, agent in enumerate(env.possible_agents):
        parts = env.encoding.split(obs[agent])
        assert np.array_equal(parts.planes[:-1].argmax(axis=0), percepts[i].window)
        assert np.array_equal(parts.planes[-1].astype(bool), percepts[i].robots)


def test_dead_robots_leave_the_agents():
    env = FungusWorldParallelEnv(WorldConfig(energy_start=2.0), layout=["0..", "..1"])
    env.reset(seed=0)
    move, stay = int(Move.W), int(Move.STAY)
    obs, rewards, terms, truncs, infos = env.step({"robot_0": int(Move.E), "robot_1": move})
    assert terms == {"robot_0": True, "robot_1": True}  # both moved: 2 - 2 = 0
    assert env.agents == []
    assert set(obs) == {"robot_0", "robot_1"}
    assert infos["robot_0"]["metrics"]["alive"] == 0
    assert infos["robot_1"]["robot_metrics"]["robot"] == 1

    env.reset(seed=0)
    _, rewards, terms, truncs, infos = env.step({"robot_0": int(Move.E), "robot_1": stay})
    assert terms == {"robot_0": True, "robot_1": False} and not any(truncs.values())
    assert env.agents == ["robot_1"]
    assert rewards["robot_0"] < rewards["robot_1"]
    assert "metrics" in infos["robot_0"] and "metrics" not in infos["robot_1"]
    obs, *_ = env.step({"robot_0": move, "robot_1": stay})  # a gone agent's action is ignored
    assert set(obs) == {"robot_1"} and env.agents == []


def test_max_cycles_truncates_everyone_and_can_change_between_episodes():
    env = make()
    env.max_cycles = 5
    env.reset(seed=1)
    for step in range(1, 6):
        _, _, terms, truncs, infos = env.step({})  # everyone stays
        assert not any(terms.values())
        assert all(truncs.values()) == (step == 5)
    assert env.agents == []
    assert all(info["metrics"]["cycles"] == 5 for info in infos.values())
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})


def test_bad_actions_are_refused():
    env = make()
    env.reset(seed=0)
    with pytest.raises(KeyError, match="robot_9"):
        env.step({"robot_9": 0})
    with pytest.raises(ValueError, match="robot_0"):
        env.step({"robot_0": 9})


def test_renders_text_and_pixels():
    env = FungusWorldParallelEnv(layout=["0o.", ".#1"], render_mode="ansi")
    env.reset(seed=0)
    assert env.render().splitlines()[:2] == ["0o.", ".#1"]
    env = FungusWorldParallelEnv(layout=["0o.", ".#1"], render_mode="rgb_array", cell_pixels=3)
    env.reset(seed=0)
    assert env.render().shape == (6, 9, 3)
