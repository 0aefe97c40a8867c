"""Metacomprehension: noticing that the lower layers make no progress, and remedying it.

When the robot is stuck (its cell has not changed for ``stuck_limit`` cycles) or has
collected nothing for ``patience`` cycles while its energy fell, the current plan
is dropped (the BDI layer re-plans) and control is switched to ``remedy_controller``
for ``remedy_cycles`` cycles. Default numbers are ours.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

from smca.core import MindState, Percept, Proposal
from smca.core.tunable import Count, Cycles, Tunable
from smca.metacognition.monitor import MetacognitiveAgent, current_report

INTENTION_KEY = "intention"


class Metacomprehension(MetacognitiveAgent):
    """Remedial action: re-plan and switch the controller when nothing progresses."""

    tunable: ClassVar[tuple[str, ...]] = ("stuck_limit", "patience", "remedy_cycles")
    stuck_limit = Tunable(Cycles)
    patience = Tunable(Count)
    remedy_cycles = Tunable(Cycles)

    def __init__(
        self,
        name: str | None = None,
        *,
        stuck_limit: int = 4,
        patience: int = 60,
        remedy_cycles: int = 8,
        remedy_controller: str = "bdi_explore",
        dominates: Sequence[str] | None = None,
        **kw: Any,
    ) -> None:
        targets = ["affect_norms", remedy_controller] if dominates is None else dominates
        super().__init__(name, dominates=targets, **kw)
        self.stuck_limit = stuck_limit
        self.patience = patience
        self.remedy_cycles = remedy_cycles
        self.remedy_controller = remedy_controller
        self.reset()

    def reset(self) -> None:
        self._remedy_left = 0
        self._quiet = 0
        self._last_score: float | None = None
        self.remedies = 0

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        if self._last_score is None or percept.score > self._last_score:
            self._quiet = 0
        else:
            self._quiet += 1
        self._last_score = percept.score
        if self._remedy_left > 0:
            self._remedy_left -= 1
            return Proposal.select(
                self.remedy_controller, f"remedy continues ({self._remedy_left} cycles left)"
            )
        report = current_report(state)
        if report is None:
            return None
        if report.stuck_cycles >= self.stuck_limit:
            why = f"stuck for {report.stuck_cycles} cycles"
        elif report.full and self._quiet >= self.patience and report.energy_trend < 0:
            why = f"nothing collected for {self._quiet} cycles, {report}"
        else:
            return None
        dropped = state.memory.pop(INTENTION_KEY, None)
        self._remedy_left = self.remedy_cycles - 1
        self._quiet = 0
        self.remedies += 1
        plan = "; plan dropped, re-plan" if dropped is not None else ""
        return Proposal.select(
            self.remedy_controller, f"{why}{plan}: switch control to {self.remedy_controller}"
        )
