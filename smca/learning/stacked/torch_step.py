"""One minibatch step of many seeds in torch: ``MADQRLLearner._matmul_update`` per seed.

The same targets, loss gradient, written-out backward, clipping (one norm per seed
row) and optimiser step, with a seed axis in front; on a CPU each seed's step is bit for
bit its single matmul learner's.
"""

from __future__ import annotations

import numpy as np
import torch

from smca.learning.stacked.layout import StackedParameters


@torch.no_grad()
def torch_step(
    stack, seeds, batch, online: StackedParameters, target, both, grads: StackedParameters
) -> np.ndarray:
    """Step ``online`` (the networks of ``seeds``, in order) on ``batch``; ``both`` (all
    seeds only) holds online and target rows as one stack of 2S networks."""
    c = stack.config
    net = stack._net
    device = stack.device
    states, actions, rewards, next_states, dones = (
        torch.from_numpy(np.ascontiguousarray(a)).to(device) for a in batch
    )
    n, bs = actions.shape
    states = states.reshape(n, bs, -1)
    next_states = next_states.reshape(n, bs, -1)
    if stack._stack_target:
        q_both, acts = net.forward(online.views, torch.cat((states, next_states), dim=1))
        q, next_q = q_both[:, :bs], q_both[:, bs:].amax(dim=2)
        acts = net.head(acts, bs)
    elif both is not None:
        pairs = both.networks()
        q_all, acts_all = net.forward(pairs.views, torch.cat((states, next_states)))
        q, next_q = q_all[:n], q_all[n:].amax(dim=2)
        acts = tuple(a[:n] for a in acts_all)
    else:
        q, acts = net.forward(online.views, states)
        next_q = net.forward(target.views, next_states)[0].amax(dim=2)
    target_q = rewards + c.gamma * (1.0 - dones) * next_q
    taken = actions.unsqueeze(2)
    q_taken = q.gather(2, taken).squeeze(2)
    error = q_taken - target_q
    if c.loss == "mse":
        grad_taken = error.mul_(2.0 / bs)
    else:
        grad_taken = error.clamp_(-1.0, 1.0).mul_(1.0 / bs)
    grad_q = torch.zeros_like(q).scatter_(2, taken, grad_taken.unsqueeze(2))
    net.backward(online.views, acts, grad_q, grads.views)
    plain = stack.optimizer_state is None  # a numpy-compute config: _numpy_update's SGD
    if plain and c.weight_decay:
        for g, p in zip(grads.views, online.views, strict=True):
            g.add_(p * c.weight_decay)
    if c.grad_clip_norm is not None:
        norms = torch.linalg.vector_norm(grads.flat[:, : grads.count], dim=1).tolist()
        coefficients = [c.grad_clip_norm / (norm + 1e-6) for norm in norms]
        if any(k < 1.0 for k in coefficients):
            scale = [k if k < 1.0 else 1.0 for k in coefficients]
            grads.flat.mul_(torch.tensor(scale, dtype=torch.float32, device=device)[:, None])
    if plain:
        for g, p in zip(grads.views, online.views, strict=True):
            p.sub_(g * stack.learning_rate)
    else:
        stack.optimizer_state.step(list(seeds), online, grads, stack.learning_rate)
    loss = stack._loss(q_taken, target_q, reduction="none").mean(dim=1)
    return loss.double().cpu().numpy()
