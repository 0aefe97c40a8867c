"""One character per cell kind and per robot, shared by the text renderer and text layouts."""

from __future__ import annotations

import string

from fungus_world.classic.cells import CellTable

GLYPHS = {
    "empty": ".",
    "block": "#",
    "standard_fungus": "f",
    "small_fungus": "s",
    "bad_fungus": "b",
    "ore": "o",
    "golden_ore": "g",
    "crystal": "c",
    "medicine": "m",
}
"""Characters of the default kinds; other kinds get a free lower-case letter of their name."""

ROBOT_NAMES = string.digits + string.ascii_uppercase
"""Robot glyphs (robot i is ``ROBOT_NAMES[i]``) for worlds with at most this many robots."""

MANY_ROBOTS = "@"
"""The glyph of every robot in a world with more robots than :data:`ROBOT_NAMES`."""


def glyphs(table: CellTable) -> list[str]:
    """A distinct character per cell code (the border is never drawn but gets one too)."""
    taken = set(GLYPHS.values())
    out = []
    for name in table.names:
        glyph = GLYPHS.get(name)
        if glyph is None:
            spare = [ch for ch in name.lower() + string.ascii_lowercase if ch.isalpha()]
            glyph = next((ch for ch in spare if ch not in taken), "?")
            taken.add(glyph)
        out.append(glyph)
    return out


def robot_glyph(robot: int, robots: int) -> str:
    return ROBOT_NAMES[robot] if robots <= len(ROBOT_NAMES) else MANY_ROBOTS
