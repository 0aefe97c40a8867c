"""One SGD step of many seeds in numpy: ``MADQRLLearner._numpy_update`` per seed.

Every expression is the single learner's, with a seed axis in front, so each seed's
targets, loss, gradient, weight decay, clipping and plain SGD step round as its own
(the element-wise SGD step runs in torch over whole rows: each element one float32
product and one difference, as numpy's).
"""

from __future__ import annotations

import numpy as np

from smca.learning.stacked.layout import StackedParameters


def numpy_step(stack, seeds, batch, online: StackedParameters, target, both) -> np.ndarray:
    """Step ``online`` (the networks of ``seeds``, in order) on ``batch``; ``both`` (all
    seeds only) holds online and target rows as one stack of 2S networks."""
    c = stack.config
    net = stack._net
    states, actions, rewards, next_states, dones = batch
    n, bs = actions.shape
    states = states.reshape(n, bs, -1)
    next_states = next_states.reshape(n, bs, -1)
    params = online.numpy()
    if stack._stack_target:  # one pass over mu and mu' with the same weights
        q_both, acts = net.forward(params, np.concatenate((states, next_states), axis=1))
        q, next_q = q_both[:, :bs], q_both[:, bs:].max(axis=2)
        acts = net.head(acts, bs)
    elif both is not None:  # online on mu and target on mu' as one stack of 2S networks
        pairs = both.networks()
        q_all, acts_all = net.forward(pairs.numpy(), np.concatenate((states, next_states)))
        q, next_q = q_all[:n], q_all[n:].max(axis=2)
        acts = tuple(a[:n] for a in acts_all)
    else:
        q, acts = net.forward(params, states)
        next_q = net.forward(target.numpy(), next_states)[0].max(axis=2)
    target_q = rewards + np.float32(c.gamma) * (1.0 - dones) * next_q
    nets = np.arange(n)[:, None]
    rows = np.arange(bs)[None, :]
    error = q[nets, rows, actions] - target_q
    if c.loss == "mse":
        loss = np.mean(error * error, axis=1)
        grad_taken = error * (2.0 / bs)
    else:
        size = np.abs(error)
        loss = np.mean(np.where(size < 1.0, 0.5 * error * error, size - 0.5), axis=1)
        grad_taken = np.clip(error, -1.0, 1.0) / bs
    grad_q = np.zeros_like(q)
    grad_q[nets, rows, actions] = grad_taken
    rows = net.gradient_rows(online.shapes, n)
    grads = net.gradient(params, acts, grad_q, rows.numpy())
    if c.weight_decay:
        for g, p in zip(grads, params, strict=True):
            g += c.weight_decay * p
    if c.grad_clip_norm is not None:
        for i in range(n):
            norm = float(np.sqrt(sum(float(np.vdot(g[i], g[i])) for g in grads)))
            coefficient = c.grad_clip_norm / (norm + 1e-6)
            if coefficient < 1.0:
                for g in grads:
                    g[i] *= coefficient
    # p -= step * g, element by element as numpy's float32 ops round it, over whole rows
    # (the gaps between parameters hold zeros on both sides)
    rows.flat.mul_(float(np.float32(stack.learning_rate)))
    online.flat.sub_(rows.flat)
    return loss.astype(np.float64)
