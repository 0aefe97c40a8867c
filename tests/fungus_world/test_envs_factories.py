"""PettingZoo's factories of the classic world: ``env()`` (AEC, through PettingZoo's own
``parallel_to_aec``) and ``parallel_env()``, each through PettingZoo's API tests."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("gymnasium", reason="the RL adapters need the rl extra")
pettingzoo_test = pytest.importorskip("pettingzoo.test", reason="the RL adapters need the rl extra")

import fungus_world.envs as envs  # noqa: E402

SMALL = {"config": {"size": 10, "robots": 3}, "max_cycles": 60}


def test_the_aec_env_passes_the_api_test():
    pettingzoo_test.api_test(envs.env(**SMALL), num_cycles=200)


def test_the_parallel_env_passes_the_parallel_api_test():
    pettingzoo_test.parallel_api_test(envs.parallel_env(**SMALL), num_cycles=200)


def test_both_pass_the_seed_test():
    pettingzoo_test.seed_test(lambda **kw: envs.env(**SMALL, **kw), num_cycles=50)
    pettingzoo_test.parallel_seed_test(lambda **kw: envs.parallel_env(**SMALL, **kw))


def test_max_cycles_is_honoured_by_both_factories():
    pettingzoo_test.max_cycles_test(envs)


def test_the_aec_env_renders_each_mode_it_declares():
    def make(render_mode=None):  # the test asks for "human" first, which we do not offer
        return envs.env(**SMALL, render_mode=None if render_mode == "human" else render_mode)

    pettingzoo_test.render_test(make)


def test_the_aec_env_steps_the_world_once_every_robot_has_chosen():
    aec = envs.env(**SMALL)
    aec.reset(seed=4)
    world = aec.unwrapped.world  # the parallel env under the conversion
    assert aec.agent_selection == "robot_0" and world.cycle == 0
    for robot in range(3):
        assert aec.agent_selection == f"robot_{robot}"
        observation, *_ = aec.last()
        assert observation.shape == aec.observation_space(aec.agent_selection).shape
        aec.step(0)  # stay
        assert world.cycle == (1 if robot == 2 else 0)


def test_the_parallel_factory_is_the_parallel_env():
    parallel = envs.parallel_env(**SMALL)
    assert isinstance(parallel, envs.FungusWorldParallelEnv)
    observations, _ = parallel.reset(seed=1)
    assert sorted(observations) == ["robot_0", "robot_1", "robot_2"]
    assert all(np.isfinite(o).all() for o in observations.values())
