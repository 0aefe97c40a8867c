"""Names the upper layers share: the standard BDI agents, what may be in view, energy bands.

The learning layer chooses among the BDI agents, metacognition's K-lines remember them,
and both describe a situation by the energy band, health and the best thing in view or
the BDI layer's own dominant desire. These tables are defined here once.
"""

from __future__ import annotations

from smca.core import Percept

STANDARD_BDI_AGENTS: tuple[str, ...] = (
    "bdi_cure",
    "bdi_eat",
    "bdi_collect_golden_ore",
    "bdi_collect_crystal",
    "bdi_collect_ore",
    "bdi_explore",
)
"""The names of :func:`~smca.deliberative.deliberative_agents`, in its priority order."""

VISIBLE_CLASSES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("none", ()),
    ("fungus", ("standard_fungus", "small_fungus")),
    ("ore", ("ore",)),
    ("crystal", ("crystal",)),
    ("golden_ore", ("golden_ore",)),
    ("medicine", ("medicine",)),
)
"""What may be in view, least valuable first: a situation names the best one seen."""

ENERGY_BANDS: tuple[str, ...] = ("low", "mid", "high")


def agent_for_desire(desire: str) -> str:
    """The standard BDI agent that pursues ``desire`` (``eat`` -> ``bdi_eat``)."""
    return f"bdi_{desire}"


def energy_band(energy: float, e_low: float, e_high: float) -> int:
    """0 below ``e_low``, 1 below ``e_high``, else 2 (an index into :data:`ENERGY_BANDS`)."""
    return 0 if energy < e_low else 1 if energy < e_high else 2


def best_in_view(percept: Percept) -> int:
    """Index into :data:`VISIBLE_CLASSES` of the most valuable class in view (0: none)."""
    best = 0
    for index, (_, kinds) in enumerate(VISIBLE_CLASSES):
        if any(percept.sees(kind) for kind in kinds):
            best = index
    return best
