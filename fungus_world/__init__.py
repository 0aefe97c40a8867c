"""The testbed that hosts SMCA minds: the classic Fungus World (and its relatives)."""

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.errors import ConfigError

__all__ = ["ConfigError", "FungusWorld", "WorldConfig"]
