"""What a run measured: per robot (life, energy, what it ate and collected) and per world.

The recorder accumulates into arrays over robots each cycle (cheap, vectorised);
:class:`WorldMetrics` is an immutable snapshot built on demand for tables and JSON.
Efficiency is collected value / available value, where available value is the
score of every scoring item placed at reset plus every one that respawned since.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from itertools import repeat
from types import MappingProxyType
from typing import Any

import numpy as np

from fungus_world.classic.cells import CellTable


@dataclass(frozen=True, eq=False)
class RunMetrics:
    """One robot's record over the cycles run so far.

    ``life_expectancy`` is the cycle of the robot's first death, or the cycles run while
    it lives. ``moves`` counts steps taken; ``failed_moves`` steps tried and refused (block,
    border or another robot). ``decision_cost`` is what its mind reported spending,
    charged or not. ``fungus_eaten`` holds the kinds that change energy,
    ``resources_collected`` those that score.
    """

    robot: int
    alive: bool
    life_expectancy: int
    deaths: int
    energy: float
    mean_energy: float
    energy_trace: np.ndarray | None
    consumed: Mapping[str, int]
    fungus_eaten: Mapping[str, int]
    bad_fungus_eaten: int
    cycles_diseased: int
    resources_collected: Mapping[str, int]
    score: float
    decision_cost: float
    moves: int
    failed_moves: int

    def as_dict(self) -> dict[str, Any]:
        """Plain values for JSON (the trace as a list)."""
        out: dict[str, Any] = {}
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if isinstance(value, np.ndarray):
                value = value.tolist()
            elif isinstance(value, Mapping):
                value = dict(value)
            out[name] = value
        return out


@dataclass(frozen=True, eq=False)
class WorldMetrics:
    """A snapshot of a run: every robot's record and the world's efficiency."""

    cycles: int
    robots: tuple[RunMetrics, ...]
    collected_value: float
    available_value: float
    energy_trace: np.ndarray | None
    """(cycles + 1, robots) energy at each cycle (row 0 is reset), or None when not recorded."""

    @property
    def efficiency(self) -> float:
        """Collected value / available value (0 when nothing scoring was ever placed)."""
        return self.collected_value / self.available_value if self.available_value else 0.0

    def summary(self) -> dict[str, float | int]:
        """Plain numbers for tables and JSON: world totals and means over robots."""
        robots = self.robots
        life = np.array([r.life_expectancy for r in robots], dtype=float)
        out: dict[str, float | int] = {
            "robots": len(robots),
            "cycles": self.cycles,
            "alive": sum(r.alive for r in robots),
            "deaths": sum(r.deaths for r in robots),
            "life_expectancy_mean": float(life.mean()),
            "life_expectancy_std": float(life.std()),
            "energy_final_mean": _mean(r.energy for r in robots),
            "energy_mean": _mean(r.mean_energy for r in robots),
            "score_mean": _mean(r.score for r in robots),
            "score_total": float(sum(r.score for r in robots)),
            "collected_value": float(self.collected_value),
            "available_value": float(self.available_value),
            "efficiency": float(self.efficiency),
            "decision_cost_mean": _mean(r.decision_cost for r in robots),
            "moves_mean": _mean(r.moves for r in robots),
            "failed_moves_mean": _mean(r.failed_moves for r in robots),
            "cycles_diseased_mean": _mean(r.cycles_diseased for r in robots),
        }
        for kind in robots[0].fungus_eaten if robots else ():
            out[f"eaten_{kind}_mean"] = _mean(r.fungus_eaten[kind] for r in robots)
        for kind in robots[0].resources_collected if robots else ():
            out[f"collected_{kind}_mean"] = _mean(r.resources_collected[kind] for r in robots)
        return out


_RUN_FIELDS = tuple(RunMetrics.__dataclass_fields__)


def _run_metrics(k: int, values: Any) -> tuple[RunMetrics, ...]:
    """``RunMetrics(*v)`` for each of the ``k`` tuples of ``values``, their fields filled
    at once in C loops: a frozen dataclass's ``__init__`` sets each field through
    ``object.__setattr__``, which at a thousand robots a snapshot is most of the
    snapshot's cost."""
    records = tuple(map(object.__new__, repeat(RunMetrics, k)))
    fields = map(zip, repeat(_RUN_FIELDS), values)
    deque(map(dict.update, map(vars, records), fields), maxlen=0)
    return records


def _mean(values: Any) -> float:
    array = np.fromiter(values, dtype=float)
    return float(array.mean()) if array.size else 0.0


class MetricsRecorder:
    """Accumulates a run's measurements in arrays over robots."""

    def __init__(
        self, table: CellTable, energy: np.ndarray, record_trace: bool, placed: np.ndarray
    ) -> None:
        """``energy``: the robots' start energy; ``placed``: items placed at reset, by code."""
        k = energy.size
        self.table = table
        self.cycles = 0
        self.consumed = np.zeros((k, len(table.names)), dtype=np.int64)
        self.score = np.zeros(k)
        self.decision_cost = np.zeros(k)
        self.moves = np.zeros(k, dtype=np.int64)
        self.failed_moves = np.zeros(k, dtype=np.int64)
        self.cycles_diseased = np.zeros(k, dtype=np.int64)
        self.deaths = np.zeros(k, dtype=np.int64)
        self.first_death = np.full(k, -1, dtype=np.int64)
        self.energy_sum = energy.astype(float).copy()
        self.energy_count = np.ones(k, dtype=np.int64)
        self.trace: list[np.ndarray] | None = [energy.copy()] if record_trace else None
        self._positive_score = np.where(table.score > 0, table.score, 0.0)
        self.available_value = self._value(placed)
        self.energy = energy.copy()
        self.alive = np.ones(k, dtype=bool)

    def _value(self, counts_by_code: np.ndarray) -> float:
        return float((counts_by_code * self._positive_score).sum())

    def entered(self, robots: np.ndarray, codes: np.ndarray) -> None:
        """``robots`` (distinct) entered cells holding ``codes`` this cycle."""
        self.consumed[robots, codes] += 1
        self.score[robots] += self.table.score[codes]

    def respawned(self, codes: np.ndarray) -> None:
        self.available_value += float(self._positive_score[codes].sum())

    def withdrawn(self, codes: np.ndarray) -> None:
        """Items taken off the grid uncollected (a shift found no room to move them)."""
        self.available_value -= float(self._positive_score[codes].sum())

    def cycle(
        self,
        *,
        energy: np.ndarray,
        alive: np.ndarray,
        was_alive: np.ndarray,
        diseased: np.ndarray,
        moved: np.ndarray,
        failed: np.ndarray,
        decision_cost: np.ndarray,
        died: np.ndarray,
    ) -> None:
        """Close one cycle; masks are over all robots."""
        self.cycles += 1
        self.moves += moved
        self.failed_moves += failed
        self.decision_cost += np.where(was_alive, decision_cost, 0.0)
        self.cycles_diseased += was_alive & diseased
        self.deaths += died
        self.first_death[died & (self.first_death < 0)] = self.cycles
        self.energy_sum += np.where(alive, energy, 0.0)
        self.energy_count += alive
        if self.trace is not None:
            self.trace.append(energy.copy())
        np.copyto(self.energy, energy)  # in place: a stack of worlds shares these arrays
        np.copyto(self.alive, alive)

    def _mappings(self, kinds: tuple[str, ...], legend: Mapping[str, int]) -> list[Mapping]:
        """Per robot, a read-only ``kind -> items consumed`` of ``kinds``, in their order."""
        rows = self.consumed[:, [legend[kind] for kind in kinds]].tolist()
        return list(map(MappingProxyType, map(dict, map(zip, repeat(kinds), rows))))

    def snapshot(self) -> WorldMetrics:
        table = self.table
        fungus = table.names_where(table.consumable & (table.energy_delta != 0))
        bad = np.flatnonzero(table.consumable & table.diseases)
        scoring = np.flatnonzero(table.consumable & (table.score > 0))
        resources = table.names_where(table.consumable & (table.score > 0))
        kinds = table.names_where(table.consumable)
        trace = None
        if self.trace is not None:
            trace = np.stack(self.trace)
            trace.setflags(write=False)
        life = np.where(self.first_death >= 0, self.first_death, self.cycles)
        k = life.size
        legend = table.legend
        # Whole arrays to Python numbers at once and every robot's record made in loops
        # that run in C: the same values, without a numpy scalar or a Python loop step
        # per field and robot (a run of a thousand robots makes a thousand records).
        traces = repeat(None, k) if trace is None else trace.T
        robots = _run_metrics(
            k,
            zip(
                range(k),
                self.alive.tolist(),
                life.tolist(),
                self.deaths.tolist(),
                self.energy.astype(float).tolist(),
                (self.energy_sum / self.energy_count).tolist(),
                traces,
                self._mappings(kinds, legend),
                self._mappings(fungus, legend),
                self.consumed[:, bad].sum(axis=1).tolist(),
                self.cycles_diseased.tolist(),
                self._mappings(resources, legend),
                self.score.astype(float).tolist(),
                self.decision_cost.astype(float).tolist(),
                self.moves.tolist(),
                self.failed_moves.tolist(),
                strict=True,
            ),
        )
        collected = float((self.consumed[:, scoring] * table.score[scoring]).sum())
        return WorldMetrics(
            cycles=self.cycles,
            robots=robots,
            collected_value=collected,
            available_value=self.available_value,
            energy_trace=trace,
        )
