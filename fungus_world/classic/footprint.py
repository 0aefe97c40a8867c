"""How much memory a classic world config asks for, estimated before anything is allocated.

Measured on this code (a process holding smca, numpy and torch; ``--cycles 3``), the
estimate is an upper bound of the peak a world adds with a reactive mind per robot:

- the grid, about 20 bytes a cell (cell codes, the placement's temporaries at reset),
  plus 5 bytes a cell of the grid padded by ``max_radius`` on every side (int8 codes and
  int32 occupancy), which dominates a narrow grid (30,000,000 x 1 pads to 11 columns);
  counted as 32 and 8 bytes;
- a robot, about 21 KiB at the default radius (its rows in the world's and the metrics'
  arrays, the mind's agents and state; measured at 5000 robots), counted as 32 KiB, plus
  64 bytes per cell of its largest perception window (the percept and the path map the
  seekers build over it);
- the seekers' neighbour table, about 0.9 KiB a window cell per window size in use
  (``radius = 300`` adds 330 MiB with one robot), counted as 1 KiB a cell for each of
  the largest 16 sizes between ``min_radius`` and ``max_radius`` (the table cache holds 16).

Bigger minds cost more per robot (a metacognition mind about ten times as much; a BDI
mind's planning grid is added by :func:`minds_parts`) and the energy trace grows by a
float per robot and cycle as the run goes, so it bounds the world at its start, meant to
refuse a typo (``size = 30000``, ``radius = 1000``) before it takes the machine.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

CELL_BYTES = 32
"""Bytes per grid cell."""
PADDED_CELL_BYTES = 8
"""Bytes per cell of the grid padded by the largest radius on every side."""
ROBOT_BYTES = 32 * 1024
"""Bytes per robot, with a hosted mind of the standard reactive agents."""
WINDOW_ROBOT_BYTES = 64
"""Bytes per robot and cell of its largest perception window."""
WINDOW_TABLE_BYTES = 1024
"""Bytes per window cell of the seekers' neighbour table, for each window size."""
WINDOW_TABLES = 16
"""Window sizes whose neighbour tables are kept at once."""


def window_cells(radius: int) -> int:
    return (2 * radius + 1) ** 2


def estimated_parts(config: Any) -> dict[str, int]:
    """Estimated bytes by the field that asks for them: the grid (``size``, or ``height``
    and ``width``), the robots and the perception radius (``max_radius``)."""
    grid = "size" if config.height is None and config.width is None else "height and width"
    pad = max(config.max_radius, 1)
    padded = (config.rows + 2 * pad) * (config.cols + 2 * pad)
    largest = window_cells(config.max_radius)
    sizes = range(
        max(config.min_radius, config.max_radius - WINDOW_TABLES + 1), config.max_radius + 1
    )
    return {
        grid: config.rows * config.cols * CELL_BYTES + padded * PADDED_CELL_BYTES,
        "robots": config.robots * (ROBOT_BYTES + largest * WINDOW_ROBOT_BYTES),
        "max_radius": sum(window_cells(r) for r in sizes) * WINDOW_TABLE_BYTES,
    }


def estimated_bytes(config: Any) -> int:
    """Estimated bytes of a world of ``config`` hosting a reactive mind per robot."""
    return sum(estimated_parts(config).values())


def minds_parts(minds: Sequence[Any], rows: int, cols: int) -> dict[str, int]:
    """What the minds' own settings add, by setting (``margin``: a BDI mind's planning
    grid): each agent whose class has a ``memory_estimate(rows, cols)`` names its parts;
    agents of one mind that share a structure (the BDI society's one planner) count it
    once. Classes are looked up once, not each of a sweep's thousand minds' agents."""
    parts: dict[str, int] = {}
    classes: set[type] = set()
    estimating: set[type] = set()
    for mind in minds:
        agents = mind.agents()
        kinds = set(map(type, agents))
        for kind in kinds - classes:
            classes.add(kind)
            if callable(getattr(kind, "memory_estimate", None)):
                estimating.add(kind)
        if kinds.isdisjoint(estimating):
            continue
        mine: dict[str, int] = {}
        for agent in agents:
            if type(agent) in estimating:
                for name, count in agent.memory_estimate(rows, cols).items():
                    mine[name] = max(mine.get(name, 0), int(count))
        for name, count in mine.items():
            parts[name] = parts.get(name, 0) + count
    return parts


def check_minds_fit(config: Any, minds: Sequence[Any]) -> None:
    """Refuse, naming the setting, minds whose own parts (:func:`minds_parts`) take the
    world hosting them over ``max_world_bytes``: raised as a
    :class:`~fungus_world.errors.ConfigError` before the first cycle."""
    from fungus_world.errors import ConfigError

    extra = minds_parts(minds, config.rows, config.cols)
    if not extra:
        return
    parts = estimated_parts(config)
    for name, count in extra.items():
        parts[name] = parts.get(name, 0) + count
    message = config.over_memory(parts)
    if message is not None:
        raise ConfigError(message)
