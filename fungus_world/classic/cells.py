"""Cell kinds as data: codes, the legend minds read, and lookup tables indexed by code.

Code 0 is empty, then one code per configured kind in config order, then the border
(outside the grid). The world applies a cell's effect with one fancy index into these
tables instead of branching per kind, which keeps the step vectorised.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from types import MappingProxyType

import numpy as np

from fungus_world.classic.config import EMPTY, WorldConfig
from smca.core.percept import BORDER


@dataclass(frozen=True)
class CellTable:
    """The kinds of one world and what each does, by code."""

    names: tuple[str, ...]
    """Kind name of each code; ``names[0]`` is empty, ``names[-1]`` the border."""
    legend: Mapping[str, int]
    """Read-only kind name -> code, shared by every percept."""
    energy_delta: np.ndarray
    score: np.ndarray
    diseases: np.ndarray
    cures: np.ndarray
    blocks: np.ndarray
    """True for blocking kinds and the border."""
    respawn_rate: np.ndarray
    consumable: np.ndarray
    """True for kinds a robot takes on entry (everything but empty, blocks and border)."""
    counts: np.ndarray
    """Items placed at reset, by code (resolved block counts; 0 for empty and border)."""

    @property
    def border(self) -> int:
        return len(self.names) - 1

    @cached_property
    def blocking(self) -> tuple[int, ...]:
        """The codes that block (the border among them), ascending."""
        return tuple(np.flatnonzero(self.blocks).tolist())

    def code(self, name: str) -> int:
        return self.legend[name]

    def names_where(self, mask: np.ndarray) -> tuple[str, ...]:
        """Kind names whose code is True in ``mask``."""
        return tuple(self.names[code] for code in np.flatnonzero(mask))

    @classmethod
    def from_config(cls, config: WorldConfig) -> CellTable:
        specs = list(config.kinds.values())
        names = (EMPTY, *config.kinds, BORDER)
        resolved = config.counts()
        rates = config.respawn_rates()

        def table(values: list[float | bool], dtype: type, border: float | bool) -> np.ndarray:
            array = np.array([0, *values, border], dtype=dtype)
            array.setflags(write=False)
            return array

        blocks = table([s.blocks for s in specs], bool, True)
        consumable = ~blocks
        consumable[0] = False
        consumable.setflags(write=False)
        return cls(
            names=names,
            legend=MappingProxyType({name: code for code, name in enumerate(names)}),
            energy_delta=table([s.energy_delta for s in specs], np.float64, 0.0),
            score=table([s.score for s in specs], np.float64, 0.0),
            diseases=table([s.diseases for s in specs], bool, False),
            cures=table([s.cures for s in specs], bool, False),
            blocks=blocks,
            respawn_rate=table([rates[name] for name in config.kinds], np.float64, 0.0),
            consumable=consumable,
            counts=table([resolved[name] for name in config.kinds], np.int64, 0),
        )
