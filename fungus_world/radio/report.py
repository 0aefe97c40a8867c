"""The headline numbers of a run over the radio (the link or the field), for tables."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

HEADLINE_KEYS: tuple[str, ...] = (
    "radio_energy_efficiency",
    "energy_efficiency",
    "delivery_ratio",
    "success_rate",
    "delivered_bits",
    "energy_j",
    "learner_memory_bytes",
    "mean_utility",
    "slots",
    "wall_time_s",
)
"""The headline numbers of a run summary, in display order."""


def headline_first(summary: Mapping[str, Any]) -> dict[str, Any]:
    """``summary`` with the :data:`HEADLINE_KEYS` it has first, then everything else."""
    return {**{k: summary[k] for k in HEADLINE_KEYS if k in summary}, **summary}
