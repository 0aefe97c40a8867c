"""S copies of the MADQRL CNN's parameters as one flat row per network.

Why one flat row: each network's weights and biases then lie in one contiguous run of
memory, in :func:`~smca.learning.madqrl.q_network`'s parameter order, exactly as a
single :class:`~smca.learning.madqrl.MADQRLLearner` keeps its flat gradient. A gradient
norm is then one row reduction, a target sync one row copy, and every parameter is a
view ``(S, *shape)`` of the rows that a batched product reads without a copy. The
views of one network (``row(i)``) are contiguous tensors of the single network's
shapes, which is what the single learner's optimiser and modules take.

Weights are laid out ``aligned``: each parameter starts on a 64-byte boundary, as a
tensor of its own does. MKL's small matrix products can round differently when an
operand starts elsewhere, so a network whose weights sat at an odd offset would not be
bit for bit its single learner's. Gradients keep the single learner's packed layout (one
flat run, no gaps: ``aligned=False``), so that a norm over a row's first ``count``
numbers is the norm over its flat gradient, and a product written into a gradient view
lands where it lands in the single learner's buffer.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch

from smca.learning.madqrl import MADQRLConfig

_ALIGN = 16  # float32 numbers in 64 bytes


def parameter_shapes(config: MADQRLConfig) -> list[tuple[int, ...]]:
    """Shapes of conv1 weight/bias, conv2 weight/bias, FC weight/bias, output weight/bias."""
    c1, c2 = config.conv1_channels, config.conv2_channels
    k1, k2 = config.conv1_kernel, config.conv2_kernel
    flat = c2 * config.conv_output_side**2
    return [
        (c1, 1, k1, k1),
        (c1,),
        (c2, c1, k2, k2),
        (c2,),
        (config.hidden_units, flat),
        (config.hidden_units,),
        (config.n_actions, config.hidden_units),
        (config.n_actions,),
    ]


class StackedParameters:
    """``lead`` x P float32 numbers (P: one network's parameter count) and the views of
    each parameter over them, ``(*lead, *shape)``."""

    def __init__(
        self,
        shapes: Sequence[tuple[int, ...]],
        lead: tuple[int, ...],
        device: torch.device | str = "cpu",
        data: torch.Tensor | None = None,
        aligned: bool = True,
    ) -> None:
        self.shapes = [tuple(s) for s in shapes]
        sizes = [math.prod(s) for s in self.shapes]
        self.count = sum(sizes)  # numbers of one network
        self.aligned = aligned
        starts, end = [], 0
        for size in sizes:
            if aligned:
                end = -(-end // _ALIGN) * _ALIGN
            starts.append(end)
            end += size
        # rows start on 64-byte boundaries either way, so that row i's views lie as a
        # single network's own tensors (aligned) or its flat buffer (packed) would
        self.size = -(-end // _ALIGN) * _ALIGN  # row length
        if data is None:
            data = torch.zeros((*lead, self.size), dtype=torch.float32, device=device)
        if tuple(data.shape) != (*lead, self.size):
            raise ValueError(f"parameter rows of shape {tuple(data.shape)}, expected {lead}")
        self.flat = data
        self._numpy: list | None = None
        self._networks: StackedParameters | None = None
        self.views: list[torch.Tensor] = [
            data[..., start : start + size].view(*lead, *shape)
            for shape, start, size in zip(self.shapes, starts, sizes, strict=True)
        ]

    def row(self, *index: int) -> list[torch.Tensor]:
        """The parameters of one network, contiguous, in the single network's shapes."""
        return [view[index] for view in self.views]

    def sub(self, *index: int) -> StackedParameters:
        """The parameters of the networks under ``index`` (views, no copies)."""
        part = self.flat[index]
        return StackedParameters(
            self.shapes, tuple(part.shape[:-1]), data=part, aligned=self.aligned
        )

    def networks(self) -> StackedParameters:
        """All the networks of a many-dimensional lead as one stack (views; made once)."""
        if self._networks is None:
            flat = self.flat.reshape(-1, self.size)
            lead = (flat.shape[0],)
            self._networks = StackedParameters(self.shapes, lead, data=flat, aligned=self.aligned)
        return self._networks

    def numpy(self) -> list:
        """The views as numpy arrays sharing the memory (CPU only; made once)."""
        if self._numpy is None:
            self._numpy = [view.numpy() for view in self.views]
        return self._numpy


def activations_head(acts: tuple, b: int, positions: int) -> tuple:
    """The first ``b`` samples of each network of a stacked forward pass's activations
    ``(patches, h1, w2m, h2, flat, h3)`` (numpy arrays or tensors, sample-major along
    axis 1; ``positions`` is conv2's output positions P), as views."""
    patches, h1, w2m, h2, flat, h3 = acts
    rows = b * positions
    taps = h1.shape[1] // h2.shape[1]
    return (
        patches[:, : rows * taps],
        h1[:, : rows * taps],
        w2m,
        h2[:, :rows],
        flat[:, :b],
        h3[:, :b],
    )
