"""LearnerHub: learners driven from inside many calls, served as stacks, equal their own."""

import copy

import numpy as np
import pytest
import torch

from smca.learning import (
    MADQRLConfig,
    MADQRLLearner,
    StateQuantiser,
    TabularQConfig,
    TabularQLearner,
)
from smca.learning.protocol import Learner
from smca.learning.stacked.hub import HubLearner, LearnerHub

SMALL = {
    "window": 2,
    "grid_side": 4,
    "conv1_channels": 4,
    "conv2_channels": 6,
    "hidden_units": 16,
    "optimizer": "sgd",
    "momentum": 0.0,
    "loss": "mse",
    "batch_size": 1,
    "updates_per_slot": 3,
    "learning_starts": 1,
    "network_compute": "numpy",
    "epsilon": {"start": 0.9, "end": 0.05, "decay_steps": 20},
}


def learners(n_actions=(5, 7), seeds=(0, 1, 2)):
    return [
        MADQRLLearner(MADQRLConfig(**SMALL, n_actions=a, gamma=0.5, seed=s))
        for a in n_actions
        for s in seeds
    ]


def readings(rng, n):
    return np.column_stack([rng.uniform(-100, -40, n), rng.uniform(-10, 30, n)])


def slot_call(learner, obs, nxt, active, out):
    """What an agent does with its learner in a cycle: close the last choice, choose."""

    def call():
        if not active:
            return -1
        learner.observe(obs, out["last"], float(nxt[1] - out["last"]), nxt)
        out["last"] = learner.act(nxt)
        return out["last"]

    return call


def test_hub_learners_equal_their_own_learners_slot_by_slot():
    singles = learners()
    hub = LearnerHub(copy.deepcopy(singles), groups=[j % 2 for j in range(len(singles))])
    assert len(hub.stacks) == 4 and all(isinstance(x, HubLearner) for x in hub.stand_ins)
    assert all(isinstance(x, Learner) for x in hub.stand_ins)
    rng = np.random.default_rng(3)
    n = len(singles)
    mine = [{"last": 0} for _ in range(n)]
    theirs = [{"last": 0} for _ in range(n)]
    obs = readings(rng, n)
    for slot in range(40):
        if slot == 20:
            for a, b in zip(hub.stand_ins, singles, strict=True):
                a.begin_episode()
                b.begin_episode()
        nxt = readings(rng, n)
        active = rng.random(n) < 0.7
        got = hub.run(
            [slot_call(x, obs[j], nxt[j], active[j], mine[j]) for j, x in enumerate(hub.stand_ins)]
        )
        want = [slot_call(x, obs[j], nxt[j], active[j], theirs[j])() for j, x in enumerate(singles)]
        assert got == want, f"slot {slot}"
        obs = nxt
    assert hub.rounds > 0
    for x, single in zip(hub.read_out(), singles, strict=True):
        for p, q in zip(x.online_params, single.online_params, strict=True):
            assert torch.equal(p, q)
        assert x.steps == single.steps
        assert x.memory_breakdown() == single.memory_breakdown()
        assert x.rng.bit_generator.state == single.rng.bit_generator.state


def test_a_learner_outside_the_hub_serves_itself_and_others_stand_for_themselves():
    q = StateQuantiser(low=[-100.0, -10.0], high=[-40.0, 30.0], bins=[6, 4])
    table = TabularQLearner(TabularQConfig(n_actions=3, quantiser=q))
    single = learners(n_actions=(5,), seeds=(4,))[0]
    hub = LearnerHub([table, copy.deepcopy(single)])
    assert hub.stand_ins[0] is table
    x = hub.stand_ins[1]
    obs = np.array([-70.0, 5.0])
    assert x.act(obs) == single.act(obs)
    assert x.observe(obs, 1, 0.5, obs) == single.observe(obs, 1, 0.5, obs)
    np.testing.assert_array_equal(x.q_values(obs), single.q_values(obs))
    x.learning_rate = 0.01
    single.learning_rate = 0.01
    assert x.observe(obs, 2, 0.5, obs) == single.observe(obs, 2, 0.5, obs)
    assert x.read_out().learning_rate == 0.01 and x.finite()


def test_a_bad_request_raises_in_the_call_that_made_it():
    hub = LearnerHub(learners(seeds=(0, 1)))
    obs = np.array([-70.0, 5.0])
    seen = []

    def bad():
        try:
            hub.stand_ins[0].observe(obs, 99, 0.0, obs)
        except ValueError as error:
            seen.append(str(error))
        hub.stand_ins[0].observe(obs, 0, 0.0, np.array([np.nan, 0.0]))

    def good():
        return hub.stand_ins[1].observe(obs, 0, 0.0, obs)

    with pytest.raises(ValueError, match="is not finite"):
        hub.run([good, bad])
    assert seen == ["action 99 outside 0..4"]
    assert hub.stacks[0].replay.size.tolist() == [0, 0]  # the waiting one was not served
    assert hub.run([lambda: 7]) == [7]  # the hub is usable again
