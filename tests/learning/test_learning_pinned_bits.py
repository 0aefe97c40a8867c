"""Short learner runs pinned bit for bit: a speed change must not change a single float.

Each digest is the SHA-256 of a short run's decisions, losses and final weights (or
table), recorded with the code as it was before the learners' per-call costs were cut.
The committed experiment records depend on these bits, so a digest that moves means a
change of results, not of speed. Digests are of float32/float64 bytes: they hold on the
machine and library versions the records were made with (one BLAS, one CPU family).
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
import torch

from fungus_world.link import SLOT_ARRAYS, LinkConfig, run_link, run_link_seeds
from smca.learning import (
    MADQRLConfig,
    MADQRLLearner,
    StateQuantiser,
    TabularQConfig,
    TabularQLearner,
)
from smca.learning.stacked import StackedMADQRL, StackedTabularQ


def _digest(*parts) -> str:
    h = hashlib.sha256()
    for part in parts:
        if isinstance(part, torch.Tensor):
            part = part.detach().numpy()
        array = np.ascontiguousarray(np.asarray(part))
        h.update(str(array.dtype).encode() + str(array.shape).encode())
        h.update(array.tobytes())
    return h.hexdigest()[:16]


def _observations(n: int, seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-100, -40, n), rng.uniform(-10, 30, n)])


MADQRL_CASES = {
    # the vs_sb3 benchmark's learner: huber, minibatches of 32, target synced every slot
    "matmul_huber_32": dict(
        loss="huber",
        batch_size=32,
        replay_capacity=200,
        target_sync_interval=1,
        learning_rate=0.01,
        network_compute="matmul",
    ),
    # the link's paper preset: single experiences, C = 4, unbounded E, plain SGD
    "numpy_paper": dict(
        batch_size=1,
        learning_starts=1,
        updates_per_slot=4,
        replay_capacity=None,
        momentum=0.0,
        learning_rate=0.001,
        gamma=0.9,
        network_compute="auto",
    ),
    "modules_mse_8": dict(batch_size=8, replay_capacity=100, network_compute="modules"),
    # the tuned preset's Adam with a lagging target
    "matmul_adam": dict(
        optimizer="adam",
        batch_size=8,
        target_sync_interval=5,
        replay_capacity=100,
        network_compute="matmul",
    ),
}

MADQRL_DIGESTS = {
    "matmul_huber_32": "6c554b96f65f48a6",
    "numpy_paper": "0b0d2d1af5397662",
    "modules_mse_8": "fc6df20c7542022f",
    "matmul_adam": "c2762cf35f47eea1",
}


def _madqrl_run(settings: dict, slots: int = 70) -> str:
    learner = MADQRLLearner(MADQRLConfig(n_actions=9, window=11, seed=5, **settings))
    obs = _observations(slots + 1)
    actions, losses = [], []
    for k in range(slots):
        action = learner.act(obs[k])
        loss = learner.observe(obs[k], action, float(obs[k + 1, 1] - 0.1 * action), obs[k + 1])
        actions.append(action)
        losses.append(np.nan if loss is None else loss)
    params = [p for p in learner.online.parameters()]
    return _digest(np.array(actions), np.array(losses), *params, learner.q_values(obs[0]))


@pytest.mark.parametrize("case", list(MADQRL_CASES))
def test_a_short_madqrl_run_keeps_its_bits(case):
    assert _madqrl_run(MADQRL_CASES[case]) == MADQRL_DIGESTS[case]


TABULAR_CASES = {
    "dense": dict(),
    "sparse": dict(table="sparse"),
    "window": dict(table="sparse", window=2),
}
TABULAR_DIGESTS = {
    "dense": "cc470217d7da4479",
    "sparse": "e8c1d55741a7bacb",
    "window": "475df422c1cf9b53",
}


def _tabular_run(settings: dict, steps: int = 3000) -> str:
    quantiser = StateQuantiser(low=[-100.0, -10.0], high=[-40.0, 30.0], bins=[31, 21])
    learner = TabularQLearner(TabularQConfig(n_actions=9, quantiser=quantiser, seed=3, **settings))
    obs = _observations(steps + 1)
    actions, errors = [], []
    for k in range(steps):
        action = learner.act(obs[k])
        errors.append(learner.observe(obs[k], action, float(obs[k + 1, 1]), obs[k + 1]))
        actions.append(action)
    return _digest(np.array(actions), np.array(errors), learner._q)


@pytest.mark.parametrize("case", list(TABULAR_CASES))
def test_a_short_tabular_run_keeps_its_bits(case):
    assert _tabular_run(TABULAR_CASES[case]) == TABULAR_DIGESTS[case]


STACKED_DIGESTS = {"madqrl": "72ea6376d1d79081", "tabular": "390e2e54f31cc181"}


def test_stacked_learners_keep_their_bits():
    obs = _observations(3 * 41).reshape(41, 3, 2)
    stack = StackedMADQRL(
        MADQRLConfig(n_actions=9, window=11, **MADQRL_CASES["numpy_paper"]), seeds=[1, 2, 3]
    )
    quantiser = StateQuantiser(low=[-100.0, -10.0], high=[-40.0, 30.0], bins=[31, 21])
    table = StackedTabularQ(TabularQConfig(n_actions=9, quantiser=quantiser), seeds=[1, 2, 3])
    record = {"madqrl": [], "tabular": []}
    for name, learner in (("madqrl", stack), ("tabular", table)):
        for k in range(40):
            actions = learner.act(obs[k])
            out = learner.observe(obs[k], actions, obs[k + 1, :, 1] - 0.1 * actions, obs[k + 1])
            record[name] += [actions, out]
    got = {
        "madqrl": _digest(*record["madqrl"], stack.weights.flat),
        "tabular": _digest(*record["tabular"], table.q_values(obs[0])),
    }
    assert got == STACKED_DIGESTS


LINK_DIGESTS = {"madqrl": "a0c25d27ba4dbc03", "qlearning": "27c7532daa4850e5"}


@pytest.mark.parametrize("arm", list(LINK_DIGESTS))
def test_a_short_link_run_keeps_its_bits(arm):
    config = LinkConfig(slots=15)
    result = run_link(config, arm, seed=4, iterations=2)
    probe = np.array([-70.0, 4.0])
    digest = _digest(
        *(getattr(result, name) for name in SLOT_ARRAYS),
        *(learner.q_values(probe) for learner in result.learners),
    )
    assert digest == LINK_DIGESTS[arm]
    batched = run_link_seeds(config, arm, [9, 4], 2)[1]
    assert _digest(*(getattr(batched, name) for name in SLOT_ARRAYS)) == _digest(
        *(getattr(result, name) for name in SLOT_ARRAYS)
    )
