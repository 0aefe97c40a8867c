"""ModuleKernels gives the modules' Q-values bit for bit, and refuses other networks."""

import pytest
import torch
from torch import nn

from smca.learning.madqrl import MADQRLConfig
from smca.learning.madqrl.network import ModuleKernels, q_network


@pytest.mark.parametrize(
    "settings", [{}, {"conv1_channels": 7, "hidden_units": 33, "n_actions": 4}]
)
def test_the_kernels_give_the_modules_bits(settings):
    config = MADQRLConfig(**{"n_actions": 9, **settings})
    torch.manual_seed(3)
    net = q_network(config)
    kernels = ModuleKernels(net)
    side = config.grid_side
    with torch.no_grad():
        for batch in (1, 5):
            x = torch.rand(batch, 1, side, side)
            assert torch.equal(kernels(x), net(x))
        net[5].weight.mul_(-1.5)  # read at every call: a changed weight is seen
        x = torch.rand(1, 1, side, side)
        assert torch.equal(kernels(x), net(x))
    assert not kernels(x).requires_grad  # detached weights: no graph without no_grad


def test_other_networks_are_refused():
    net = q_network(MADQRLConfig(n_actions=3))
    with pytest.raises(ValueError, match="layers"):
        ModuleKernels(nn.Sequential(*list(net)[:-1]))
    layers = list(net)
    layers[1] = nn.Tanh()
    with pytest.raises(ValueError, match="layers"):
        ModuleKernels(nn.Sequential(*layers))
