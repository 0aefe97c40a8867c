"""A coarse signature of the robot's situation, for remembering what worked where."""

from __future__ import annotations

from smca.core import Percept

VISIBLE_CLASSES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("none", ()),
    ("fungus", ("standard_fungus", "small_fungus")),
    ("ore", ("ore",)),
    ("crystal", ("crystal",)),
    ("golden_ore", ("golden_ore",)),
    ("medicine", ("medicine",)),
)
"""What may be in view, least valuable first: a situation names the best one."""


def situation(percept: Percept, e_low: float = 30.0, e_high: float = 60.0) -> tuple[str, ...]:
    """(energy band, health, best thing in view), e.g. ``("low", "ill", "medicine")``."""
    band = "low" if percept.energy < e_low else "mid" if percept.energy < e_high else "high"
    best = "none"
    for name, kinds in VISIBLE_CLASSES:
        if any(percept.sees(kind) for kind in kinds):
            best = name
    return band, "ill" if percept.diseased else "well", best
