"""Drawing a classic world: plain text for logs and tests, rich for the live view."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from rich.console import Group
from rich.panel import Panel
from rich.text import Text

from fungus_world.classic.glyphs import ROBOT_NAMES, glyphs, robot_glyph

if TYPE_CHECKING:
    from fungus_world.classic.world import FungusWorld

STYLES = {
    "empty": "grey39",
    "block": "bold white",
    "standard_fungus": "bold green",
    "small_fungus": "green",
    "bad_fungus": "bold red",
    "ore": "yellow",
    "golden_ore": "bold gold1",
    "crystal": "bold magenta",
    "medicine": "bold bright_white on blue",
}
ROBOT_STYLE = "bold black on cyan"


def _char_grid(world: FungusWorld) -> np.ndarray:
    chars = np.array(glyphs(world.table), dtype="<U1")[world.grid]
    alive = np.flatnonzero(world.alive)
    positions = world.positions
    for robot in alive.tolist():
        r, c = positions[robot]
        chars[r, c] = robot_glyph(robot, world.n_robots)
    return chars


def legend_line(world: FungusWorld) -> str:
    table = world.table
    marks = glyphs(table)
    kinds = [f"{marks[code]} {name}" for code, name in enumerate(table.names[:-1])]
    k = world.n_robots
    robots = "@ robot" if k > len(ROBOT_NAMES) else f"0-{robot_glyph(k - 1, k)} robots"
    return "  ".join([*kinds, robots])


def render_text(world: FungusWorld) -> str:
    """The grid, one character per cell and robot, then a legend line."""
    rows = ["".join(row) for row in _char_grid(world)]
    return "\n".join([*rows, legend_line(world)])


def render_rich(world: FungusWorld, trace_line: str | None = None) -> Panel:
    """A coloured panel for a live view: the grid, the legend, a few robots' status, and
    ``trace_line`` (e.g. which agent dominated) as the subtitle."""
    table = world.table
    styles = [STYLES.get(name, "white") for name in table.names]
    grid = world.grid
    chars = _char_grid(world)
    occupied = world.occupancy >= 0
    body = Text()
    for r in range(grid.shape[0]):
        if r:
            body.append("\n")
        for c in range(grid.shape[1]):
            style = ROBOT_STYLE if occupied[r, c] else styles[grid[r, c]]
            body.append(chars[r, c], style=style)
    legend = Text(legend_line(world), style="dim")
    status = Text(_status(world), style="cyan")
    cfg = world.config
    title = f"Fungus World  cycle {world.cycle}/{cfg.max_cycles}"
    title += f"  alive {int(world.alive.sum())}/{world.n_robots}"
    return Panel(
        Group(body, legend, status),
        title=title,
        subtitle=trace_line,
        expand=False,
    )


def _status(world: FungusWorld, shown: int = 8) -> str:
    energy, score, diseased, alive = world.energy, world.score, world.diseased, world.alive
    k = world.n_robots
    parts = []
    for robot in range(min(k, shown)):
        state = "dead" if not alive[robot] else f"E {energy[robot]:.0f}"
        sick = " sick" if alive[robot] and diseased[robot] else ""
        parts.append(f"{robot_glyph(robot, k)}: {state} score {score[robot]:g}{sick}")
    if k > shown:
        parts.append(f"... {k - shown} more")
    return "  ".join(parts)
