"""The classic Fungus World: fungus, ores, medicine and blocks on a grid shared by robots."""

from fungus_world.classic.cells import CellTable
from fungus_world.classic.config import DEFAULT_KINDS, KindSpec, WorldConfig, WorldShift
from fungus_world.classic.metrics import RunMetrics, WorldMetrics
from fungus_world.classic.perception import WindowBatch
from fungus_world.classic.render import render_rich, render_text
from fungus_world.classic.stack import StackStep, WorldStack
from fungus_world.classic.world import FungusWorld, StepResult
from fungus_world.classic.worlds import WorldsSimulation, run_worlds

__all__ = [
    "DEFAULT_KINDS",
    "CellTable",
    "FungusWorld",
    "KindSpec",
    "RunMetrics",
    "StackStep",
    "StepResult",
    "WindowBatch",
    "WorldConfig",
    "WorldShift",
    "WorldMetrics",
    "WorldStack",
    "WorldsSimulation",
    "render_rich",
    "render_text",
    "run_worlds",
]
