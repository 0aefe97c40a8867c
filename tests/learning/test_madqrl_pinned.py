"""MADQRL's numpy updates pinned to the bits they gave before their per-call overhead was
cut: the weights after 150 slots and every loss, for the single-experience SGD of the
field's learners (no clipping or decay: SingleExperienceStep), for the paper's defaults
at batch 1 and for minibatches with huber loss, weight decay, clipping and a target
network (the general step)."""

import hashlib

import numpy as np
import pytest
import torch

from smca.learning.madqrl import MADQRLConfig, MADQRLLearner

SINGLE = {"batch_size": 1, "learning_starts": 1, "grad_clip_norm": None, "weight_decay": 0.0}
CASES = {
    "field": (  # the field's learners: the single-experience step, target network
        {**SINGLE, "gamma": 0.6, "learning_rate": 0.003, "updates_per_slot": 4},
        "b5f615fd767e60b9",
    ),
    "one_pass": (  # the single-experience step with mu and mu' in one pass
        {**SINGLE, "gamma": 0.6, "learning_rate": 0.003, "updates_per_slot": 1},
        "cc67e8013db1dc27",
    ),
    "no_target": (
        {
            **SINGLE,
            "gamma": 0.6,
            "learning_rate": 0.003,
            "updates_per_slot": 2,
            "target_sync_interval": 0,
        },
        "bf095cf57ba75945",
    ),
    "paper": (
        {
            "batch_size": 1,
            "learning_starts": 1,
            "gamma": 0.6,
            "learning_rate": 0.003,
            "updates_per_slot": 4,
        },
        "1e21b49930bcdf02",
    ),
    "batched": (
        {
            "batch_size": 8,
            "learning_starts": 8,
            "gamma": 0.9,
            "learning_rate": 0.01,
            "updates_per_slot": 2,
            "loss": "huber",
            "grad_clip_norm": 0.5,
            "weight_decay": 1e-3,
        },
        "82e1d7d84b45fb4d",
    ),
    "target": (
        {
            "batch_size": 4,
            "learning_starts": 4,
            "gamma": 0.9,
            "learning_rate": 0.01,
            "updates_per_slot": 2,
            "target_sync_interval": 3,
        },
        "6175388efc476028",
    ),
}


def learner_fingerprint(overrides: dict, slots: int = 150) -> str:
    config = MADQRLConfig(n_actions=7, seed=5, network_compute="numpy", momentum=0.0, **overrides)
    learner = MADQRLLearner(config)
    rng = np.random.default_rng(2)
    obs = np.array([-70.0, 10.0])
    losses = []
    for _ in range(slots):
        action = learner.act(obs)
        following = obs + rng.normal(0.0, 3.0, size=2)
        losses.append(learner.observe(obs, action, float(rng.normal()), following))
        obs = following
    digest = hashlib.sha256()
    for p in learner.online_params:
        digest.update(p.detach().numpy().tobytes())
    digest.update(repr(losses).encode())
    return digest.hexdigest()[:16]


@pytest.mark.parametrize("case", sorted(CASES))
def test_numpy_updates_keep_their_bits(case):
    torch.set_num_threads(1)
    overrides, pin = CASES[case]
    assert learner_fingerprint(overrides) == pin


@pytest.mark.parametrize("case", ["paper", "field"])
def test_the_pins_see_another_step_size(case):
    overrides, pin = CASES[case]
    assert learner_fingerprint({**overrides, "learning_rate": 0.0030001}) != pin


def test_the_field_step_runs_the_single_experience_path():
    overrides, _ = CASES["field"]
    config = MADQRLConfig(n_actions=7, seed=5, network_compute="numpy", momentum=0.0, **overrides)
    assert MADQRLLearner(config).backend._single is not None
    paper, _ = CASES["paper"]
    config = MADQRLConfig(n_actions=7, seed=5, network_compute="numpy", momentum=0.0, **paper)
    assert MADQRLLearner(config).backend._single is None  # clipping: the general step
