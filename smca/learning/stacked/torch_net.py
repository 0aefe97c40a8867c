"""N MADQRL networks as batched torch matrix products, each the product
:class:`~smca.learning.matmul_q.MatmulQNetwork` makes for one network.

``baddbmm``/``bmm`` over a stack make the BLAS call of ``addmm``/``mm`` on each
network's matrices, so on a CPU each network's Q-values and gradient are bit for bit
those of its single learner's matmul evaluator (checked by
``tests/learning/test_stacked_madqrl.py``); the per-call cost of torch's dispatch is
paid once for the N networks. On a GPU the same code runs as batched kernels (equal to
the CPU's to float rounding, not bit for bit).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import Tensor

from smca.learning.matmul_q import _relu_grad
from smca.learning.stacked.numpy_net import patch_index


class StackedTorchNetwork:
    """Forward pass and written-out gradient of N networks whose parameters are given
    per call as ``(N, *shape)`` tensors in ``q_network`` order."""

    def __init__(self, config, device: torch.device | str = "cpu") -> None:
        self.c1, self.c2 = config.conv1_channels, config.conv2_channels
        self.k1sq = config.conv1_kernel**2
        self.k2 = config.conv2_kernel
        self.p = config.conv_output_side**2
        self.index = torch.from_numpy(patch_index(config)).to(device)

    @torch.no_grad()
    def forward(self, params: Sequence[Tensor], states: Tensor) -> tuple[Tensor, tuple]:
        """Q-values (N, b, A) of ``states`` (N, b, side * side) and the activations."""
        w1, b1, w2, b2, wf, bf, wo, bo = params
        n, b = states.shape[:2]
        pixels = torch.index_select(states.reshape(n, b, -1), 2, self.index)
        patches = pixels.view(n, -1, self.k1sq)
        h1 = torch.baddbmm(b1.unsqueeze(1), patches, w1.reshape(n, self.c1, -1).transpose(1, 2))
        h1.relu_()
        w2m = w2.permute(0, 1, 3, 4, 2).reshape(n, self.c2, -1)
        h2 = torch.baddbmm(b2.unsqueeze(1), h1.view(n, -1, w2m.shape[2]), w2m.transpose(1, 2))
        h2.relu_()
        flat = h2.view(n, b, -1, self.c2).transpose(2, 3).reshape(n, b, -1)
        h3 = torch.baddbmm(bf.unsqueeze(1), flat, wf.transpose(1, 2)).relu_()
        q = torch.baddbmm(bo.unsqueeze(1), h3, wo.transpose(1, 2))
        return q, (patches, h1, w2m, h2, flat, h3)

    def head(self, acts: tuple, b: int) -> tuple:
        """The activations of the first ``b`` samples of each network (views)."""
        patches, h1, w2m, h2, flat, h3 = acts
        rows = b * self.p
        taps = h1.shape[1] // h2.shape[1]
        return (
            patches[:, : rows * taps],
            h1[:, : rows * taps],
            w2m,
            h2[:, :rows],
            flat[:, :b],
            h3[:, :b],
        )

    @torch.no_grad()
    def backward(
        self, params: Sequence[Tensor], acts: tuple, grad_q: Tensor, grads: Sequence[Tensor]
    ) -> None:
        """Write d loss / d parameter of each network into ``grads`` (``(N, *shape)``
        views, ``q_network`` order), given ``grad_q`` = d loss / d Q-values (N, b, A)."""
        _, _, _, _, wf, _, wo, _ = params
        g1w, g1b, g2w, g2b, gfw, gfb, gow, gob = grads
        patches, h1, w2m, h2, flat, h3 = acts
        n, b = grad_q.shape[:2]
        p = self.p

        gow.copy_(torch.bmm(grad_q.transpose(1, 2), h3))
        gob.copy_(grad_q.sum(1))
        d3 = _relu_grad(torch.bmm(grad_q, wo), h3)

        gfw.copy_(torch.bmm(d3.transpose(1, 2), flat))
        gfb.copy_(d3.sum(1))
        d_flat = torch.bmm(d3, wf)  # (N, b, C2 * P), channel-major
        d_h2 = d_flat.view(n, b, self.c2, p).transpose(2, 3).reshape(n, b * p, -1)
        d2 = _relu_grad(d_h2, h2)

        d_w2 = torch.bmm(d2.transpose(1, 2), h1.reshape(n, b * p, -1))
        g2w.copy_(d_w2.view(n, self.c2, self.k2, self.k2, -1).permute(0, 1, 4, 2, 3))
        g2b.copy_(d2.sum(1))
        d1 = _relu_grad(torch.bmm(d2, w2m).view(n, -1, self.c1), h1)

        g1w.copy_(torch.bmm(d1.transpose(1, 2), patches).view_as(g1w))
        g1b.copy_(d1.sum(1))
