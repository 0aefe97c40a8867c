"""The CNN of the paper's Q-function (paper silent on layers; from Han et al.'s
anti-jamming DQN): conv 20@3x3, ReLU; conv 40@2x2, ReLU; FC 180, ReLU; linear output."""

from __future__ import annotations

import torch
from torch import nn

from smca.learning.madqrl.config import MADQRLConfig


def q_network(config: MADQRLConfig) -> nn.Sequential:
    """The CNN: (batch, 1, side, side) state images -> (batch, n_actions) Q-values."""
    flat = config.conv2_channels * config.conv_output_side**2
    return nn.Sequential(
        nn.Conv2d(1, config.conv1_channels, config.conv1_kernel),
        nn.ReLU(),
        nn.Conv2d(config.conv1_channels, config.conv2_channels, config.conv2_kernel),
        nn.ReLU(),
        nn.Flatten(),
        nn.Linear(flat, config.hidden_units),
        nn.ReLU(),
        nn.Linear(config.hidden_units, config.n_actions),
    )


class ModuleKernels:
    """:func:`q_network`'s forward as the kernels its modules call, in their order and
    with their arguments (so the same floats), without ``nn.Module``'s per-call Python:
    at one state image a pass is a few small kernels, and the modules' calls cost about
    as much again. Holds the parameters' memory (detached: the optimiser and
    ``load_state_dict`` write it in place, so every call sees the current weights)."""

    def __init__(self, net: nn.Sequential) -> None:
        kinds = (nn.Conv2d, nn.ReLU, nn.Conv2d, nn.ReLU, nn.Flatten, nn.Linear, nn.ReLU, nn.Linear)
        layers = list(net)
        if len(layers) != len(kinds) or not all(
            type(m) is k for m, k in zip(layers, kinds, strict=True)
        ):
            raise ValueError("expects q_network's layers")
        conv1, _, conv2, _, flatten, fc, _, out = layers
        if any(c.padding_mode != "zeros" for c in (conv1, conv2)):
            raise ValueError("expects q_network's zero-padded convolutions")
        self.conv1, self.conv2 = (
            (c.weight.detach(), c.bias.detach(), c.stride, c.padding, c.dilation, c.groups)
            for c in (conv1, conv2)
        )
        self.fc, self.out = ((m.weight.detach(), m.bias.detach()) for m in (fc, out))
        self.flatten_dims = (flatten.start_dim, flatten.end_dim)

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        # ReLU in place on each fresh output: the same kernel and values as the module's
        h = torch.conv2d(x, *self.conv1).relu_()
        h = torch.conv2d(h, *self.conv2).relu_().flatten(*self.flatten_dims)
        h = nn.functional.linear(h, *self.fc).relu_()
        return nn.functional.linear(h, *self.out)


def tensor_bytes(tensors) -> int:
    """Bytes of the given tensors' elements."""
    return sum(t.numel() * t.element_size() for t in tensors)
