"""Per-robot, per-cycle records of a :class:`~fungus_world.hosting.Simulation`, as Mesa's
agent reporters keep per-agent values.

A robot reporter is a built-in name (:data:`ROBOT_FIELDS`: ``"energy"``, ``"position"``,
``"dominant"``, ...) or a function ``f(simulation, robot) -> value``. After every cycle
each robot that took part in it (alive at its start) gets one row: ``cycle``, ``robot``
and one value per reporter. Plain lists and dicts throughout; :meth:`RobotRecords.to_pandas`
gives a ``DataFrame`` indexed by ``(cycle, robot)`` where pandas is installed.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

if TYPE_CHECKING:
    import pandas

    from fungus_world.classic.world import FungusWorld, StepResult
    from smca.core.mind import Mind


class Simulation(Protocol):
    """What the records read of the simulation they keep (a
    :class:`~fungus_world.hosting.Simulation`): its world and its minds. Declared here,
    so that the records need nothing of the host that holds them."""

    @property
    def world(self) -> FungusWorld: ...

    @property
    def minds(self) -> Sequence[Mind]: ...


RobotReporter = Callable[[Simulation, int], Any]


def _array(read: Callable[[Any], np.ndarray], kind: Callable[[Any], Any]):
    """A built-in reporter over one of the world's per-robot arrays (read once a cycle)."""

    def values(simulation: Simulation, robots: Sequence[int]) -> list[Any]:
        array = read(simulation.world)
        return [kind(array[robot]) for robot in robots]

    return values


def _dominant(simulation: Simulation, robots: Sequence[int]) -> list[str | None]:
    out = []
    for robot in robots:
        trace = simulation.minds[robot].last_trace
        entry = None if trace is None else trace.dominant
        out.append(None if entry is None else f"{entry.level}:{entry.agent}")
    return out


def _position(world: Any) -> np.ndarray:
    return world.positions


ROBOT_FIELDS: dict[str, Callable[[Simulation, Sequence[int]], list[Any]]] = {
    "energy": _array(lambda w: w.energy, float),
    "position": _array(_position, lambda rc: (int(rc[0]), int(rc[1]))),
    "heading": _array(lambda w: w.heading, int),
    "alive": _array(lambda w: w.alive, bool),
    "diseased": _array(lambda w: w.diseased, bool),
    "score": _array(lambda w: w.score, float),
    "radius": _array(lambda w: w.radius, int),
    "dominant": _dominant,
}
"""Built-in robot reporters by name: energy and score after the cycle, position as
``(row, column)``, heading (the move code of the last attempted move), alive, diseased,
perception radius, and ``dominant``, the dominating agent of the robot's last decision
as ``"level:agent"`` (it reads the decision traces, so a simulation with it decides robot
by robot)."""

READS_TRACE = frozenset({"dominant"})
"""Built-in reporters that need the minds' decision traces."""


class RobotRecords(Sequence[dict[str, Any]]):
    """The rows collected so far, one per robot and cycle, in cycle then robot order."""

    def __init__(self, reporters: Mapping[str, str | RobotReporter] | None = None) -> None:
        self.reporters: dict[str, str | RobotReporter] = {}
        for name, reporter in (reporters or {}).items():
            if name in ("cycle", "robot"):
                raise ValueError(f"robot reporter {name!r}: the name is taken by the row's key")
            if isinstance(reporter, str):
                if reporter not in ROBOT_FIELDS:
                    raise ValueError(
                        f"robot reporter {name!r}: unknown field {reporter!r}; built in: "
                        f"{', '.join(ROBOT_FIELDS)}, or give a function (simulation, robot)"
                    )
            elif not callable(reporter):
                raise TypeError(
                    f"robot reporter {name!r} must be a field name or a function "
                    f"(simulation, robot) -> value, not {type(reporter).__name__}"
                )
            self.reporters[name] = reporter
        self.rows: list[dict[str, Any]] = []

    @property
    def reads_trace(self) -> bool:
        """Whether a reporter needs the minds' decision traces."""
        return any(isinstance(r, str) and r in READS_TRACE for r in self.reporters.values())

    def collect(self, simulation: Simulation, result: StepResult) -> None:
        """Add the rows of the cycle just run: the robots alive after it and those that
        died in it."""
        taking_part = np.flatnonzero(simulation.world.alive | result.died).tolist()
        columns = {}
        for name, reporter in self.reporters.items():
            if isinstance(reporter, str):
                columns[name] = ROBOT_FIELDS[reporter](simulation, taking_part)
            else:
                columns[name] = [reporter(simulation, robot) for robot in taking_part]
        for i, robot in enumerate(taking_part):
            row = {"cycle": result.cycle, "robot": robot}
            row.update((name, values[i]) for name, values in columns.items())
            self.rows.append(row)

    def of_robot(self, robot: int) -> list[dict[str, Any]]:
        """One robot's rows, cycle by cycle."""
        return [row for row in self.rows if row["robot"] == robot]

    def column(self, name: str) -> list[Any]:
        """One reporter's values, row by row."""
        return [row[name] for row in self.rows]

    def to_pandas(self) -> pandas.DataFrame:
        """The rows as a ``pandas.DataFrame`` indexed by ``(cycle, robot)``, as Mesa's
        ``get_agent_vars_dataframe`` (pandas is not a dependency: ``pip install pandas``)."""
        try:
            import pandas
        except ImportError as exc:
            raise ImportError("RobotRecords.to_pandas needs pandas: pip install pandas") from exc
        columns = ["cycle", "robot", *self.reporters]
        return pandas.DataFrame.from_records(self.rows, columns=columns).set_index(
            ["cycle", "robot"]
        )

    def __len__(self) -> int:
        return len(self.rows)

    def __getitem__(self, index):  # type: ignore[override]
        return self.rows[index]

    def __iter__(self) -> Iterator[dict[str, Any]]:
        return iter(self.rows)

    def __repr__(self) -> str:
        return f"RobotRecords({len(self.rows)} rows, reporters {list(self.reporters)})"
