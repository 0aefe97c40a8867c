"""How much memory a classic world config asks for, estimated before anything is allocated.

The grid costs about 27 bytes a cell (cell codes, the occupancy grid, the placement's
temporaries at reset; measured at 3000 x 3000), and a robot about 23 KiB once it hosts a
reactive mind (its rows in the world's and the metrics' arrays, the mind's agents and
state; measured at 5000 robots). The figures are rounded up to 32 bytes and 32 KiB.
Bigger minds cost more per robot (a metacognition mind about ten times as much) and the
energy trace grows by a float per robot and cycle as the run goes, so the estimate is
a floor, meant to refuse a typo (``size = 30000``, ``robots = 100000``) before it takes
the machine, not to budget a run.
"""

from __future__ import annotations

from typing import Any

CELL_BYTES = 32
"""Bytes per grid cell."""
ROBOT_BYTES = 32 * 1024
"""Bytes per robot, with a hosted mind of the standard reactive agents."""


def estimated_parts(config: Any) -> dict[str, int]:
    """Estimated bytes by the field that asks for them: the grid (``size``, or ``height``
    and ``width``) and the robots."""
    grid = "size" if config.height is None and config.width is None else "height and width"
    return {grid: config.rows * config.cols * CELL_BYTES, "robots": config.robots * ROBOT_BYTES}


def estimated_bytes(config: Any) -> int:
    """Estimated bytes of a world of ``config`` hosting a reactive mind per robot."""
    return sum(estimated_parts(config).values())
