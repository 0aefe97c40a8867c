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

import numpy as np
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

    @property
    def pixel_index(self) -> np.ndarray:
        """The flat input pixel of each column of :meth:`forward_pixels`' ``pixels``."""
        return self._index.numpy()

    @torch.no_grad()
    def forward(self, states: Tensor) -> tuple[Tensor, Activations]:
        """Q-values of (b, 1, side, side) ``states`` and the activations for
        :meth:`backward`."""
        pixels = torch.index_select(states.reshape(states.shape[0], -1), 1, self._index)
        return self.forward_pixels(pixels)

    @torch.no_grad()
    def forward_pixels(self, pixels: Tensor) -> tuple[Tensor, Activations]:
        """:meth:`forward` from the states' pixels already read in :attr:`pixel_index`
        order, (b, len(pixel_index)), contiguous (a caller gathering its states from
        memory reads them so in one pass)."""
        return self.forward_pixels_in_no_grad(pixels)

    def forward_pixels_in_no_grad(self, pixels: Tensor) -> tuple[Tensor, Activations]:
        """:meth:`forward_pixels` for a caller already under ``torch.no_grad`` (an
        update), without a second context."""
        b = pixels.shape[0]
        c1, c2, fc, out = self.conv1, self.conv2, self.fc, self.out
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
        self.backward_in_no_grad(acts, grad_q, grads)

    def backward_in_no_grad(
        self, acts: Activations, grad_q: Tensor, grads: Sequence[Tensor]
    ) -> None:
        """:meth:`backward` for a caller already under ``torch.no_grad``."""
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


class BufferedPasses:
    """:meth:`MatmulQNetwork.forward_pixels` on ``2 n`` samples and
    :meth:`MatmulQNetwork.backward` on the first ``n``, writing every activation and
    intermediate gradient into buffers allocated once (the same kernels with ``out=``,
    so the same floats): an update at a fixed batch size allocates no tensors, and the
    views the backward reads are made once. For a caller under ``torch.no_grad``."""

    def __init__(self, net: MatmulQNetwork, n: int) -> None:
        self.net, self.n = net, n
        c1, c2, fc, out = net.conv1, net.conv2, net.fc, net.out
        p, taps = net.o2 * net.o2, net.k2 * net.k2
        rows = 2 * n * p
        self.h1 = torch.empty(rows * taps, c1.out_channels)
        self.w2 = torch.empty(c2.out_channels, taps * c1.out_channels)
        self._w2_taps = self.w2.view(c2.out_channels, net.k2, net.k2, c1.out_channels)
        self.h2 = torch.empty(rows, c2.out_channels)
        self.flat = torch.empty(2 * n, c2.out_channels * p)
        self._flat_cp = self.flat.view(2 * n, c2.out_channels, p)
        self._h2_pc = self.h2.view(2 * n, p, c2.out_channels).transpose(1, 2)
        self.h3 = torch.empty(2 * n, fc.out_features)
        self.q = torch.empty(2 * n, out.out_features)
        self._h1_patches = self.h1.view(rows, -1)  # conv2's im2col patches
        # the first n samples, as the backward reads them
        self.h1_n, self.h2_n = self.h1[: n * p * taps], self.h2[: n * p]
        self.h1_n_patches = self.h1_n.view(n * p, -1)
        self.flat_n, self.h3_n = self.flat[:n], self.h3[:n]
        self.d3 = torch.empty(n, fc.out_features)
        self.r3 = torch.empty(n, fc.out_features)
        self.d_flat = torch.empty(n, c2.out_channels * p)
        self.d_h2 = torch.empty(n * p, c2.out_channels)
        self._d_h2_cp = self.d_h2.view(n, p, c2.out_channels).transpose(1, 2)
        self._d_flat_cp = self.d_flat.view(n, c2.out_channels, p)
        self.d2 = torch.empty(n * p, c2.out_channels)
        self.d_w2 = torch.empty(c2.out_channels, taps * c1.out_channels)
        self._d_w2_taps = self.d_w2.view(c2.out_channels, net.k2, net.k2, -1)
        self.dd = torch.empty(n * p, taps * c1.out_channels)
        self._dd_rows = self.dd.view(-1, c1.out_channels)
        self.d1 = torch.empty(n * p * taps, c1.out_channels)
        # the parameters' memory and the views the products take of it, made once (the
        # optimiser and load_state_dict write the parameters in place, so they see it)
        w1, self.b1, w2, self.b2, self.wf, self.bf, self.wo, self.bo = (
            param.detach() for param in net.params
        )
        self.w1_t = w1.view(c1.out_channels, -1).t()
        self.w2_taps_of_param = w2.permute(0, 2, 3, 1)
        self.w2_t, self.wf_t, self.wo_t = self.w2.t(), self.wf.t(), self.wo.t()
        self.d2_t, self.d3_t = self.d2.t(), self.d3.t()
        self.d1_t = self.d1.t()
        self._g2w_taps = self._d_w2_taps.permute(0, 3, 1, 2)

    def forward(self, pixels: Tensor) -> Tensor:
        """Q-values (2 n, n_actions) of the (2 n, len(pixel_index)) ``pixels``; the
        activations stay in the buffers for :meth:`backward`."""
        net = self.net
        patches = pixels.view(-1, net.k1 * net.k1)
        self.patches_n = patches[: len(self.h1_n)]
        torch.addmm(self.b1, patches, self.w1_t, out=self.h1)
        self.h1.relu_()
        self._w2_taps.copy_(self.w2_taps_of_param)
        torch.addmm(self.b2, self._h1_patches, self.w2_t, out=self.h2)
        self.h2.relu_()
        self._flat_cp.copy_(self._h2_pc)
        torch.addmm(self.bf, self.flat, self.wf_t, out=self.h3)
        self.h3.relu_()
        return torch.addmm(self.bo, self.h3, self.wo_t, out=self.q)

    def backward(self, grad_q: Tensor, grads: Sequence[Tensor]) -> None:
        """:meth:`MatmulQNetwork.backward` of the first n samples of the last
        :meth:`forward`, given ``grad_q`` (n, n_actions)."""
        g1w, g1b, g2w, g2b, gfw, gfb, gow, gob = grads
        relu_grad = torch.ops.aten.threshold_backward.grad_input

        torch.mm(grad_q.t(), self.h3_n, out=gow)
        torch.sum(grad_q, 0, out=gob)
        torch.mm(grad_q, self.wo, out=self.r3)
        relu_grad(self.r3, self.h3_n, 0, grad_input=self.d3)

        torch.mm(self.d3_t, self.flat_n, out=gfw)
        torch.sum(self.d3, 0, out=gfb)
        torch.mm(self.d3, self.wf, out=self.d_flat)  # (n, C2 * P), channel-major
        self._d_h2_cp.copy_(self._d_flat_cp)
        relu_grad(self.d_h2, self.h2_n, 0, grad_input=self.d2)

        torch.mm(self.d2_t, self.h1_n_patches, out=self.d_w2)
        g2w.copy_(self._g2w_taps)
        torch.sum(self.d2, 0, out=g2b)
        torch.mm(self.d2, self.w2, out=self.dd)
        relu_grad(self._dd_rows, self.h1_n, 0, grad_input=self.d1)

        torch.mm(self.d1_t, self.patches_n, out=g1w.view(g1w.shape[0], -1))
        torch.sum(self.d1, 0, out=g1b)


class NumpyQNetwork:
    """:func:`~smca.learning.madqrl.q_network` ``net`` in numpy on views of its own
    parameter tensors, for the paper's single-experience SGD.

    Why: at a batch of one every torch call costs its dispatch overhead (several
    microseconds) and the arithmetic is a few thousand multiplications, so numpy's
    cheaper calls make an SGD step several times faster. The arrays share memory with
    the tensors (``Tensor.numpy()``), so an update written here is what the modules,
    ``state_dict`` and checkpoints see, and a ``copy_`` into the tensors is seen here.
    Same function and gradient as the modules, to float32 rounding.
    """

    def __init__(self, net: nn.Sequential, grid_side: int) -> None:
        layout = MatmulQNetwork(net, grid_side)  # validates the layers, gives the index
        conv1, conv2, fc, out = layout.conv1, layout.conv2, layout.fc, layout.out
        self.c1, self.c2 = conv1.out_channels, conv2.out_channels
        self.side = grid_side
        self.k2 = layout.k2
        self.w1 = conv1.weight.detach().numpy().reshape(self.c1, -1)  # (C1, k1*k1) view
        self.b1 = conv1.bias.detach().numpy()
        self.w2 = conv2.weight.detach().numpy()  # (C2, C1, k2, k2) view
        self.b2 = conv2.bias.detach().numpy()
        self.wf = fc.weight.detach().numpy()
        self.bf = fc.bias.detach().numpy()
        self.wo = out.weight.detach().numpy()
        self.bo = out.bias.detach().numpy()
        self.params = [self.w1, self.b1, self.w2, self.b2, self.wf, self.bf, self.wo, self.bo]
        self.index = layout._index.numpy()
        self.k1sq = layout.k1 * layout.k1
        self.p = layout.o2 * layout.o2  # conv2 output positions

    def _w2_matrix(self) -> np.ndarray:
        """conv2's weight with columns in patch (tap, channel) order: (C2, T * C1)."""
        return self.w2.transpose(0, 2, 3, 1).reshape(self.c2, -1)

    def forward(self, states: np.ndarray) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
        """Q-values of (b, side * side) flat ``states`` and the activations."""
        b = states.shape[0]
        patches = states[:, self.index].reshape(-1, self.k1sq)  # (b*P*T, k1*k1)
        h1 = patches @ self.w1.T
        h1 += self.b1
        np.maximum(h1, 0.0, out=h1)
        w2 = self._w2_matrix()
        h2 = h1.reshape(b * self.p, -1) @ w2.T
        h2 += self.b2
        np.maximum(h2, 0.0, out=h2)
        flat = h2.reshape(b, self.p, self.c2).transpose(0, 2, 1).reshape(b, -1)
        h3 = flat @ self.wf.T
        h3 += self.bf
        np.maximum(h3, 0.0, out=h3)
        q = h3 @ self.wo.T
        q += self.bo
        return q, (patches, h1, w2, h2, flat, h3)

    def q_values(self, states: np.ndarray) -> np.ndarray:
        return self.forward(states)[0]

    def gradient(self, acts: tuple[np.ndarray, ...], grad_q: np.ndarray) -> list[np.ndarray]:
        """d loss / d parameter (in :attr:`params` order) given ``grad_q`` = d loss / d Q."""
        patches, h1, w2, h2, flat, h3 = acts
        b = grad_q.shape[0]
        g_wo = grad_q.T @ h3
        g_bo = grad_q.sum(0)
        d3 = (grad_q @ self.wo) * (h3 > 0)
        g_wf = d3.T @ flat
        g_bf = d3.sum(0)
        d_flat = d3 @ self.wf  # (b, C2 * P), channel-major
        d2 = d_flat.reshape(b, self.c2, self.p).transpose(0, 2, 1).reshape(b * self.p, -1)
        d2 *= h2 > 0
        g_w2 = (d2.T @ h1.reshape(b * self.p, -1)).reshape(self.c2, self.k2, self.k2, -1)
        g_w2 = g_w2.transpose(0, 3, 1, 2)
        g_b2 = d2.sum(0)
        d1 = (d2 @ w2).reshape(-1, self.c1) * (h1 > 0)
        g_w1 = d1.T @ patches
        g_b1 = d1.sum(0)
        return [g_w1, g_b1, g_w2, g_b2, g_wf, g_bf, g_wo, g_bo]
