"""Hand-drawn worlds: a grid written in the renderer's characters.

A layout fixes where everything is, so an example or a test can set up one exact
situation (a robot next to a fungus, two robots facing each other)::

    0f.#
    .b1.

Robot ``i`` is written ``ROBOT_NAMES[i]`` and stands on an empty cell.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from fungus_world.classic.cells import CellTable
from fungus_world.classic.config import WorldConfig, is_harmful
from fungus_world.classic.glyphs import ROBOT_NAMES, glyphs

Layout = str | Sequence[str]


def parse_layout(layout: Layout, table: CellTable) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) cell codes and (k, 2) robot cells of a layout (lines may be indented)."""
    lines = layout.strip().splitlines() if isinstance(layout, str) else list(layout)
    lines = [line.strip() for line in lines]
    if not lines or any(len(line) != len(lines[0]) for line in lines) or not lines[0]:
        raise ValueError("a layout needs one or more non-empty lines of equal length")
    codes = {glyph: code for code, glyph in enumerate(glyphs(table)[:-1])}
    cells = np.zeros((len(lines), len(lines[0])), dtype=np.int8)
    robots: dict[int, tuple[int, int]] = {}
    for r, line in enumerate(lines):
        for c, ch in enumerate(line):
            if ch in codes:
                cells[r, c] = codes[ch]
            elif ch in ROBOT_NAMES and ROBOT_NAMES.index(ch) not in robots:
                robots[ROBOT_NAMES.index(ch)] = (r, c)
            else:
                raise ValueError(f"layout line {r + 1}, column {c + 1}: unknown or repeated {ch!r}")
    if sorted(robots) != list(range(len(robots))) or not robots:
        raise ValueError("a layout needs robots numbered 0, 1, ... without gaps")
    return cells, np.array([robots[i] for i in range(len(robots))], dtype=np.int64)


def layout_config(base: WorldConfig, cells: np.ndarray, robots: int) -> WorldConfig:
    """``base`` with the layout's shape, robot count and item counts."""
    table = CellTable.from_config(base)
    counts = np.bincount(cells.ravel(), minlength=len(table.names))
    kinds = {
        name: spec.model_copy(update={"count": int(counts[table.legend[name]])})
        for name, spec in base.kinds.items()
    }
    rows, cols = cells.shape
    # The layout's counts are the counts: no abundance or hazard factor scales them again
    # (the hazard factor is folded into the harmful kinds' respawn rates instead).
    rates = base.respawn_rates(food_regrowth=1.0)
    for name, spec in base.kinds.items():
        if is_harmful(spec):
            kinds[name] = kinds[name].model_copy(update={"respawn_rate": rates[name]})
    return base.updated(
        size=max(rows, cols),
        height=rows,
        width=cols,
        robots=robots,
        kinds=kinds,
        food_abundance=1.0,
        hazard_density=1.0,
    )
