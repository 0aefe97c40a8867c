"""The reward of a robot in the classic world, for the RL adapters.

The default follows what a Fungus World robot is for: collect value and stay alive. Per
cycle and robot::

    reward = score_weight * score_gained
           + energy_weight * energy_change
           + survival_bonus * [alive after the cycle]
           - death_penalty * [died this cycle]

``score_gained`` is the value of the ore, golden ore or crystal entered this cycle and
``energy_change`` the cycle's net energy (fungus eaten minus metabolism and moves; at death
the energy left is lost). With the defaults an ore is worth +1, a standard fungus about
+0.8 (+10 energy less the cycle's 2), each cycle of walking -0.2, and dying -10.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from pydantic import ConfigDict, ValidationError

from fungus_world.errors import ConfigError
from fungus_world.loading import describe
from smca.finite import FiniteModel


class ClassicReward(FiniteModel):
    """Weights of the classic-world reward (see the module docstring for the formula)."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    score_weight: float = 1.0
    """Reward per unit of collected value (ore 1, crystal 3, golden ore 5 by default)."""
    energy_weight: float = 0.1
    """Reward per unit of energy gained (negative when energy is spent)."""
    survival_bonus: float = 0.0
    """Reward for each cycle the robot ends alive."""
    death_penalty: float = 10.0
    """Subtracted once, in the cycle the robot dies."""

    def __init__(self, /, **data: Any) -> None:
        try:
            super().__init__(**data)
        except ValidationError as exc:
            raise ConfigError(describe(exc)) from None

    @classmethod
    def coerce(cls, value: ClassicReward | Mapping[str, Any] | None) -> ClassicReward:
        """``value`` as a :class:`ClassicReward` (``None``: the defaults)."""
        if value is None:
            return cls()
        if isinstance(value, ClassicReward):
            return value
        if isinstance(value, Mapping):
            return cls(**value)
        raise TypeError(f"reward must be a ClassicReward or a mapping, not {type(value).__name__}")

    def __call__(
        self,
        score_gained: np.ndarray,
        energy_change: np.ndarray,
        alive: np.ndarray,
        died: np.ndarray,
    ) -> np.ndarray:
        """(k,) rewards from per-robot arrays of one cycle."""
        return (
            self.score_weight * np.asarray(score_gained, dtype=np.float64)
            + self.energy_weight * np.asarray(energy_change, dtype=np.float64)
            + self.survival_bonus * np.asarray(alive, dtype=np.float64)
            - self.death_penalty * np.asarray(died, dtype=np.float64)
        )
