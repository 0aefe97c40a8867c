"""The single-robot Gymnasium adapter of the classic world."""

from __future__ import annotations

import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium", reason="the RL adapters need the rl extra")
pytest.importorskip("pettingzoo", reason="the RL adapters need the rl extra")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from fungus_world import FungusWorld, WorldConfig  # noqa: E402
from fungus_world.envs import ClassicReward, FungusWorldEnv, WindowObservation  # noqa: E402
from fungus_world.errors import ConfigError  # noqa: E402
from smca.core.action import Move  # noqa: E402

SMALL = {"size": 10}
ROOT = Path(__file__).resolve().parents[2]


def rollout(env, seed, steps=40, action_seed=7):
    """(observations, rewards, terminated, truncated) of ``steps`` seeded random actions."""
    actions = np.random.default_rng(action_seed).integers(0, 9, steps)
    obs, _ = env.reset(seed=seed)
    seen, rewards, ends = [obs], [], []
    for action in actions:
        obs, reward, terminated, truncated, _ = env.step(action)
        seen.append(obs)
        rewards.append(reward)
        ends.append((terminated, truncated))
        if terminated or truncated:
            break
    return np.stack(seen), np.array(rewards), ends


def test_check_env_passes_unwrapped():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # no spec: alternative modes untested
        check_env(FungusWorldEnv(SMALL))


@pytest.mark.parametrize("render_mode", [None, "ansi", "rgb_array"])
def test_check_env_passes_through_make(render_mode):
    env = gym.make("fungus_world/Classic-v0", render_mode=render_mode)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # every render mode checked, nothing to warn about
        check_env(env.unwrapped)
    env.close()


def test_make_passes_keyword_arguments():
    env = gym.make("fungus_world/Classic-v0", config={"size": 8}, max_cycles=20)
    obs, info = env.reset(seed=0)
    assert info["cycle"] == 0 and obs.shape == env.observation_space.shape
    for step in range(1, 21):
        obs, _, terminated, truncated, info = env.step(int(Move.STAY))
        assert not terminated
        assert truncated == (step == 20)
    assert info["metrics"]["cycles"] == 20
    assert info["metrics"]["alive"] == 1


def test_spaces_and_layout():
    env = FungusWorldEnv(SMALL)
    side = 2 * env.world.config.radius + 1
    n_codes = len(env.world.table.names)
    assert env.action_space == gym.spaces.Discrete(9)
    assert env.observation_space.shape == ((n_codes + 1) * side * side + 2,)
    assert env.observation_space.dtype == np.float32
    obs, _ = env.reset(seed=3)
    parts = env.encoding.split(obs)
    assert parts.planes.shape == (n_codes + 1, side, side)
    kinds = parts.planes[:-1]
    assert np.all(kinds.sum(axis=0) == 1)  # one-hot: one kind per cell
    assert parts.energy_fraction == pytest.approx(50 / 100)
    assert parts.diseased is False
    # The planes are the world's own window.
    percept = env.world.percepts()[0]
    assert np.array_equal(kinds.argmax(axis=0), percept.window)
    assert np.array_equal(parts.planes[-1].astype(bool), percept.robots)


def test_radius_follows_config():
    env = FungusWorldEnv({"size": 10, "radius": 2})
    n_codes = len(env.world.table.names)
    assert env.observation_space.shape == ((n_codes + 1) * 25 + 2,)


def test_reward_of_collecting_ore():
    env = FungusWorldEnv(layout=["0o.", "..."])
    env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(int(Move.E))
    assert info["entered"] == "ore" and info["moved"]
    assert reward == pytest.approx(1.0 + 0.1 * -2.0)  # ore, minus a walking cycle
    assert not terminated and not truncated


def test_reward_weights_are_parameters():
    weights = {"score_weight": 2.0, "energy_weight": 0.0, "survival_bonus": 0.5}
    env = FungusWorldEnv(layout=["0o."], reward=weights)
    env.reset(seed=0)
    _, reward, *_ = env.step(int(Move.E))
    assert reward == pytest.approx(2.5)
    with pytest.raises(ConfigError, match="death_pain"):
        FungusWorldEnv(SMALL, reward={"death_pain": 1})


def test_death_terminates_with_penalty_and_metrics():
    env = FungusWorldEnv(WorldConfig(energy_start=2.0), layout=["0.."])
    env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(int(Move.E))
    assert terminated and not truncated
    assert reward == pytest.approx(0.1 * -2.0 - ClassicReward().death_penalty)
    assert info["metrics"]["alive"] == 0 and info["metrics"]["life_expectancy_mean"] == 1
    assert obs in env.observation_space
    assert env.encoding.split(obs).energy_fraction == 0.0
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)


def test_same_seed_same_episode_other_seed_another():
    env_a, env_b = FungusWorldEnv(SMALL), FungusWorldEnv(SMALL)
    obs_a, rew_a, end_a = rollout(env_a, seed=11)
    obs_b, rew_b, end_b = rollout(env_b, seed=11)
    assert np.array_equal(obs_a, obs_b) and np.array_equal(rew_a, rew_b) and end_a == end_b
    obs_c, _, _ = rollout(env_b, seed=12)
    assert not np.array_equal(obs_a[0], obs_c[0])


def test_unseeded_reset_continues_the_seeded_generator():
    env_a, env_b = FungusWorldEnv(SMALL), FungusWorldEnv(SMALL)
    first_a, _ = env_a.reset(seed=5)
    first_b, _ = env_b.reset(seed=5)
    second_a, _ = env_a.reset()
    second_b, _ = env_b.reset()
    assert np.array_equal(second_a, second_b)
    assert not np.array_equal(first_a, second_a)


def test_render_modes():
    env = FungusWorldEnv(layout=["0o.", ".#f"], render_mode="ansi")
    env.reset(seed=0)
    assert env.render().splitlines()[:2] == ["0o.", ".#f"]
    env = FungusWorldEnv(layout=["0o.", ".#f"], render_mode="rgb_array", cell_pixels=4)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (8, 12, 3) and frame.dtype == np.uint8
    assert FungusWorldEnv(SMALL).render() is None
    with pytest.raises(ValueError, match="render_mode"):
        FungusWorldEnv(SMALL, render_mode="human")


def test_rejects_worlds_it_cannot_drive():
    with pytest.raises(ValueError, match="FungusWorldParallelEnv"):
        FungusWorldEnv({"size": 10, "robots": 2})
    with pytest.raises(ValueError, match="respawn_dead"):
        FungusWorldEnv({"size": 10, "respawn_dead": True})
    with pytest.raises(ConfigError, match="size"):
        FungusWorldEnv({"size": 0})
    env = FungusWorldEnv(SMALL)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="0..8"):
        env.step(9)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_dead_robot_windows_match_the_worlds_windows(seed):
    """The window cut for a dead robot (from the unpadded grid) equals the world's own."""
    world = FungusWorld(WorldConfig.scaled(12, 6), seed=seed)
    encoding = WindowObservation.for_world(world)
    border = world.table.border
    for batch in world.window_batches():
        for j, robot in enumerate(batch.robots.tolist()):
            cells, others = encoding._window_at(
                world.grid, world.occupancy, world.positions[robot], border
            )
            assert np.array_equal(cells, batch.cells[j])
            assert np.array_equal(others, batch.others[j])


def test_classic_world_never_imports_the_rl_packages():
    code = (
        "import sys, fungus_world, fungus_world.classic, fungus_world.hosting\n"
        "bad = [m for m in ('gymnasium', 'pettingzoo') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_missing_extra_names_the_install_command():
    code = (
        "import sys\n"
        "sys.modules['gymnasium'] = None\n"
        "try:\n"
        "    import fungus_world.envs\n"
        "except ImportError as exc:\n"
        "    print(exc)\n"
        "else:\n"
        "    raise SystemExit('imported without gymnasium')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert "pip install smca[rl]" in done.stdout
