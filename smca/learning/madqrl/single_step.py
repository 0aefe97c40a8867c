"""The paper's single-experience SGD step (batch 1, mse, plain SGD) in numpy, with every
float operation of :class:`~smca.learning.madqrl.backends.NumpyUpdate`'s general step
and a fraction of its calls.

Why: at a batch of one the step is a few thousand multiplications, and the general
step's time goes to allocating its arrays and to numpy's per-call cost. Here every
array lives in a buffer made once, the forward pass writes into it (``out=``, the same
BLAS calls on the same shapes and layouts, so the same sums in the same order), and the
gradient's outer products and one-hot products are written as what BLAS makes of them:

- a weight gradient over one experience is a K = 1 matrix product, each element one
  rounding of ``a_i * b_j`` added to BLAS's zero accumulator: a broadcast multiply
  plus ``0.0`` (which turns the multiply's ``-0.0`` into BLAS's ``+0.0``);
- d loss / d Q is zero but for the taken action, so ``grad_q @ wo`` is that action's
  row of ``wo`` times its entry (plus ``0.0``), and the output layer's gradient is
  zero outside that row: the step leaves the other rows as ``p - lr * 0.0`` does;
- each weight is stepped once its own layer's backward no longer needs it;
- the hidden layer's gradient (the step's one large array: 180 x 360 at the paper's
  sizes) is made and applied one network at a time through one buffer that stays in
  the core's cache, instead of n buffers streamed through memory three times. It skips
  the ``+ 0.0``: a ``-0.0`` there changes ``p - lr * g`` only where ``p`` is ``-0.0``,
  which a weight here never is (initialised from a uniform draw, stepped by
  round-to-nearest subtractions, neither of which makes a ``-0.0``); a checkpoint's
  ``-0.0`` weight would become ``+0.0``, the same number.

The step runs on a stack of n networks of one shape at once (:class:`StepWeights`:
each parameter ``(n, *shape)``, each network's matrices laid out as its own): numpy's
stacked ``matmul`` makes each network's BLAS call on its own operands, and the
element-wise operations round each element as they would alone, so every network
gets its single step's bits while the calls are shared (the single learner is the
stack of one, :func:`single_network`; :class:`~smca.learning.stacked.StackedMADQRL`
steps its blocks of seeds through here).

``tests/learning/test_madqrl_pinned.py`` holds the bits this step must give. They are
the general step's while the weights and activations are finite: once a learner has
diverged, its infinities spread otherwise (BLAS's ``0 * inf`` is NaN along rows the
one-hot step leaves alone), so two diverged runs differ in which entries are NaN.
"""

from __future__ import annotations

import numpy as np
import torch

from smca.learning.matmul_q import NumpyQNetwork

F32 = np.float32


class StepWeights:
    """The parameters of n networks as ``(n, *shape)`` numpy arrays (views), in
    :func:`~smca.learning.madqrl.q_network` order, with the layout the step needs
    (``structure``: a :class:`NumpyQNetwork` of the same shape)."""

    def __init__(self, params: list[np.ndarray], structure: NumpyQNetwork) -> None:
        w1, b1, w2, b2, wf, bf, wo, bo = params
        self.n = n = w1.shape[0]
        self.side, self.p, self.k2 = structure.side, structure.p, structure.k2
        self.c1, self.c2, self.k1sq = structure.c1, structure.c2, structure.k1sq
        self.index = structure.index
        self.w1 = w1.reshape(n, self.c1, -1)  # (n, C1, k1*k1) view
        self.b1, self.w2, self.b2 = b1, w2, b2  # w2: (n, C2, C1, k2, k2)
        self.wf, self.bf, self.wo, self.bo = wf, bf, wo, bo
        self.w1_t, self.wf_t, self.wo_t = (
            self.w1.transpose(0, 2, 1),
            wf.transpose(0, 2, 1),
            wo.transpose(0, 2, 1),
        )
        self.b1_row, self.b2_row = b1[:, None, :], b2[:, None, :]
        self.bf_row, self.bo_row = bf[:, None, :], bo[:, None, :]


def single_network(net: NumpyQNetwork) -> StepWeights:
    """One network's parameters as a stack of one (views of its own arrays)."""
    params = [net.w1, net.b1, net.w2, net.b2, net.wf, net.bf, net.wo, net.bo]
    return StepWeights([p[None] for p in params], net)


class ForwardBuffers:
    """A :class:`NumpyQNetwork` forward pass of ``b`` flat states per network into
    buffers of its own (valid until its next :meth:`run`), with the operations of
    :meth:`NumpyQNetwork.forward`."""

    def __init__(self, net: StepWeights, b: int) -> None:
        self.net, self.b = net, b
        n, p, c1, c2 = net.n, net.p, net.c1, net.c2
        taps_rows = len(net.index) // net.k1sq  # P * T
        hidden, actions = net.wf.shape[1], net.wo.shape[1]
        self.x = np.zeros((n, b, net.side * net.side), F32)  # the flat states
        self.pixels = np.empty((n, b, len(net.index)), F32)
        self.patches = self.pixels.reshape(n, -1, net.k1sq)  # (n, b*P*T, k1*k1)
        self.h1 = np.empty((n, b * taps_rows, c1), F32)
        self.w2 = np.empty((n, c2, net.w2[0].size // c2), F32)  # (n, C2, T * C1)
        self.w2_t = self.w2.transpose(0, 2, 1)
        self._w2_taps = self.w2.reshape(n, c2, net.k2, net.k2, c1)
        self._w2_source = net.w2.transpose(0, 1, 3, 4, 2)
        self.h1_rows = self.h1.reshape(n, b * p, -1)  # conv2's patches
        self.h2 = np.empty((n, b * p, c2), F32)
        self._h2_channels = self.h2.reshape(n, b, p, c2).transpose(0, 1, 3, 2)
        self.flat = np.empty((n, b, c2 * p), F32)
        self._flat_channels = self.flat.reshape(n, b, c2, p)
        self.h3 = np.empty((n, b, hidden), F32)
        self.q = np.empty((n, b, actions), F32)

    def run(self) -> np.ndarray:
        """Q-values (n, b, actions) of the states in :attr:`x`."""
        net = self.net
        self.x.take(net.index, axis=2, out=self.pixels, mode="clip")
        np.matmul(self.patches, net.w1_t, out=self.h1)
        self.h1 += net.b1_row
        np.maximum(self.h1, 0.0, out=self.h1)
        np.copyto(self._w2_taps, self._w2_source)
        np.matmul(self.h1_rows, self.w2_t, out=self.h2)
        self.h2 += net.b2_row
        np.maximum(self.h2, 0.0, out=self.h2)
        np.copyto(self._flat_channels, self._h2_channels)
        np.matmul(self.flat, net.wf_t, out=self.h3)
        self.h3 += net.bf_row
        np.maximum(self.h3, 0.0, out=self.h3)
        np.matmul(self.h3, net.wo_t, out=self.q)
        self.q += net.bo_row
        return self.q


class SingleExperienceStep:
    """Forward passes and the SGD step of one sampled transition per network, on
    ``net`` (and ``target`` for the bootstrap unless ``stacked``: mu and mu' in one
    pass)."""

    def __init__(self, net: StepWeights, target: StepWeights | None, stacked: bool) -> None:
        self.net = net
        self.stacked = stacked
        self.online = ForwardBuffers(net, 2 if stacked else 1)
        self.bootstrap = None if stacked else ForwardBuffers(target or net, 1)
        f, n, p, c1, c2 = self.online, net.n, net.p, net.c1, net.c2
        self._nets = np.arange(n)
        rows = len(net.index) // net.k1sq  # P * T rows of the first sample
        self._patches, self._h1 = f.patches[:, :rows], f.h1[:, :rows]
        self._h1_rows, self._h2 = f.h1_rows[:, :p], f.h2[:, :p]
        self._flat, self._h3 = f.flat[:, :1], f.h3[:, :1]
        hidden, inputs = net.wf.shape[1:]
        self._out_row = np.empty((n, hidden), F32)
        self._d3 = np.empty((n, 1, hidden), F32)
        self._d3_column = torch.from_numpy(self._d3).transpose(1, 2)
        self._flat_row = torch.from_numpy(self._flat)
        self._d_flat = np.empty((n, 1, inputs), F32)
        # one network at a time, through one gradient buffer that stays in cache
        self._fc_one = np.empty((hidden, inputs), F32)
        fc_one = torch.from_numpy(self._fc_one)
        self._hidden_parts = [
            (self._d3[i], net.wf[i], self._d_flat[i], self._d3_column[i], self._flat_row[i], fc_one)
            for i in range(n)
        ]
        # d2 as the general step has it at b = 1: a view of d_flat, (P, C2) in column order
        self._d2 = self._d_flat.reshape(n, c2, p).transpose(0, 2, 1)
        self._d2_t = self._d_flat.reshape(n, c2, p)
        self._conv2_grad = np.empty((n, c2, net.w2[0].size // c2), F32)
        self._conv2_taps = self._conv2_grad.reshape(n, c2, net.k2, net.k2, c1).transpose(
            0, 1, 4, 2, 3
        )
        self._d1_rows = np.empty((n, p, self.online.w2.shape[2]), F32)
        self._d1 = self._d1_rows.reshape(n, -1, c1)
        self._d1_t = self._d1.transpose(0, 2, 1)
        self._conv1_grad = np.empty(net.w1.shape, F32)

    def q_pair(self, states: np.ndarray, next_states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Q-values (n, actions) of ``states``, max Q (n,) of ``next_states``), one
        flat state per network, for the step."""
        f = self.online
        f.x[:, 0] = states
        if self.stacked:
            f.x[:, 1] = next_states
            q = f.run()
            return q[:, 0], q[:, 1].max(axis=1)
        q = f.run()
        self.bootstrap.x[:, 0] = next_states
        return q[:, 0], self.bootstrap.run()[:, 0].max(axis=1)

    def step(self, actions: np.ndarray, grad: np.ndarray, lr: F32) -> None:
        """``p -= lr * d loss / d p`` for every parameter of every network, ``grad``
        (n,) being d loss / d Q(mu, action) of the forward pass of :meth:`q_pair` and
        ``actions`` (n,) the actions taken."""
        net, nets = self.net, self._nets
        h3 = self._h3
        # output layer: grad_q is one-hot, so grad_q @ wo is one row (+0.0: BLAS's zeros)
        d3 = self._d3
        column = grad[:, None]
        np.multiply(net.wo[nets, actions], column, out=d3[:, 0])
        d3 += F32(0.0)
        np.multiply(d3, h3 > 0, out=d3)
        row = self._out_row
        np.multiply(h3[:, 0], column, out=row)  # the one non-zero row of grad_q^T @ h3
        row += F32(0.0)
        row *= lr
        net.wo[nets, actions] -= row
        net.bo[nets, actions] -= lr * grad
        # hidden layer
        # d3^T @ flat at K = 1; torch's broadcast multiply rounds each element as numpy's
        # and runs several times faster on this shape
        fc = self._fc_one
        for d3_i, wf_i, d_flat_i, d3_column_i, flat_row_i, fc_tensor in self._hidden_parts:
            np.matmul(d3_i, wf_i, out=d_flat_i)
            torch.mul(d3_column_i, flat_row_i, out=fc_tensor)
            fc *= lr
            wf_i -= fc
        net.bf -= lr * np.add.reduce(d3, 1)  # d3.sum(1), without its wrappers
        # conv2
        d2 = self._d2
        np.multiply(d2, self._h2 > 0, out=d2)
        np.matmul(self._d2_t, self._h1_rows, out=self._conv2_grad)
        self._conv2_grad *= lr
        net.w2 -= self._conv2_taps
        net.b2 -= lr * np.add.reduce(d2, 1)
        # conv1
        np.matmul(d2, self.online.w2, out=self._d1_rows)
        d1 = self._d1
        np.multiply(d1, self._h1 > 0, out=d1)
        np.matmul(self._d1_t, self._patches, out=self._conv1_grad)
        self._conv1_grad *= lr
        net.w1 -= self._conv1_grad
        net.b1 -= lr * np.add.reduce(d1, 1)
