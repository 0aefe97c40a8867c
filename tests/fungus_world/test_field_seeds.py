"""run_field_seeds: each seed of a batch is the run run_field gives it, but for its seconds."""

import numpy as np
import pytest
import torch
from smca_experiments.paper_config import PAPER_FIELD

from fungus_world.field import FIELD_ARMS, FieldConfig, run_field, run_field_seeds
from smca.core import AgentError
from smca.learning.radio_agents import ReceiverMobilityLearner

CONFIG = FieldConfig.preset("paper", PAPER_FIELD)


def numbers(result) -> dict:
    summary = result.summary()
    del summary["wall_time_s"]
    return {
        "summary": summary,
        "iterations": result.iteration_summaries(),
        "learners": result.learners,
        "decisions": result.decisions.tolist(),
        "memory": result.memory_bytes.tolist(),
    }


def assert_each_seed_alone(arm, seeds, iterations, slots):
    torch.set_num_threads(1)
    batch = run_field_seeds(CONFIG, arm, seeds, iterations, slots)
    assert [r.seed for r in batch] == list(seeds)
    for seed, result in zip(seeds, batch, strict=True):
        alone = run_field(CONFIG, arm, seed=seed, iterations=iterations, slots=slots)
        assert numbers(result) == numbers(alone), f"seed {seed}"
    return batch


def test_madqrl_seeds_batched_equal_their_runs_alone():
    """Three seeds over two iterations: the learners persist across iterations and every
    robot's learners of every seed were served as stacks."""
    batch = assert_each_seed_alone("madqrl", [3, 11, 12], iterations=2, slots=12)
    assert all(r.summary()["learner_choices"] > 0 for r in batch)
    assert all(x["finite"] for r in batch for x in r.learners)


@pytest.mark.parametrize("arm", [a for a in FIELD_ARMS if a != "madqrl"])
def test_every_other_arm_batched_equals_its_runs_alone(arm):
    assert_each_seed_alone(arm, [3, 11], iterations=1, slots=6)


def test_a_batch_of_one_seed():
    assert_each_seed_alone("madqrl", [5], iterations=1, slots=8)


def test_a_batch_is_deterministic():
    first = run_field_seeds(CONFIG, "madqrl", [1, 2], 1, 8)
    again = run_field_seeds(CONFIG, "madqrl", [1, 2], 1, 8)
    assert [numbers(r) for r in first] == [numbers(r) for r in again]


def test_a_misbehaving_agent_stops_the_batch_naming_its_robot(monkeypatch):
    """A mobility agent that hands its learner a NaN on robot 5 at cycle 4: the batch
    stops with the AgentError run_field gives for that seed, plus the seed."""
    original = ReceiverMobilityLearner.observation

    def observation(self, percept, state):
        values = original(self, percept, state)
        if percept.extras.get("robot") == 5 and percept.cycle >= 4:
            return np.array([np.nan, 0.0])
        return values

    monkeypatch.setattr(ReceiverMobilityLearner, "observation", observation)
    with pytest.raises(AgentError) as alone:
        run_field(CONFIG, "madqrl", seed=7, iterations=1, slots=10)
    with pytest.raises(AgentError) as batch:
        run_field_seeds(CONFIG, "madqrl", [7, 8], 1, 10)
    assert batch.value.robot == 5 and "mobility" in batch.value.agent
    assert str(batch.value) == str(alone.value)
    assert "is not finite" in str(batch.value)
    assert "in field seed 7" in batch.value.__notes__


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="at least one seed"):
        run_field_seeds(CONFIG, "madqrl", [], 1)
    with pytest.raises(ValueError, match="iterations must be >= 1"):
        run_field_seeds(CONFIG, "madqrl", [1], 0)
    with pytest.raises(ValueError, match="unknown arm"):
        run_field_seeds(CONFIG, "nope", [1], 1)
