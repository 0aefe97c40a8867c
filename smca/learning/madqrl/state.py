"""What the update backends and the checkpoint read and write of a MADQRL learner.

:class:`~smca.learning.madqrl.learner.MADQRLLearner` builds its backend and calls the
checkpoint functions, so they name the learner by this protocol rather than import it:
the parts they touch, and nothing else.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
import torch
from torch import nn

from smca.learning.madqrl.config import MADQRLConfig
from smca.learning.replay import ReplayMemory


class LearnerState(Protocol):
    """A MADQRL learner's state as its backends and checkpoints see it."""

    config: MADQRLConfig
    n_actions: int
    online: nn.Module
    target: nn.Module | None
    online_params: list[nn.Parameter]
    replay: ReplayMemory
    history: np.ndarray
    rng: np.random.Generator
    steps: int
    learn_slots: int
    epsilon: float | None

    @property
    def optimizer(self) -> torch.optim.Optimizer: ...

    @property
    def learning_rate(self) -> float: ...
