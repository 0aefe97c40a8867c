"""Simultaneous movement of many robots, resolved with array operations.

Every robot names one target cell (its own cell to stay). Rules, applied until
nothing changes:

- when several robots want one cell, a robot already standing there keeps it;
  otherwise the one with the highest priority gets it and the others stay;
- two robots that would swap cells both stay;
- a robot may enter a cell another robot leaves this cycle, as long as that one
  really leaves (if it is made to stay, the follower stays too).

Each round only turns movers into stayers, so the loop ends after at most one round
per robot (a blocked chain of followers unwinds one robot per round).
"""

from __future__ import annotations

import numpy as np

from smca.core.action import MOVE_OFFSETS, Move

OFFSETS = np.array([MOVE_OFFSETS[move] for move in Move], dtype=np.int64)
"""(9, 2) step of each move code."""


def resolve(
    start: np.ndarray,
    want: np.ndarray,
    priority: np.ndarray,
    onto_robot: bool | None = None,
) -> np.ndarray:
    """Final flat cell of each robot.

    Args:
        start: (m,) distinct flat cells the robots stand on.
        want: (m,) flat cells they try to reach (``start`` to stay), legal for the terrain.
        priority: (m,) distinct numbers; higher wins a contested cell.
        onto_robot: whether some robot wants a cell another one stands on, when the
            caller already knows (a world reads it off its occupancy grid); found here
            otherwise.
    """
    m = start.size
    final = want.copy()
    if m == 0:
        return final
    moving = want != start
    by_start = sorted_start = None
    if onto_robot is None:
        by_start = np.argsort(start)
        sorted_start = start[by_start]
        at = np.minimum(np.searchsorted(sorted_start, want), m - 1)
        onto_robot = bool((moving & (sorted_start[at] == want)).any())
    if not onto_robot:
        # Nobody wants a cell a robot stands on, only free cells, some contested: the best
        # claimant of each takes it and the others stay where nobody wants to go, so one
        # pass settles everything.
        movers = moving.nonzero()[0]
        wanted = want[movers]
        order = np.lexsort((-priority[movers], wanted))
        ranked = wanted[order]
        beaten = movers[order[1:][ranked[1:] == ranked[:-1]]]
        final[beaten] = start[beaten]
        return final
    if by_start is None:
        by_start = np.argsort(start)
        sorted_start = start[by_start]
    while True:
        moving = final != start
        # The robot (if any) standing on each mover's target.
        slot = np.minimum(np.searchsorted(sorted_start, final), m - 1)
        occupant = by_start[slot]
        occupied = sorted_start[slot] == final
        swap = moving & occupied & (final[occupant] == start)
        # Claims: sorted by cell, stayers first, then by priority (highest first).
        order = np.lexsort((-priority, moving, final))
        claimed = final[order]
        beaten = np.zeros(m, dtype=bool)
        beaten[order[1:][claimed[1:] == claimed[:-1]]] = True
        revert = moving & (swap | beaten)
        if not revert.any():
            return final
        final[revert] = start[revert]
