"""A coarse signature of the robot's situation, for remembering what worked where."""

from __future__ import annotations

from smca.core import Percept
from smca.deliberative.situation import ENERGY_BANDS, VISIBLE_CLASSES, best_in_view, energy_band

SITUATIONS: frozenset[tuple[str, ...]] = frozenset(
    (band, health, best)
    for band in ENERGY_BANDS
    for health in ("ill", "well")
    for best, _ in VISIBLE_CLASSES
)
"""Every signature :func:`situation` can return: what a K-line may be keyed by."""


def situation(percept: Percept, e_low: float = 30.0, e_high: float = 60.0) -> tuple[str, ...]:
    """(energy band, health, best thing in view), e.g. ``("low", "ill", "medicine")``."""
    band = ENERGY_BANDS[energy_band(percept.energy, e_low, e_high)]
    best = VISIBLE_CLASSES[best_in_view(percept)][0]
    return band, "ill" if percept.diseased else "well", best
