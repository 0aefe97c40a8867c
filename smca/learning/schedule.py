"""How much a learner explores as it gains experience: an epsilon schedule."""

from __future__ import annotations

import math
from typing import Literal

from pydantic import ConfigDict, Field, model_validator

from smca.finite import FiniteModel


class EpsilonSchedule(FiniteModel):
    """Epsilon (probability of a uniformly random action) as a function of the step.

    ``start`` is held for ``warmup_steps`` steps, then epsilon moves to ``end`` over
    ``decay_steps`` steps and stays there. ``linear`` interpolates arithmetically,
    ``exponential`` geometrically (``start * (end / start) ** fraction``, so it also lands
    exactly on ``end``), ``constant`` always gives ``start``.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    start: float = Field(
        0.9, ge=0.0, le=1.0, description="Epsilon before and at the start of decay."
    )
    end: float = Field(0.1, ge=0.0, le=1.0, description="Epsilon once the decay is over.")
    decay_steps: int = Field(300, ge=0, description="Steps from start to end (0: jump to end).")
    warmup_steps: int = Field(0, ge=0, description="Steps that hold start before decay begins.")
    kind: Literal["linear", "exponential", "constant"] = Field(
        "linear", description="Shape of the decay; constant ignores end and the step counts."
    )

    @model_validator(mode="after")
    def _exponential_needs_positive_ends(self) -> EpsilonSchedule:
        if self.kind == "exponential" and (self.start <= 0.0 or self.end <= 0.0):
            raise ValueError("an exponential schedule needs start > 0 and end > 0")
        return self

    @classmethod
    def constant(cls, epsilon: float) -> EpsilonSchedule:
        """A schedule that always gives ``epsilon``."""
        return cls(start=epsilon, end=epsilon, kind="constant")

    def settled(self) -> tuple[int, float]:
        """(step, epsilon): from that step on :meth:`value` is that epsilon, so a learner
        past it need not evaluate the schedule."""
        if self.kind == "constant":
            return 0, self.start
        return self.warmup_steps + self.decay_steps, self.end

    def value(self, step: int) -> float:
        """Epsilon at ``step`` (0-based count of steps taken so far)."""
        if self.kind == "constant":
            return self.start
        elapsed = step - self.warmup_steps
        if elapsed < 0:
            return self.start
        if elapsed >= self.decay_steps:
            return self.end
        fraction = elapsed / self.decay_steps
        if self.kind == "linear":
            return self.start + (self.end - self.start) * fraction
        return self.start * math.exp(fraction * math.log(self.end / self.start))
