"""Watching the lower layers over a window of cycles (the B-brain watching the A-brain).

Every cycle the monitor records energy, score, health, position and how many items are
in view; its report gives the energy trend (energy per cycle, least squares), the
collection rate (score per cycle), bad fungus eaten (falls ill), cycles stuck (no
change of cell) and how dense resources are in view, over the last ``window`` cycles.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Annotated, Any, ClassVar

import numpy as np
from pydantic import Field, Strict

from smca.core import Agent, MindState, Percept, Proposal
from smca.core.tunable import MAX_WINDOW, Tunable

REPORT_KEY = "monitor_report"
RESOURCE_KINDS: tuple[str, ...] = (
    "standard_fungus",
    "small_fungus",
    "ore",
    "golden_ore",
    "crystal",
    "medicine",
)


class MetacognitiveAgent(Agent):
    """Base of the metacognition layer's agents."""

    level: ClassVar[str] = "metacognition"


@dataclass(frozen=True, slots=True)
class MonitorReport:
    cycles: int
    energy_trend: float
    collection_rate: float
    bad_fungus_eaten: int
    stuck_cycles: int
    resource_density: float

    @property
    def full(self) -> bool:
        return self.cycles > 0

    def __str__(self) -> str:
        return (
            f"over {self.cycles} cycles: energy {self.energy_trend:+.2f}/cycle, "
            f"collecting {self.collection_rate:.2f}/cycle, bad fungus {self.bad_fungus_eaten}, "
            f"stuck {self.stuck_cycles}, {self.resource_density:.3f} items per cell in view"
        )


_ROW_BYTES = 320
"""Bytes one observation of the window takes in CPython (280 measured, with room)."""


class Monitor(MetacognitiveAgent):
    """Keeps the window of observations and writes a :class:`MonitorReport` each cycle.

    It never acts; the strategies read its report from ``state.memory``.
    """

    tunable: ClassVar[tuple[str, ...]] = ("window",)
    window = Tunable(Annotated[int, Strict(), Field(ge=2, le=MAX_WINDOW)])

    def __init__(
        self,
        name: str | None = None,
        *,
        window: int = 25,
        resource_kinds: Sequence[str] = RESOURCE_KINDS,
        **kw: Any,
    ) -> None:
        super().__init__(name, **kw)
        self.window = window
        self.resource_kinds = tuple(resource_kinds)
        self.reset()

    def memory_estimate(self, rows: int, cols: int) -> dict[str, int]:
        """Bytes the window of observations grows to (``window`` rows of a robot's
        energy, score, health, position and density), by the parameter that sizes it."""
        return {"window": self.window * _ROW_BYTES}

    def reset(self) -> None:
        self._rows: deque[tuple[float, float, bool, tuple[int, int], float]] = deque()
        self._stuck = 0

    def perceive(self, percept: Percept, state: MindState) -> None:
        if self._rows and self._rows[-1][3] == percept.position:
            self._stuck += 1
        else:
            self._stuck = 0
        items = sum(percept.count(kind) for kind in self.resource_kinds)
        density = items / percept.window.size
        self._rows.append(
            (percept.energy, percept.score, percept.diseased, percept.position, density)
        )
        while len(self._rows) > self.window:
            self._rows.popleft()
        state.memory[REPORT_KEY] = self.report()

    def report(self) -> MonitorReport:
        rows = list(self._rows)
        if len(rows) < self.window:
            return MonitorReport(0, 0.0, 0.0, 0, self._stuck, 0.0)
        trend = _slope([r[0] for r in rows])
        rate = (rows[-1][1] - rows[0][1]) / (len(rows) - 1)
        onsets = sum(1 for a, b in zip(rows, rows[1:], strict=False) if b[2] and not a[2])
        density = float(np.mean([r[4] for r in rows]))
        return MonitorReport(len(rows), trend, rate, onsets, self._stuck, density)

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        return None


def _slope(values: Sequence[float]) -> float:
    """Least-squares slope of ``values`` against 0, 1, 2, ... (per cycle)."""
    n = len(values)
    mean_x = (n - 1) / 2.0
    mean_y = sum(values) / n
    spread = sum((i - mean_x) ** 2 for i in range(n))
    return sum((i - mean_x) * (v - mean_y) for i, v in enumerate(values)) / spread


def current_report(state: MindState) -> MonitorReport | None:
    return state.memory.get(REPORT_KEY)
