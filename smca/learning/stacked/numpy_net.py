"""N MADQRL networks in numpy, every operation the one :class:`NumpyQNetwork` makes.

Why it can be exact: numpy's ``matmul`` over a stack of matrices makes, for each
network, the BLAS call the single network makes on its own matrix (same shape, same
transposition), and the element-wise steps (bias, ReLU, masks, the SGD step) round
each element the same wherever it sits. So each network's outputs and gradients are
bit for bit the single learner's (``tests/learning/test_stacked_madqrl.py``), and only
Python's and numpy's per-call costs are shared by the N networks.

One product is not a BLAS call here: a weight gradient over a single experience
(batch 1, the paper's step) is an outer product, each element one rounding of
``a_i * b_j``, which a broadcast multiply gives exactly and several times faster than
the K = 1 matrix product (torch's multiply, several times faster than numpy's broadcast
on these shapes). Gradients are written into a buffer kept per number of networks (a
fresh 256 kB array a step costs page faults that dominate the step at this size) and
laid out as the weights, so that the SGD step is two passes over whole rows.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch

from smca.learning.madqrl import MADQRLConfig
from smca.learning.matmul_q import MatmulQNetwork
from smca.learning.stacked.layout import StackedParameters, activations_head

Arrays = list[np.ndarray]


def patch_index(config: MADQRLConfig) -> np.ndarray:
    """The flat input pixel of every (conv2 position, conv2 tap, conv1 tap), as the
    single networks gather them."""
    from smca.learning.madqrl import q_network

    return MatmulQNetwork(q_network(config), config.grid_side)._index.numpy()


class StackedNumpyNetwork:
    """The forward pass and gradient of N networks whose parameters are given per call
    as ``(N, *shape)`` numpy arrays in ``q_network`` order (views of the stacked rows)."""

    def __init__(self, config: MADQRLConfig) -> None:
        self.c1, self.c2 = config.conv1_channels, config.conv2_channels
        self.k1sq = config.conv1_kernel**2
        self.k2 = config.conv2_kernel
        self.p = config.conv_output_side**2
        self.index = patch_index(config)
        self._gradients: dict[int, StackedParameters] = {}

    def gradient_rows(self, shapes: Sequence[tuple[int, ...]], n: int) -> StackedParameters:
        """A gradient buffer of ``n`` networks laid out as their weights (aligned), kept
        per ``n``: the plain SGD step is then two element-wise passes over whole rows."""
        rows = self._gradients.get(n)
        if rows is None:
            rows = self._gradients[n] = StackedParameters(shapes, (n,))
        return rows

    def w2_matrix(self, w2: np.ndarray) -> np.ndarray:
        """conv2's weights with columns in patch (tap, channel) order: (N, C2, T * C1)."""
        return w2.transpose(0, 1, 3, 4, 2).reshape(w2.shape[0], self.c2, -1)

    def forward(self, params: Sequence[np.ndarray], states: np.ndarray) -> tuple[np.ndarray, tuple]:
        """Q-values (N, b, A) of flat ``states`` (N, b, side * side) and the activations."""
        w1, b1, w2, b2, wf, bf, wo, bo = params
        n, b = states.shape[:2]
        patches = states[:, :, self.index].reshape(n, -1, self.k1sq)
        h1 = patches @ w1.reshape(n, self.c1, -1).transpose(0, 2, 1)
        h1 += b1[:, None, :]
        np.maximum(h1, 0.0, out=h1)
        w2m = self.w2_matrix(w2)
        h2 = h1.reshape(n, b * self.p, -1) @ w2m.transpose(0, 2, 1)
        h2 += b2[:, None, :]
        np.maximum(h2, 0.0, out=h2)
        flat = h2.reshape(n, b, self.p, self.c2).transpose(0, 1, 3, 2).reshape(n, b, -1)
        h3 = flat @ wf.transpose(0, 2, 1)
        h3 += bf[:, None, :]
        np.maximum(h3, 0.0, out=h3)
        q = h3 @ wo.transpose(0, 2, 1)
        q += bo[:, None, :]
        return q, (patches, h1, w2m, h2, flat, h3)

    def head(self, acts: tuple, b: int) -> tuple:
        """The activations of the first ``b`` samples of each network (views)."""
        return activations_head(acts, b, self.p)

    def _weight_gradient(self, d: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
        """``d^T @ x`` per network into ``out``, (N, m, k) from (N, b, m) and (N, b, k)."""
        if d.shape[1] == 1:  # an outer product: one rounding per element, as BLAS at K = 1
            # torch's broadcast multiply rounds each element as numpy's and runs several
            # times faster on these shapes; it writes into the strided view in place
            torch.mul(
                torch.from_numpy(d.transpose(0, 2, 1)),
                torch.from_numpy(x),
                out=torch.from_numpy(out),
            )
        else:
            out[...] = d.transpose(0, 2, 1) @ x

    def gradient(
        self,
        params: Sequence[np.ndarray],
        acts: tuple,
        grad_q: np.ndarray,
        out: Arrays,
    ) -> Arrays:
        """d loss / d parameter of each network written into ``out`` (numpy views, in
        ``q_network`` order, shapes ``(N, *shape)``), given ``grad_q`` = d loss / d
        Q-values, (N, b, A); returns ``out``."""
        _, _, _, _, wf, _, wo, _ = params
        patches, h1, w2m, h2, flat, h3 = acts
        g_w1, g_b1, g_w2, g_b2, g_wf, g_bf, g_wo, g_bo = out
        n, b = grad_q.shape[:2]
        self._weight_gradient(grad_q, h3, g_wo)
        np.sum(grad_q, axis=1, out=g_bo)
        d3 = (grad_q @ wo) * (h3 > 0)
        self._weight_gradient(d3, flat, g_wf)
        np.sum(d3, axis=1, out=g_bf)
        d_flat = d3 @ wf  # (N, b, C2 * P), channel-major
        d2 = d_flat.reshape(n, b, self.c2, self.p).transpose(0, 1, 3, 2).reshape(n, b * self.p, -1)
        d2 *= h2 > 0
        w2_grad = (d2.transpose(0, 2, 1) @ h1.reshape(n, b * self.p, -1)).reshape(
            n, self.c2, self.k2, self.k2, -1
        )
        g_w2[...] = w2_grad.transpose(0, 1, 4, 2, 3)
        np.sum(d2, axis=1, out=g_b2)
        d1 = (d2 @ w2m).reshape(n, -1, self.c1) * (h1 > 0)
        g_w1[...] = (d1.transpose(0, 2, 1) @ patches).reshape(g_w1.shape)
        np.sum(d1, axis=1, out=g_b1)
        return out
