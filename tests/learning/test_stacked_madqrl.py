"""StackedMADQRL: each seed of a stack equals its own MADQRLLearner, slot by slot."""

import numpy as np
import pytest
import torch

from smca.learning import EpsilonSchedule, MADQRLConfig, MADQRLLearner
from smca.learning.stacked import StackedMADQRL

FAST_EPSILON = EpsilonSchedule(start=0.9, end=0.05, decay_steps=40)

PAPER = {  # the link's paper preset, receiver B (fungus_world.link.presets)
    "n_actions": 9,
    "optimizer": "sgd",
    "learning_rate": 0.001,
    "momentum": 0.0,
    "weight_decay": 0.0,
    "loss": "mse",
    "batch_size": 1,
    "updates_per_slot": 4,
    "learning_starts": 1,
    "grad_clip_norm": None,
    "gamma": 0.9,
    "reward_scale": 20.0,
    "network_compute": "numpy",
    "epsilon": FAST_EPSILON,
}
TUNED = {  # the link's tuned preset, transmitter A
    "n_actions": 11,
    "optimizer": "adam",
    "learning_rate": 1e-3,
    "momentum": 0.9,
    "weight_decay": 5e-7,
    "loss": "huber",
    "batch_size": 32,
    "updates_per_slot": 1,
    "learning_starts": 32,
    "grad_clip_norm": 10.0,
    "gamma": 0.3,
    "network_compute": "matmul",
    "epsilon": FAST_EPSILON,
}
SMALL_NET = {
    "n_actions": 5,
    "window": 2,
    "grid_side": 4,
    "conv1_channels": 4,
    "conv2_channels": 6,
    "hidden_units": 16,
    "replay_capacity": 40,
    "epsilon": FAST_EPSILON,
}
SEEDS = [0, 5, 123]


def configs(settings: dict, seeds=SEEDS) -> list[MADQRLConfig]:
    return [MADQRLConfig(**settings, seed=s) for s in seeds]


def readings(rng: np.random.Generator, n: int) -> np.ndarray:
    return np.column_stack([rng.uniform(-100, -40, n), rng.uniform(-10, 30, n)])


def drive(stack, singles, slots, *, seed=0, active_share=None, reward_gain=None, episode=None):
    """Step both sides with the same observations; assert equal actions every slot.
    Returns the losses (stack, singles) of the last slot."""
    rng = np.random.default_rng(seed)
    n = len(singles)
    gain = np.ones(n) if reward_gain is None else np.asarray(reward_gain)
    obs = readings(rng, n)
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
        nxt = readings(rng, n)
        rewards = gain * (nxt[:, 1] - 0.3 * np.maximum(actions, 0))
        losses = stack.observe(obs, np.maximum(actions, 0), rewards, nxt, active=active)
        single = [
            learner.observe(obs[i], int(actions[i]), float(rewards[i]), nxt[i]) if mask[i] else None
            for i, learner in enumerate(singles)
        ]
        obs = nxt
    return losses, single


def assert_same_weights(stack, singles, exact=True, atol=0.0):
    for i, learner in enumerate(singles):
        for mine, theirs in zip(stack.online.row(i), learner.online_params, strict=True):
            if exact:
                assert torch.equal(mine, theirs.detach()), f"seed index {i}"
            else:
                torch.testing.assert_close(mine, theirs.detach(), rtol=0, atol=atol)


@pytest.mark.parametrize("settings", [PAPER, TUNED], ids=["paper", "tuned"])
def test_each_seed_is_its_own_learner_bit_for_bit(settings):
    cs = configs(settings)
    singles = [MADQRLLearner(c) for c in cs]
    stack = StackedMADQRL(cs)
    losses, single = drive(stack, singles, 90, episode=40)
    assert_same_weights(stack, singles)
    np.testing.assert_array_equal(losses, [np.nan if v is None else v for v in single])
    for i, learner in enumerate(singles):
        assert stack.memory_breakdown(i) == learner.memory_breakdown()
        assert stack.learner(i).rng.bit_generator.state == learner.rng.bit_generator.state


@pytest.mark.parametrize(
    "variant",
    [
        {
            "network_compute": "numpy",
            "momentum": 0.0,
            "batch_size": 4,
            "grad_clip_norm": 0.5,
            "weight_decay": 1e-3,
        },
        {"network_compute": "matmul", "optimizer": "sgd", "momentum": 0.9, "batch_size": 1},
        {"network_compute": "matmul", "target_sync_interval": 3, "updates_per_slot": 2},
        {"network_compute": "numpy", "momentum": 0.0, "target_sync_interval": 0, "loss": "huber"},
        {"network_compute": "matmul", "optimizer": "adam", "target_sync_interval": 0},
    ],
    ids=["numpy-clip-decay", "matmul-momentum", "sync-3", "numpy-no-target", "adam-no-target"],
)
def test_every_branch_of_the_update_matches(variant):
    cs = configs(SMALL_NET | {"batch_size": 8, "learning_starts": 1} | variant, [1, 2, 3, 4, 5])
    singles = [MADQRLLearner(c) for c in cs]
    stack = StackedMADQRL(cs)
    drive(stack, singles, 70)
    assert_same_weights(stack, singles)


def test_modules_compute_agrees_to_float_rounding():
    """The nn modules round differently from the products: decisions stay equal over a
    short run and the weights within a small tolerance (not bit for bit)."""
    cs = configs(SMALL_NET | {"network_compute": "modules", "batch_size": 8})
    singles = [MADQRLLearner(c) for c in cs]
    stack = StackedMADQRL(cs)
    drive(stack, singles, 50)
    assert_same_weights(stack, singles, exact=False, atol=1e-4)


def test_a_numpy_config_in_torch_agrees_to_float_rounding():
    """The path a GPU takes for the paper preset (torch products, plain SGD), here on
    the CPU: MKL's sums round otherwise than OpenBLAS's, so weights agree to rounding."""
    settings = SMALL_NET | {"network_compute": "numpy", "momentum": 0.0, "weight_decay": 1e-3}
    cs = configs(settings | {"batch_size": 4, "learning_starts": 1})
    singles = [MADQRLLearner(c) for c in cs]
    stack = StackedMADQRL(cs, backend="torch")
    drive(stack, singles, 40)
    assert_same_weights(stack, singles, exact=False, atol=1e-5)


def test_seeds_that_act_on_different_slots_stay_their_own():
    cs = configs(TUNED | {"batch_size": 4, "learning_starts": 4})
    singles = [MADQRLLearner(c) for c in cs]
    stack = StackedMADQRL(cs)
    drive(stack, singles, 60, active_share=0.6)
    assert_same_weights(stack, singles)
    assert list(stack.steps) == [learner.steps for learner in singles]


def test_blocks_of_seeds_give_the_same_run():
    cs = configs(PAPER, [0, 1, 2, 3, 4])
    singles = [MADQRLLearner(c) for c in cs]
    stack = StackedMADQRL(cs, chunk=2)
    drive(stack, singles, 30)
    assert_same_weights(stack, singles)


def test_a_stack_past_one_numpy_block_steps_in_equal_blocks():
    from smca.learning.stacked.madqrl import NUMPY_BLOCK

    seeds = list(range(NUMPY_BLOCK + 2))
    cs = configs(PAPER | SMALL_NET, seeds)
    singles = [MADQRLLearner(c) for c in cs]
    stack = StackedMADQRL(cs)
    assert stack.backend == "numpy" and stack._block() == -(-len(seeds) // 2)
    drive(stack, singles, 12)
    assert_same_weights(stack, singles)


def test_a_diverging_seed_diverges_as_its_own_learner():
    settings = PAPER | {"learning_rate": 0.5, "reward_scale": 1.0}
    cs = configs(settings, [0, 1])
    singles = [MADQRLLearner(c) for c in cs]
    stack = StackedMADQRL(cs)
    with np.errstate(all="ignore"):
        drive(stack, singles, 40, reward_gain=[1e6, 1e-3])
    assert [learner.finite() for learner in singles] == [False, True]
    assert stack.finite().tolist() == [False, True]
    for i, learner in enumerate(singles):  # the single learner's own step: NaNs where its are
        for mine, theirs in zip(stack.online.row(i), learner.online_params, strict=True):
            np.testing.assert_array_equal(mine.numpy(), theirs.detach().numpy())


def test_a_seed_read_out_continues_as_its_own_learner(tmp_path):
    cs = configs(TUNED | {"batch_size": 4, "learning_starts": 4}, [7, 8])
    singles = [MADQRLLearner(c) for c in cs]
    stack = StackedMADQRL(cs)
    drive(stack, singles, 30)
    out = stack.learner(1)
    assert out.memory_breakdown() == singles[1].memory_breakdown()
    out.save(tmp_path / "out.pt")
    singles[1].save(tmp_path / "single.pt")
    mine = torch.load(tmp_path / "out.pt", weights_only=True)
    theirs = torch.load(tmp_path / "single.pt", weights_only=True)
    assert mine.keys() == theirs.keys()
    assert mine["runtime"] == theirs["runtime"] and mine["config"] == theirs["config"]
    for key in ("online", "target", "optimizer", "replay", "history"):
        torch.testing.assert_close(mine[key], theirs[key], rtol=0, atol=0)
    loaded = MADQRLLearner.load(tmp_path / "out.pt")
    again = StackedMADQRL.from_learners([loaded, MADQRLLearner.load(tmp_path / "single.pt")])
    twins = [MADQRLLearner.load(tmp_path / "single.pt") for _ in range(2)]
    drive(again, twins, 25, seed=3)
    assert_same_weights(again, twins)


def test_a_stack_of_one_seed():
    cs = configs(PAPER, [42])
    singles = [MADQRLLearner(cs[0])]
    stack = StackedMADQRL(cs[0], seeds=[42])
    drive(stack, singles, 25)
    assert_same_weights(stack, singles)


def test_bad_input_is_named():
    stack = StackedMADQRL(MADQRLConfig(**SMALL_NET), seeds=[0, 1])
    with pytest.raises(ValueError, match="shape"):
        stack.act(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="seed index 1 is not finite"):
        stack.act(np.array([[-60.0, 5.0], [np.nan, 5.0]]))
    obs = np.array([[-60.0, 5.0], [-70.0, 3.0]])
    with pytest.raises(ValueError, match="action 9 of seed index 0"):
        stack.observe(obs, np.array([9, 0]), np.zeros(2), obs)
    with pytest.raises(ValueError, match="more than its seed"):
        StackedMADQRL([MADQRLConfig(**SMALL_NET), MADQRLConfig(**SMALL_NET | {"gamma": 0.1})])
    with pytest.raises(ValueError, match="learning_rate"):
        stack.learning_rate = -1.0
    with pytest.raises(ValueError, match="use 'cpu'|no CUDA|cpu' or 'cuda"):
        StackedMADQRL(MADQRLConfig(**SMALL_NET), seeds=[0], device="cuda")
    with pytest.raises(ValueError, match="cpu' or 'cuda"):
        StackedMADQRL(MADQRLConfig(**SMALL_NET), seeds=[0], device="meta")


def test_a_cpu_stack_leaves_cuda_alone():
    StackedMADQRL(MADQRLConfig(**SMALL_NET), seeds=[0, 1]).act(np.zeros((2, 2)) - 60.0)
    assert not torch.cuda.is_initialized()


def test_unbounded_memories_grow_as_their_own(monkeypatch):
    """E unbounded (the paper's Algorithm 1): each seed's rows grow and double as its own
    memory's would, and the runs stay bit for bit (a small first allocation makes the
    memories grow twice within a short run)."""
    from smca.learning import replay
    from smca.learning.stacked import replay as stacked_replay

    monkeypatch.setattr(replay, "FIRST_ALLOCATION", 8)
    monkeypatch.setattr(stacked_replay, "FIRST_ALLOCATION", 8)
    settings = SMALL_NET | {"replay_capacity": None, "batch_size": 4, "learning_starts": 1}
    cs = configs(settings)
    singles = [MADQRLLearner(c) for c in cs]
    stack = StackedMADQRL(cs)
    drive(stack, singles, 30, active_share=0.7)
    assert_same_weights(stack, singles)
    for i, learner in enumerate(singles):
        assert stack.memory_breakdown(i) == learner.memory_breakdown()
        assert stack.replay.rows[i] == learner.replay._rows
        out = stack.learner(i).replay
        assert len(out) == len(learner.replay) and out._rows == learner.replay._rows
    assert len({int(r) for r in stack.replay.rows}) > 1  # the seeds grew apart


def test_an_unbounded_memory_past_its_limit_is_refused(monkeypatch):
    from smca.learning import replay
    from smca.learning.stacked import replay as stacked_replay
    from smca.limits import use_limits

    monkeypatch.setattr(replay, "FIRST_ALLOCATION", 4)
    monkeypatch.setattr(stacked_replay, "FIRST_ALLOCATION", 4)
    settings = SMALL_NET | {"replay_capacity": None, "batch_size": 2, "learning_starts": 1}
    stack = StackedMADQRL(configs(settings, [0, 1]))
    singles = [MADQRLLearner(c) for c in configs(settings, [0, 1])]
    rows = 40  # 4, 8, 16, 32, then 40: the 41st transition is refused
    with use_limits(max_learner_bytes=rows * stack.replay.transition_bytes):
        drive(stack, singles, rows)
        with pytest.raises(MemoryError, match="max_learner_bytes"):
            drive(stack, singles, 1, seed=1)
