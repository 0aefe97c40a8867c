"""MatmulQNetwork computes q_network's function and gradient, and MADQRL's matmul updates
track the nn-module + autograd updates (the straightforward path) to float rounding."""

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from smca.learning import MADQRLConfig, MADQRLLearner
from smca.learning.madqrl import q_network
from smca.learning.matmul_q import MatmulQNetwork

PAPER = {"n_actions": 9}
SMALL = {
    "n_actions": 3,
    "window": 2,
    "grid_side": 4,
    "conv1_channels": 4,
    "conv2_channels": 6,
    "hidden_units": 16,
    "replay_capacity": 64,
    "batch_size": 8,
}
ODD_KERNELS = {"n_actions": 4, "grid_side": 7, "conv1_kernel": 2, "conv2_kernel": 3}
SHAPES = pytest.mark.parametrize(
    "shape", [PAPER, SMALL, ODD_KERNELS], ids=["paper", "small", "odd"]
)


def net_and_states(shape: dict, batch: int, seed: int = 0):
    config = MADQRLConfig(**shape)
    torch.manual_seed(seed)
    net = q_network(config)
    side = config.grid_side
    return config, net, torch.rand(batch, 1, side, side)


@SHAPES
@pytest.mark.parametrize("batch", [1, 5, 64])
def test_q_values_equal_the_modules(shape, batch):
    config, net, states = net_and_states(shape, batch)
    with torch.no_grad():
        expected = net(states)
    got = MatmulQNetwork(net, config.grid_side).q_values(states)
    assert got.shape == expected.shape
    torch.testing.assert_close(got, expected, rtol=1e-5, atol=1e-6)


@SHAPES
@pytest.mark.parametrize("loss", ["mse", "huber"])
def test_gradient_equals_autograd(shape, loss):
    config, net, states = net_and_states(shape, 32, seed=1)
    actions = torch.randint(0, config.n_actions, (32,))
    targets = torch.randn(32) * 3.0  # errors on both sides of the Huber kink
    loss_fn = F.mse_loss if loss == "mse" else F.huber_loss

    q = net(states).gather(1, actions.unsqueeze(1)).squeeze(1)
    loss_fn(q, targets).backward()
    expected = [p.grad.clone() for p in net.parameters()]

    matmul = MatmulQNetwork(net, config.grid_side)
    assert all(a is b for a, b in zip(matmul.params, net.parameters(), strict=True))
    q_all, acts = matmul.forward(states)
    q_taken = q_all.gather(1, actions.unsqueeze(1)).squeeze(1).requires_grad_()
    loss_fn(q_taken, targets).backward()  # autograd only for d loss / d Q
    grad_q = torch.zeros_like(q_all).scatter_(1, actions.unsqueeze(1), q_taken.grad.unsqueeze(1))
    grads = [torch.full_like(p, float("nan")) for p in matmul.params]  # all overwritten
    matmul.backward(acts, grad_q, grads)
    for got, want in zip(grads, expected, strict=True):
        torch.testing.assert_close(got, want, rtol=1e-4, atol=1e-7)


def test_head_of_a_stacked_pass_is_the_pass_of_the_head():
    config, net, states = net_and_states(PAPER, 64, seed=2)
    matmul = MatmulQNetwork(net, config.grid_side)
    _, stacked = matmul.forward(states)
    _, alone = matmul.forward(states[:32])
    for got, want in zip(stacked.head(32), alone, strict=True):
        torch.testing.assert_close(got, want, rtol=1e-5, atol=1e-6)


# --- the learner: matmul updates against module + autograd updates ------------------------


def radio(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-100, -40, n), rng.uniform(-10, 30, n)])


def run(config: MADQRLConfig, obs: np.ndarray) -> tuple[MADQRLLearner, list[float | None]]:
    learner = MADQRLLearner(config)
    learner.epsilon = 1.0  # random actions from the learner's rng: the same on both paths
    losses = []
    for i in range(len(obs) - 1):
        a = learner.act(obs[i])
        losses.append(learner.observe(obs[i], a, float(obs[i + 1, 1]) / 10 - a, obs[i + 1]))
    return learner, losses


@pytest.mark.parametrize(
    "overrides",
    [
        {"loss": "huber"},  # the paper's sync-every-slot: one stacked pass per update
        {"target_sync_interval": 3, "updates_per_slot": 2},  # a separate target pass
        {"target_sync_interval": 0},  # no target network
        {"optimizer": "adam", "grad_clip_norm": None},
        {"grad_clip_norm": 0.05},  # clipping active in most updates
    ],
)
def test_matmul_updates_track_the_module_updates(overrides):
    base = SMALL | {"window": 3, "grid_side": 5, "batch_size": 16} | overrides
    obs = radio(80, seed=3)
    fast, fast_losses = run(MADQRLConfig(**base), obs)
    slow, slow_losses = run(MADQRLConfig(**base, network_compute="modules"), obs)
    assert [x is None for x in fast_losses] == [x is None for x in slow_losses]
    learned = [(a, b) for a, b in zip(fast_losses, slow_losses, strict=True) if a is not None]
    assert len(learned) > 40
    fast_learned, slow_learned = np.array(learned).T
    np.testing.assert_allclose(fast_learned, slow_learned, rtol=1e-4, atol=1e-6)
    for p, q in zip(fast.online.parameters(), slow.online.parameters(), strict=True):
        torch.testing.assert_close(p, q, rtol=1e-4, atol=1e-6)
    for p, q in zip(fast.optimizer.state.values(), slow.optimizer.state.values(), strict=True):
        for key in p:
            torch.testing.assert_close(p[key], q[key], rtol=1e-4, atol=1e-6)


def test_matmul_updates_survive_zero_grad_elsewhere():
    obs = radio(30, seed=4)
    plain, _ = run(MADQRLConfig(**SMALL), obs)
    meddled = MADQRLLearner(MADQRLConfig(**SMALL))
    meddled.epsilon = 1.0
    for i in range(len(obs) - 1):
        meddled.optimizer.zero_grad(set_to_none=True)
        a = meddled.act(obs[i])
        meddled.observe(obs[i], a, float(obs[i + 1, 1]) / 10 - a, obs[i + 1])
    for p, q in zip(plain.online.parameters(), meddled.online.parameters(), strict=True):
        assert torch.equal(p, q)


@pytest.mark.parametrize("updates", [1, 3])
def test_numpy_single_experience_sgd_tracks_the_modules(updates):
    """The paper's plain SGD in numpy takes the modules' steps (to float32 rounding),
    acting included, with C > 1 bootstrapping from the previous slot's weights."""
    shape = dict(
        n_actions=7,
        optimizer="sgd",
        momentum=0.0,
        loss="mse",
        batch_size=1,
        grad_clip_norm=None,
        learning_rate=0.003,
        updates_per_slot=updates,
        weight_decay=1e-4,
        seed=2,
    )
    modules = MADQRLLearner(MADQRLConfig(network_compute="modules", **shape))
    fast = MADQRLLearner(MADQRLConfig(network_compute="numpy", **shape))
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(40, 2)) * 5 + [-80.0, 5.0]
    for i in range(39):
        for learner in (modules, fast):
            action = learner.act(obs[i])
            learner.observe(obs[i], action, float(obs[i + 1, 1]) / 10, obs[i + 1])
        assert modules.greedy(obs[i]) == fast.greedy(obs[i])
    for a, b in zip(modules.online.parameters(), fast.online.parameters(), strict=True):
        torch.testing.assert_close(a, b, atol=1e-5, rtol=1e-4)
    np.testing.assert_allclose(modules.q_values(obs[0]), fast.q_values(obs[0]), atol=1e-4)
    assert fast.finite()


def test_numpy_compute_refuses_momentum_and_adam():
    with pytest.raises(ValueError, match="plain SGD"):
        MADQRLConfig(n_actions=3, network_compute="numpy", momentum=0.9)
    with pytest.raises(ValueError, match="plain SGD"):
        MADQRLConfig(n_actions=3, network_compute="numpy", optimizer="adam", momentum=0.0)


@SHAPES
def test_buffered_passes_give_the_networks_bits(shape):
    """BufferedPasses (the update's passes into buffers allocated once) against
    MatmulQNetwork's own, bit for bit, over several passes (the buffers reused)."""
    from smca.learning.matmul_q import BufferedPasses

    config, net, _ = net_and_states(shape, 1)
    matmul = MatmulQNetwork(net, config.grid_side)
    n = 6
    passes = BufferedPasses(matmul, n)
    sizes = [p.numel() for p in matmul.params]
    for step in range(3):
        torch.manual_seed(10 + step)
        states = torch.rand(2 * n, 1, config.grid_side, config.grid_side)
        grad_q = torch.randn(n, config.n_actions)
        pixels = torch.index_select(states.reshape(2 * n, -1), 1, matmul._index)
        with torch.no_grad():
            q_ref, acts = matmul.forward(states)
            ref = [torch.empty(s).view_as(p) for s, p in zip(sizes, matmul.params, strict=True)]
            matmul.backward(acts.head(n), grad_q, ref)
            q = passes.forward(pixels).clone()
            got = [torch.empty_like(g) for g in ref]
            passes.backward(grad_q, got)
        assert torch.equal(q, q_ref)
        for a, b in zip(got, ref, strict=True):
            assert torch.equal(a, b)
        with torch.no_grad():  # the next pass sees the changed weights
            for p in matmul.params:
                p.add_(0.01)
