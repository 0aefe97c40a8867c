"""The reactive layer: one task agent per target, each steering toward its nearest
visible target through the reflexive layer.

Extension points: :class:`ReactiveAgent` (any task agent) and :class:`SeekKind` (a seeker
of named kinds, with a ``wants`` condition); :func:`standard_agents` is the standard layer.
"""

from smca.core import Agent
from smca.reactive.seek import (
    AvoidHarm,
    ReactiveAgent,
    SeekCrystal,
    SeekGoldenOre,
    SeekKind,
    SeekMedicine,
    SeekOre,
    SeekSmallFungus,
    SeekStandardFungus,
    reactive_agents,
)


def standard_agents() -> list[Agent]:
    """A fresh standard reactive layer, in priority order: avoid harm, cure, eat, collect."""
    return reactive_agents()


__all__ = [
    "AvoidHarm",
    "ReactiveAgent",
    "SeekCrystal",
    "SeekGoldenOre",
    "SeekKind",
    "SeekMedicine",
    "SeekOre",
    "SeekSmallFungus",
    "SeekStandardFungus",
    "reactive_agents",
    "standard_agents",
]
