"""StackedTabularQ: each seed of a stack equals its own TabularQLearner, slot by slot."""

import numpy as np
import pytest

from smca.learning import EpsilonSchedule, StateQuantiser, TabularQConfig, TabularQLearner
from smca.learning.stacked import StackedTabularQ

QUANTISER = StateQuantiser(low=[-100.0, -10.0], high=[-40.0, 30.0], bins=[30, 20])
COMPACT = {"n_actions": 11, "quantiser": QUANTISER, "alpha": 0.5, "gamma": 0.5}
MU = COMPACT | {"table": "sparse", "window": 3, "n_actions": 4}  # few actions: many ties
SCHEDULE = EpsilonSchedule(start=0.9, end=0.05, decay_steps=150)
SEEDS = [0, 3, 17, 99]


def configs(settings, seeds=SEEDS):
    return [TabularQConfig(**settings, epsilon=SCHEDULE, seed=s) for s in seeds]


def drive(stack, singles, slots, *, seed=0, active_share=None, float32=False, episode=None):
    rng = np.random.default_rng(seed)
    n = len(singles)
    obs = np.round(np.column_stack([rng.uniform(-105, -35, n), rng.uniform(-15, 35, n)]))
    for slot in range(slots):
        if episode and slot % episode == 0:
            stack.begin_episode()
            for learner in singles:
                learner.begin_episode()
        active = None if active_share is None else rng.random(n) < active_share
        mask = np.ones(n, bool) if active is None else active
        actions = stack.act(obs, active)
        expected = [learner.act(obs[i]) if mask[i] else -1 for i, learner in enumerate(singles)]
        assert actions.tolist() == expected, f"slot {slot}"
        nxt = np.round(np.column_stack([rng.uniform(-105, -35, n), rng.uniform(-15, 35, n)]))
        rewards = nxt[:, 1] - 0.7 * np.maximum(actions, 0)
        if float32:
            rewards = rewards.astype(np.float32)
        dones = rng.random(n) < 0.05
        td = stack.observe(obs, np.maximum(actions, 0), rewards, nxt, dones, active)
        single = [
            learner.observe(
                obs[i],
                int(actions[i]),
                rewards[i] if float32 else float(rewards[i]),
                nxt[i],
                bool(dones[i]),
            )
            if mask[i]
            else np.nan
            for i, learner in enumerate(singles)
        ]
        np.testing.assert_array_equal(td, np.array(single, dtype=np.float64))
        obs = nxt


def assert_same_tables(stack, singles):
    for i, learner in enumerate(singles):
        out = stack.learner(i)
        np.testing.assert_array_equal(out._q, learner._q)
        assert out._row_of == learner._row_of
        assert stack.memory_breakdown(i) == learner.memory_breakdown()
        assert out._rng.bit_generator.state == learner._rng.bit_generator.state


@pytest.mark.parametrize("settings", [COMPACT, MU], ids=["compact", "mu"])
@pytest.mark.parametrize("float32", [False, True], ids=["double", "float32-rewards"])
def test_each_seed_is_its_own_table_bit_for_bit(settings, float32):
    cs = configs(settings)
    singles = [TabularQLearner(c) for c in cs]
    stack = StackedTabularQ(cs)
    drive(stack, singles, 400, float32=float32, episode=100)
    assert_same_tables(stack, singles)


def test_sparse_tables_grow_as_their_own():
    cs = configs(COMPACT | {"table": "sparse"})
    singles = [TabularQLearner(c) for c in cs]
    stack = StackedTabularQ(cs)
    drive(stack, singles, 300)
    assert_same_tables(stack, singles)
    assert all(stack.visited_states(i) == s.visited_states for i, s in enumerate(singles))


def test_seeds_that_act_on_different_slots_stay_their_own():
    cs = configs(MU | {"dtype": "float64"})
    singles = [TabularQLearner(c) for c in cs]
    stack = StackedTabularQ(cs)
    drive(stack, singles, 300, active_share=0.5)
    assert_same_tables(stack, singles)


def test_seeds_read_out_stack_again_and_continue():
    cs = configs(MU)
    singles = [TabularQLearner(c) for c in cs]
    first = StackedTabularQ(cs)
    drive(first, singles, 150)
    again = StackedTabularQ.from_learners([first.learner(i) for i in range(len(cs))])
    drive(again, singles, 150, seed=4)
    assert_same_tables(again, singles)


def test_a_stack_of_one_seed_and_bad_input():
    stack = StackedTabularQ(TabularQConfig(**COMPACT), seeds=[5])
    single = TabularQLearner(TabularQConfig(**COMPACT, seed=5))
    drive(stack, [single], 100)
    assert_same_tables(stack, [single])
    with pytest.raises(ValueError, match="shape"):
        stack.act(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="NaN"):
        stack.act(np.array([[np.nan, 1.0]]))
    with pytest.raises(ValueError, match="action 11 of seed index 0"):
        stack.observe(np.zeros((1, 2)), np.array([11]), np.zeros(1), np.zeros((1, 2)))
    with pytest.raises(ValueError, match="more than its seed"):
        StackedTabularQ([TabularQConfig(**COMPACT), TabularQConfig(**COMPACT | {"alpha": 0.1})])


def test_tables_never_import_torch():
    import subprocess
    import sys

    code = (
        "import sys, numpy as np\n"
        "from smca.learning.stacked import StackedTabularQ\n"
        "from smca.learning import TabularQConfig, StateQuantiser\n"
        "q = StateQuantiser(low=[0.0], high=[1.0], bins=[4])\n"
        "s = StackedTabularQ(TabularQConfig(n_actions=2, quantiser=q), seeds=[0, 1])\n"
        "s.observe(np.zeros((2, 1)), s.act(np.zeros((2, 1))), np.ones(2), np.ones((2, 1)))\n"
        "print('torch' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=1800)
    assert out.stdout.strip() == "False", out.stderr
