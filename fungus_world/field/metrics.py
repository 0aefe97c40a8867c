"""What a field run measured: task progress, radio traffic and every joule.

Efficiencies are ratios of sums (notes 3.1):

- ``radio_energy_efficiency`` = delivered bits / (transmit energy + the energy of the
  moves made for the link: repositioning steps, or the link moves the learners chose),
  bit/J: what the radio decisions spend (the tasks' own driving is not theirs);
- ``energy_efficiency`` = delivered bits / (transmit + all motion + work energy), the whole
  robots' bit/J (dominated by driving and work);
- the three energies apart: ``transmit_energy_j``, ``move_energy_j`` (for the link) and
  ``robot_energy_j`` (everything);
- ``delivery_ratio`` = messages delivered / messages created (a message never sent counts
  as not delivered); ``success_rate`` = successful / attempted transmissions.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np


@dataclass
class FieldMetrics:
    """Totals of one episode (or of several, summed with :meth:`merged`)."""

    slots: int = 0
    robots: int = 0
    cells_completed: dict[str, int] = field(default_factory=dict)
    """Task name -> cells on which it is done."""
    workable_cells: int = 0
    cells_finished: int = 0
    """Cells on which every task is done."""
    messages_created: int = 0
    messages_delivered: int = 0
    messages_pending: int = 0
    transmissions_attempted: int = 0
    transmissions_succeeded: int = 0
    power_level_sum: int = 0
    """Sum of the power levels of the attempted transmissions."""
    retries: int = 0
    """Attempts that resent a message whose earlier attempt failed."""
    delivered_bits: float = 0.0
    transmit_energy_j: float = 0.0
    motion_energy_j: float = 0.0
    work_energy_j: float = 0.0
    charged_energy_j: float = 0.0
    moves: int = 0
    link_moves: int = 0
    """Moves a learning layer chose for the link (filled in by the runner)."""
    link_motion_energy_j: float = 0.0
    """Their motion energy (part of ``motion_energy_j``)."""
    repositions: int = 0
    """Repositioning steps made (the receivers' link-scale moves, apart from task driving)."""
    reposition_energy_j: float = 0.0
    """Their motion energy (not part of ``motion_energy_j``)."""
    battery_mean_j: float = 0.0
    battery_min_j: float = 0.0
    stranded_robot_slots: int = 0
    """Robot-slots spent with an empty battery."""

    @property
    def tasks_total(self) -> int:
        return self.workable_cells * len(self.cells_completed)

    @property
    def pipeline_completion(self) -> float:
        """Share of (workable cell, task) pairs done."""
        total = self.tasks_total
        return sum(self.cells_completed.values()) / total if total else 0.0

    @property
    def move_energy_j(self) -> float:
        """The motion energy spent for the link: repositioning steps and the learners'
        link moves."""
        return self.reposition_energy_j + self.link_motion_energy_j

    @property
    def radio_energy_j(self) -> float:
        """Transmit energy + the energy of the moves made for the link."""
        return self.transmit_energy_j + self.move_energy_j

    @property
    def robot_energy_j(self) -> float:
        """Everything the batteries gave: transmit, all motion (task driving and
        repositioning), work."""
        return (
            self.transmit_energy_j
            + self.motion_energy_j
            + self.reposition_energy_j
            + self.work_energy_j
        )

    @property
    def radio_energy_efficiency(self) -> float:
        energy = self.radio_energy_j
        return self.delivered_bits / energy if energy > 0 else 0.0

    @property
    def energy_efficiency(self) -> float:
        energy = self.robot_energy_j
        return self.delivered_bits / energy if energy > 0 else 0.0

    @property
    def delivery_ratio(self) -> float:
        """Messages delivered / messages created (0 when none were created)."""
        n = self.messages_created
        return self.messages_delivered / n if n else 0.0

    @property
    def mean_power_level(self) -> float:
        """Mean power level (0..L) of the attempted transmissions (0 when none)."""
        n = self.transmissions_attempted
        return self.power_level_sum / n if n else 0.0

    @property
    def success_rate(self) -> float:
        """Successful transmissions / attempted transmissions."""
        n = self.transmissions_attempted
        return self.transmissions_succeeded / n if n else 0.0

    def summary(self) -> dict[str, Any]:
        """Plain numbers for tables and JSON."""
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "cells_completed":
                out.update({f"cells_completed.{k}": int(v) for k, v in value.items()})
            else:
                out[f.name] = value
        out.update(
            pipeline_completion=self.pipeline_completion,
            move_energy_j=self.move_energy_j,
            radio_energy_j=self.radio_energy_j,
            robot_energy_j=self.robot_energy_j,
            radio_energy_efficiency=self.radio_energy_efficiency,
            energy_efficiency=self.energy_efficiency,
            delivery_ratio=self.delivery_ratio,
            success_rate=self.success_rate,
            mean_power_level=self.mean_power_level,
        )
        return out

    @classmethod
    def merged(cls, parts: list[FieldMetrics]) -> FieldMetrics:
        """Sum of several episodes (battery figures averaged / minimised, progress summed)."""
        out = cls()
        if not parts:
            return out
        for f in fields(cls):
            values = [getattr(p, f.name) for p in parts]
            if f.name == "cells_completed":
                keys = list(values[0])
                setattr(out, f.name, {k: sum(v.get(k, 0) for v in values) for k in keys})
            elif f.name == "battery_mean_j":
                setattr(out, f.name, float(np.mean(values)))
            elif f.name == "battery_min_j":
                setattr(out, f.name, float(np.min(values)))
            elif f.name == "robots":
                setattr(out, f.name, values[0])
            else:
                setattr(out, f.name, sum(values))
        return out
