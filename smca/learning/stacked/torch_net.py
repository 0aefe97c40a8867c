"""N MADQRL networks as torch matrix products, each the product
:class:`~smca.learning.matmul_q.MatmulQNetwork` makes for one network.

Every element-wise step (bias, ReLU and its gradient, reshapes, reductions over the
batch) runs once over the stack. The matrix products run as one ``bmm``/``baddbmm``
over the stack (``products="batched"``), or as each network's own ``mm``/``addmm``
(``products="per_network"``). Only the second is bit for bit the single learner's on a
CPU: MKL's batched products use other kernels than its single ones for some shapes (a
few output columns, e.g. the Q-value layer), so the sums round differently. On a GPU
the batched products run as batched kernels (equal to the CPU's to float rounding).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import Tensor

from smca.learning.matmul_q import _relu_grad
from smca.learning.stacked.layout import activations_head
from smca.learning.stacked.numpy_net import patch_index


def _own(x: Tensor) -> Tensor:
    """``x`` where a tensor of its own would lie: MKL rounds some small products by
    where their operands start, and the single network's operands are fresh tensors."""
    return x if x.data_ptr() % 64 == 0 else x.clone()


class StackedTorchNetwork:
    """Forward pass and written-out gradient of N networks whose parameters are given
    per call as ``(N, *shape)`` tensors in ``q_network`` order."""

    def __init__(
        self, config, device: torch.device | str = "cpu", products: str = "per_network"
    ) -> None:
        if products not in ("per_network", "batched"):
            raise ValueError(f"products must be 'per_network' or 'batched', got {products!r}")
        self.per_network = products == "per_network"
        self.c1, self.c2 = config.conv1_channels, config.conv2_channels
        self.k1sq = config.conv1_kernel**2
        self.k2 = config.conv2_kernel
        self.p = config.conv_output_side**2
        self.index = torch.from_numpy(patch_index(config)).to(device)

    def _mm(self, a: Tensor, b: Tensor, out: Tensor | None = None) -> Tensor | None:
        """``a @ b`` per network (into ``out``, (N, rows, cols) views, if given)."""
        if not self.per_network:
            if out is None:
                return torch.bmm(a, b)
            out.copy_(torch.bmm(a, b))
            return None
        if out is None:
            return torch.stack([torch.mm(_own(x), y) for x, y in zip(a, b, strict=True)])
        for x, y, z in zip(a, b, out, strict=True):
            torch.mm(_own(x), y, out=z)
        return None

    def _addmm(self, bias: Tensor, a: Tensor, b: Tensor) -> Tensor:
        """``bias + a @ b`` per network, bias (N, cols)."""
        if not self.per_network:
            return torch.baddbmm(bias.unsqueeze(1), a, b)
        return torch.stack([torch.addmm(c, _own(x), y) for c, x, y in zip(bias, a, b, strict=True)])

    @torch.no_grad()
    def forward(self, params: Sequence[Tensor], states: Tensor) -> tuple[Tensor, tuple]:
        """Q-values (N, b, A) of ``states`` (N, b, side * side) and the activations."""
        w1, b1, w2, b2, wf, bf, wo, bo = params
        n, b = states.shape[:2]
        pixels = torch.index_select(states.reshape(n, b, -1), 2, self.index)
        patches = pixels.view(n, -1, self.k1sq)
        h1 = self._addmm(b1, patches, w1.reshape(n, self.c1, -1).transpose(1, 2))
        h1.relu_()
        w2m = w2.permute(0, 1, 3, 4, 2).reshape(n, self.c2, -1)
        h2 = self._addmm(b2, h1.view(n, -1, w2m.shape[2]), w2m.transpose(1, 2))
        h2.relu_()
        flat = h2.view(n, b, -1, self.c2).transpose(2, 3).reshape(n, b, -1)
        h3 = self._addmm(bf, flat, wf.transpose(1, 2)).relu_()
        q = self._addmm(bo, h3, wo.transpose(1, 2))
        return q, (patches, h1, w2m, h2, flat, h3)

    def head(self, acts: tuple, b: int) -> tuple:
        """The activations of the first ``b`` samples of each network (views)."""
        return activations_head(acts, b, self.p)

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

        self._mm(grad_q.transpose(1, 2), h3, out=gow)
        _sum_rows(grad_q, gob)
        d3 = _relu_grad(self._mm(grad_q, wo), h3)

        self._mm(d3.transpose(1, 2), flat, out=gfw)
        _sum_rows(d3, gfb)
        d_flat = self._mm(d3, wf)  # (N, b, C2 * P), channel-major
        d_h2 = d_flat.view(n, b, self.c2, p).transpose(2, 3).reshape(n, b * p, -1)
        d2 = _relu_grad(d_h2, h2)

        d_w2 = self._mm(d2.transpose(1, 2), h1.reshape(n, b * p, -1))
        g2w.copy_(d_w2.view(n, self.c2, self.k2, self.k2, -1).permute(0, 1, 4, 2, 3))
        _sum_rows(d2, g2b)
        d1 = _relu_grad(self._mm(d2, w2m).view(n, -1, self.c1), h1)

        self._mm(d1.transpose(1, 2), patches, out=g1w.view(n, self.c1, -1))
        _sum_rows(d1, g1b)


def _sum_rows(x: Tensor, out: Tensor) -> None:
    """Each network's sum over its batch rows, into its ``out`` row."""
    for rows, target in zip(x, out, strict=True):
        torch.sum(rows, 0, out=target)
