"""What every RL adapter promises beyond the API checkers: ids that Gymnasium can make
without a prior import of ours, actions taken only as Discrete holds them, and a parallel
env with several robots by default."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("gymnasium", reason="the RL adapters need the rl extra")
pytest.importorskip("pettingzoo", reason="the RL adapters need the rl extra")

from fungus_world.envs import FungusWorldEnv, FungusWorldParallelEnv  # noqa: E402
from fungus_world.envs.parallel import DEFAULT_ROBOTS  # noqa: E402


def test_gymnasium_makes_the_classic_env_after_importing_only_gymnasium():
    code = (
        "import gymnasium\n"
        "env = gymnasium.make('fungus_world.envs:fungus_world/Classic-v0')\n"
        "obs, info = env.reset(seed=0)\n"
        "print(obs.shape, env.action_space)\n"
        "env = gymnasium.make('fungus_world/Classic-v0')\n"  # registered now
        "print(type(env.unwrapped).__name__)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[:2] == ["(541,) Discrete(9)", "FungusWorldEnv"]


@pytest.mark.parametrize("action", [1.7, "3", True, 3.0, np.float64(2.0), None, [1]])
def test_an_action_that_is_not_a_move_code_raises(action):
    env = FungusWorldEnv({"size": 8})
    env.reset(seed=0)
    with pytest.raises(TypeError, match="int in 0..8"):
        env.step(action)
    parallel = FungusWorldParallelEnv({"size": 8, "robots": 2})
    parallel.reset(seed=0)
    with pytest.raises(TypeError, match="robot_1's action must be an int in 0..8"):
        parallel.step({"robot_0": 0, "robot_1": action})


@pytest.mark.parametrize("action", [3, np.int64(3), np.array(3), np.uint8(3)])
def test_every_form_of_a_move_code_is_taken(action):
    env = FungusWorldEnv({"size": 8})
    env.reset(seed=0)
    env.step(action)
    parallel = FungusWorldParallelEnv({"size": 8})
    parallel.reset(seed=0)
    parallel.step({"robot_0": action})


def test_the_parallel_env_has_several_robots_by_default():
    assert DEFAULT_ROBOTS > 1
    assert len(FungusWorldParallelEnv().possible_agents) == DEFAULT_ROBOTS
    assert len(FungusWorldParallelEnv({"size": 10}).possible_agents) == DEFAULT_ROBOTS
    assert len(FungusWorldParallelEnv({"robots": 1}).possible_agents) == 1


def test_the_radio_link_env_refuses_a_float_action():
    from fungus_world.envs import RadioLinkEnv

    env = RadioLinkEnv(control="receiver")
    env.reset(seed=0)
    with pytest.raises(TypeError, match="int in 0..8"):
        env.step(1.7)
