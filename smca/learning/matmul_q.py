"""The MADQRL CNN evaluated as plain matrix products, with its gradient written out.

Why: the network is tiny (a 6x6 image, minibatches of 32), so on a CPU the time of an
update goes to torch's convolution kernels and the autograd graph, not to arithmetic.
:class:`MatmulQNetwork` computes the same function on the same parameter tensors (the
``nn.Conv2d`` / ``nn.Linear`` weights of :func:`~smca.learning.madqrl.q_network`, so
``state_dict`` and checkpoints are unchanged) as a handful of ``addmm`` calls, and the
gradient of a loss on the Q-values as a handful more, without building a graph. Results
equal the modules' to float rounding (``tests/learning/test_learning_matmul_q.py``).

The convolutions are im2col products. conv1 is evaluated once for every (conv2 output
position, conv2 tap) it feeds: its output rows then *are* conv2's im2col patches, read as
a view, and the backward needs no col2im scatter (conv1's weight gradient sums over the
repeated positions, as the chain rule says). This repeats conv1's few multiplications
(36 instead of 16 positions at the paper's sizes) to save the copies and scatters.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import torch
from torch import Tensor, nn


class Activations(NamedTuple):
    """What the backward needs from a forward pass, sample-major along dimension 0."""

    patches: Tensor  # (b * P * T, k1*k1): conv1 input patches, P conv2 positions, T taps
    h1: Tensor  # (b * P * T, C1): conv1 output after ReLU = conv2 patches, viewed
    w2: Tensor  # (C2, T * C1): conv2 weight, columns in patch (tap, channel) order
    h2: Tensor  # (b * P, C2): conv2 output after ReLU
    flat: Tensor  # (b, C2 * P): h2 in nn.Flatten order (channel-major)
    h3: Tensor  # (b, hidden): hidden layer after ReLU

    def head(self, n: int) -> Activations:
        """The activations of the first ``n`` samples (views, no copies)."""
        per_sample = self.h2.shape[0] // self.flat.shape[0]  # P
        taps = self.h1.shape[0] // self.h2.shape[0]  # T
        rows = n * per_sample
        return Activations(
            self.patches[: rows * taps],
            self.h1[: rows * taps],
            self.w2,
            self.h2[:rows],
            self.flat[:n],
            self.h3[:n],
        )


def _relu_grad(grad: Tensor, output: Tensor) -> Tensor:
    """grad where the ReLU's output is positive, else 0: autograd's own ReLU backward
    kernel, one op instead of a comparison, a dtype cast and a product."""
    return torch.ops.aten.threshold_backward(grad, output, 0)


class MatmulQNetwork:
    """:func:`~smca.learning.madqrl.q_network` ``net`` as matrix products on its own
    parameter tensors (read at every call, so optimiser steps and ``load_state_dict``
    are seen at once)."""

    def __init__(self, net: nn.Sequential, grid_side: int) -> None:
        conv1, conv2, fc, out = net[0], net[2], net[5], net[7]
        for conv in (conv1, conv2):
            if not isinstance(conv, nn.Conv2d) or conv.stride != (1, 1) or conv.padding != (0, 0):
                raise ValueError("expects q_network's unpadded, stride-1 convolutions")
        if conv1.in_channels != 1 or not isinstance(fc, nn.Linear):
            raise ValueError("expects q_network's layers")
        self.conv1, self.conv2, self.fc, self.out = conv1, conv2, fc, out
        self.params = [conv1.weight, conv1.bias, conv2.weight, conv2.bias]
        self.params += [fc.weight, fc.bias, out.weight, out.bias]
        self.side = grid_side
        self.k1, self.k2 = conv1.kernel_size[0], conv2.kernel_size[0]
        self.o2 = grid_side - self.k1 - self.k2 + 2  # conv2 output side
        self._index = self._patch_index()

    def _patch_index(self) -> Tensor:
        """Flat input pixel of every (conv2 position, conv2 tap, conv1 tap), in that order."""
        side, k1, k2, o2 = self.side, self.k1, self.k2, self.o2
        pixels = [
            (i + a + di) * side + (j + b + dj)
            for i in range(o2)
            for j in range(o2)
            for a in range(k2)
            for b in range(k2)
            for di in range(k1)
            for dj in range(k1)
        ]
        return torch.tensor(pixels, dtype=torch.long)

    @torch.no_grad()
    def forward(self, states: Tensor) -> tuple[Tensor, Activations]:
        """Q-values of (b, 1, side, side) ``states`` and the activations for
        :meth:`backward`."""
        b = states.shape[0]
        c1, c2, fc, out = self.conv1, self.conv2, self.fc, self.out
        pixels = torch.index_select(states.reshape(b, -1), 1, self._index)
        patches = pixels.view(-1, self.k1 * self.k1)
        h1 = torch.addmm(c1.bias, patches, c1.weight.view(c1.out_channels, -1).t()).relu_()
        w2 = c2.weight.permute(0, 2, 3, 1).reshape(c2.out_channels, -1)
        h2 = torch.addmm(c2.bias, h1.view(-1, w2.shape[1]), w2.t()).relu_()
        flat = h2.view(b, -1, c2.out_channels).transpose(1, 2).reshape(b, -1)
        h3 = torch.addmm(fc.bias, flat, fc.weight.t()).relu_()
        q = torch.addmm(out.bias, h3, out.weight.t())
        return q, Activations(patches, h1, w2, h2, flat, h3)

    def q_values(self, states: Tensor) -> Tensor:
        """(b, n_actions) Q-values of (b, 1, side, side) ``states``."""
        return self.forward(states)[0]

    @torch.no_grad()
    def backward(self, acts: Activations, grad_q: Tensor, grads: Sequence[Tensor]) -> None:
        """Write d loss / d parameter into ``grads`` (one tensor per parameter, in
        :attr:`params` order), given ``grad_q`` = d loss / d Q-values, (b, n_actions)."""
        g1w, g1b, g2w, g2b, gfw, gfb, gow, gob = grads
        c1, c2, fc = self.conv1, self.conv2, self.fc
        b, p = grad_q.shape[0], self.o2 * self.o2

        torch.mm(grad_q.t(), acts.h3, out=gow)
        torch.sum(grad_q, 0, out=gob)
        d3 = _relu_grad(grad_q @ self.out.weight, acts.h3)

        torch.mm(d3.t(), acts.flat, out=gfw)
        torch.sum(d3, 0, out=gfb)
        d_flat = d3 @ fc.weight  # (b, C2 * P), channel-major
        d_h2 = d_flat.view(b, c2.out_channels, p).transpose(1, 2).reshape(b * p, -1)
        d2 = _relu_grad(d_h2, acts.h2)

        d_w2 = (d2.t() @ acts.h1.view(b * p, -1)).view(c2.out_channels, self.k2, self.k2, -1)
        g2w.copy_(d_w2.permute(0, 3, 1, 2))
        torch.sum(d2, 0, out=g2b)
        d1 = _relu_grad((d2 @ acts.w2).view(-1, c1.out_channels), acts.h1)

        torch.mm(d1.t(), acts.patches, out=g1w.view(c1.out_channels, -1))
        torch.sum(d1, 0, out=g1b)
