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
- each weight is stepped once its own layer's backward no longer needs it.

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


class ForwardBuffers:
    """A :class:`NumpyQNetwork` forward pass of ``b`` flat states into buffers of its
    own (valid until its next :meth:`run`), with the operations of
    :meth:`NumpyQNetwork.forward`."""

    def __init__(self, net: NumpyQNetwork, b: int) -> None:
        self.net, self.b = net, b
        p, c1, c2 = net.p, net.c1, net.c2
        taps_rows = len(net.index) // net.k1sq  # P * T
        hidden, actions = net.wf.shape[0], net.wo.shape[0]
        self.x = np.zeros((b, net.side * net.side), F32)  # the flat states
        self.pixels = np.empty((b, len(net.index)), F32)
        self.patches = self.pixels.reshape(-1, net.k1sq)  # (b*P*T, k1*k1)
        self.h1 = np.empty((b * taps_rows, c1), F32)
        self.w2 = np.empty((c2, net.w2.size // c2), F32)  # (C2, T * C1)
        self._w2_taps = self.w2.reshape(c2, net.k2, net.k2, c1)
        self.h1_rows = self.h1.reshape(b * p, -1)  # conv2's patches
        self.h2 = np.empty((b * p, c2), F32)
        self.flat = np.empty((b, c2 * p), F32)
        self._flat_channels = self.flat.reshape(b, c2, p)
        self.h3 = np.empty((b, hidden), F32)
        self.q = np.empty((b, actions), F32)

    def run(self) -> np.ndarray:
        """Q-values (b, actions) of the states in :attr:`x`."""
        net = self.net
        self.x.take(net.index, axis=1, out=self.pixels, mode="clip")
        np.matmul(self.patches, net.w1.T, out=self.h1)
        self.h1 += net.b1
        np.maximum(self.h1, 0.0, out=self.h1)
        np.copyto(self._w2_taps, net.w2.transpose(0, 2, 3, 1))
        np.matmul(self.h1_rows, self.w2.T, out=self.h2)
        self.h2 += net.b2
        np.maximum(self.h2, 0.0, out=self.h2)
        np.copyto(self._flat_channels, self.h2.reshape(self.b, net.p, net.c2).transpose(0, 2, 1))
        np.matmul(self.flat, net.wf.T, out=self.h3)
        self.h3 += net.bf
        np.maximum(self.h3, 0.0, out=self.h3)
        np.matmul(self.h3, net.wo.T, out=self.q)
        self.q += net.bo
        return self.q


class SingleExperienceStep:
    """Forward passes and the SGD step of one sampled transition, on ``net`` (and
    ``target`` for the bootstrap unless ``stacked``: mu and mu' in one pass)."""

    def __init__(self, net: NumpyQNetwork, target: NumpyQNetwork | None, stacked: bool) -> None:
        self.net = net
        self.stacked = stacked
        self.online = ForwardBuffers(net, 2 if stacked else 1)
        self.bootstrap = None if stacked else ForwardBuffers(target or net, 1)
        f, p, c1, c2 = self.online, net.p, net.c1, net.c2
        rows = len(net.index) // net.k1sq  # P * T rows of the first sample
        self._patches, self._h1 = f.patches[:rows], f.h1[:rows]
        self._h1_rows, self._h2 = f.h1_rows[:p], f.h2[:p]
        self._flat, self._h3 = f.flat[:1], f.h3[:1]
        hidden = net.wf.shape[0]
        self._out_row = np.empty(hidden, F32)
        self._d3 = np.empty((1, hidden), F32)
        self._fc_grad = np.empty(net.wf.shape, F32)
        self._fc_tensor = torch.from_numpy(self._fc_grad)
        self._d3_column = torch.from_numpy(self._d3).T
        self._flat_row = torch.from_numpy(self._flat)
        self._d_flat = np.empty((1, net.wf.shape[1]), F32)
        # d2 as the general step has it at b = 1: a view of d_flat, (P, C2) in column order
        self._d2 = self._d_flat.reshape(1, c2, p).transpose(0, 2, 1).reshape(p, c2)
        self._conv2_grad = np.empty((c2, net.w2.size // c2), F32)
        self._conv2_taps = self._conv2_grad.reshape(c2, net.k2, net.k2, c1).transpose(0, 3, 1, 2)
        self._d1_rows = np.empty((p, self.online.w2.shape[1]), F32)
        self._d1 = self._d1_rows.reshape(-1, c1)
        self._conv1_grad = np.empty(net.w1.shape, F32)

    def q_pair(self, state: np.ndarray, next_state: np.ndarray) -> tuple[F32, F32]:
        """(Q-values of ``state`` row, max Q of ``next_state``) for the step."""
        f = self.online
        f.x[0] = state.reshape(-1)
        if self.stacked:
            f.x[1] = next_state.reshape(-1)
            q = f.run()
            return q[0], q[1].max()
        q = f.run()
        self.bootstrap.x[0] = next_state.reshape(-1)
        return q[0], self.bootstrap.run()[0].max()

    def step(self, action: int, grad: F32, lr: F32) -> None:
        """``p -= lr * d loss / d p`` for every parameter, ``grad`` being d loss /
        d Q(mu, action) of the forward pass of :meth:`q_pair`."""
        net = self.net
        h3 = self._h3
        # output layer: grad_q is one-hot, so grad_q @ wo is one row (+0.0: BLAS's zeros)
        d3 = self._d3
        np.multiply(net.wo[action], grad, out=d3[0])
        d3 += F32(0.0)
        np.multiply(d3, h3 > 0, out=d3)
        row = self._out_row
        np.multiply(h3[0], grad, out=row)  # the one non-zero row of grad_q^T @ h3
        row += F32(0.0)
        row *= lr
        net.wo[action] -= row
        net.bo[action] -= lr * grad
        # hidden layer
        np.matmul(d3, net.wf, out=self._d_flat)
        fc = self._fc_grad
        # d3^T @ flat at K = 1; torch's broadcast multiply rounds each element as numpy's
        # and runs several times faster on this shape
        torch.mul(self._d3_column, self._flat_row, out=self._fc_tensor)
        fc += F32(0.0)
        fc *= lr
        net.wf -= fc
        net.bf -= lr * np.add.reduce(d3, 0)  # d3.sum(0), without its wrappers
        # conv2
        d2 = self._d2
        np.multiply(d2, self._h2 > 0, out=d2)
        np.matmul(d2.T, self._h1_rows, out=self._conv2_grad)
        self._conv2_grad *= lr
        net.w2 -= self._conv2_taps
        net.b2 -= lr * np.add.reduce(d2, 0)
        # conv1
        np.matmul(d2, self.online.w2, out=self._d1_rows)
        d1 = self._d1
        np.multiply(d1, self._h1 > 0, out=d1)
        np.matmul(d1.T, self._patches, out=self._conv1_grad)
        self._conv1_grad *= lr
        net.w1 -= self._conv1_grad
        net.b1 -= lr * np.add.reduce(d1, 0)
