"""The reactive layer: one task agent per target, each steering toward its nearest
visible target through the reflexive layer."""

from smca.reactive.pathing import PathMap, path_map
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

__all__ = [
    "AvoidHarm",
    "PathMap",
    "ReactiveAgent",
    "SeekCrystal",
    "SeekGoldenOre",
    "SeekKind",
    "SeekMedicine",
    "SeekOre",
    "SeekSmallFungus",
    "SeekStandardFungus",
    "path_map",
    "reactive_agents",
]
