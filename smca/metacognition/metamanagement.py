"""Metamanagement: the mind tuning itself from what the monitor reports.

- The perception radius widens when resources in view are sparse (and, if
  ``dense_density`` is set, narrows back when they are dense: in a world that charges
  for perception, seeing less is cheaper).
- The metacontrol hunger threshold falls (eat earlier) when energy drops faster than
  ``falling_energy`` per cycle (moving and thinking alone cost about 2.2), and
  rises (collect longer) when energy is high and nothing is collected.
- The learner explores less while it collects and more when it is stuck.

Changes are made at most once per ``cooldown`` cycles. Default numbers are ours.
"""

from __future__ import annotations

from typing import Any, ClassVar

from smca.core import MindState, Percept, Proposal
from smca.core.tunable import Count, NonNegativeFloat, Tunable
from smca.metacognition.monitor import MetacognitiveAgent, MonitorReport, current_report


class Metamanagement(MetacognitiveAgent):
    """Tunes the perception radius, the affect-norm thresholds and the learner's epsilon."""

    tunable: ClassVar[tuple[str, ...]] = ("sparse_density", "dense_density", "cooldown")
    sparse_density = Tunable(NonNegativeFloat)
    dense_density = Tunable(NonNegativeFloat | None)
    cooldown = Tunable(Count)

    def __init__(
        self,
        name: str | None = None,
        *,
        sparse_density: float = 0.03,
        dense_density: float | None = None,
        min_radius: int = 2,
        max_radius: int = 5,
        cooldown: int = 10,
        falling_energy: float = -2.5,
        hunger_step: float = 0.05,
        hunger_bounds: tuple[float, float] = (0.3, 0.8),
        epsilon_bounds: tuple[float, float] = (0.01, 0.3),
        norms_agent: str = "affect_norms",
        learner_agent: str = "q_learner",
        **kw: Any,
    ) -> None:
        super().__init__(name, **kw)
        self.sparse_density = sparse_density
        self.dense_density = dense_density
        if self.dense_density is not None and self.dense_density <= self.sparse_density:
            raise ValueError("need 0 <= sparse_density < dense_density")
        if not 1 <= min_radius <= max_radius:
            raise ValueError("need 1 <= min_radius <= max_radius")
        self.min_radius, self.max_radius = min_radius, max_radius
        self.cooldown = cooldown
        self.falling_energy = falling_energy
        self.hunger_step = hunger_step
        self.hunger_bounds = hunger_bounds
        self.epsilon_bounds = epsilon_bounds
        self.norms_agent = norms_agent
        self.learner_agent = learner_agent
        self.reset()

    def reset(self) -> None:
        self._since = 0

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        self._since += 1
        report = current_report(state)
        if report is None or not report.full or self._since < self.cooldown:
            return None
        changes: dict[str, Any] = {}
        reasons: list[str] = []
        self._radius(percept, report, changes, reasons)
        self._hunger(percept, report, state, changes, reasons)
        self._exploration(report, state, changes, reasons)
        if not changes:
            return None
        self._since = 0
        return Proposal.tune("; ".join(reasons), changes)

    def _radius(self, percept: Percept, report: MonitorReport, changes, reasons) -> None:
        density = report.resource_density
        if density < self.sparse_density and percept.radius < self.max_radius:
            changes["body.perception_radius"] = percept.radius + 1
            reasons.append(
                f"resources sparse ({density:.3f} < {self.sparse_density} per cell): "
                f"widen perception to {percept.radius + 1}"
            )
        elif (
            self.dense_density is not None
            and density > self.dense_density
            and percept.radius > self.min_radius
        ):
            changes["body.perception_radius"] = percept.radius - 1
            reasons.append(
                f"resources dense ({density:.3f} > {self.dense_density} per cell): "
                f"narrow perception to {percept.radius - 1}"
            )

    def _hunger(self, percept, report: MonitorReport, state: MindState, changes, reasons) -> None:
        norms = state.agents.get(self.norms_agent)
        if norms is None or not hasattr(norms, "hunger_threshold"):
            return
        low, high = self.hunger_bounds
        current = norms.hunger_threshold
        if report.energy_trend < self.falling_energy and current > low:
            new = round(max(low, current - self.hunger_step), 4)
            changes[f"{self.norms_agent}.hunger_threshold"] = new
            reasons.append(f"energy falling {report.energy_trend:+.2f}/cycle: eat earlier ({new})")
        elif (
            percept.energy_fraction > 1 - current and report.collection_rate == 0 and current < high
        ):
            new = round(min(high, current + self.hunger_step), 4)
            changes[f"{self.norms_agent}.hunger_threshold"] = new
            reasons.append(f"well fed but collecting nothing: collect longer ({new})")

    def _exploration(self, report: MonitorReport, state: MindState, changes, reasons) -> None:
        learner = state.agents.get(self.learner_agent)
        if learner is None or not hasattr(learner, "epsilon"):
            return
        low, high = self.epsilon_bounds
        current = learner.epsilon
        if current is None:
            current = getattr(learner.learner, "current_epsilon", high)
        if report.collection_rate > 0 and current > low:
            new = round(max(low, current * 0.8), 4)
            changes[f"{self.learner_agent}.epsilon"] = new
            reasons.append(f"collecting: explore less (epsilon {new})")
        elif report.stuck_cycles > 0 and current < high:
            new = round(min(high, current * 1.5 + 0.01), 4)
            changes[f"{self.learner_agent}.epsilon"] = new
            reasons.append(f"stuck: explore more (epsilon {new})")
