"""The CNN of the paper's Q-function (paper silent on layers; from Han et al.'s
anti-jamming DQN): conv 20@3x3, ReLU; conv 40@2x2, ReLU; FC 180, ReLU; linear output."""

from __future__ import annotations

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


def tensor_bytes(tensors) -> int:
    """Bytes of the given tensors' elements."""
    return sum(t.numel() * t.element_size() for t in tensors)
