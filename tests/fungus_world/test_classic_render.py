"""Text and rich views of a world."""

from __future__ import annotations

from rich.console import Console
from rich.panel import Panel

from fungus_world import FungusWorld, WorldConfig
from fungus_world.classic import render_rich, render_text

LAYOUT = ["0f.#", "sbog", "cm.1"]


def test_text_round_trips_a_layout():
    world = FungusWorld.from_layout(LAYOUT)
    lines = render_text(world).splitlines()
    assert lines[:3] == LAYOUT
    assert "# block" in lines[3] and "m medicine" in lines[3] and "0-1 robots" in lines[3]
    assert FungusWorld.from_layout(lines[:3]).grid.tolist() == world.grid.tolist()


def test_many_robots_are_drawn_as_at_signs():
    world = FungusWorld(WorldConfig.scaled(10, 40), seed=0)
    text = render_text(world)
    assert text.count("@") == 40 + 1  # the robots, and the legend's "@ robot"


def test_new_kinds_get_a_letter():
    cfg = WorldConfig(kinds={"uranium": {"count": 1, "score": 9}})
    text = render_text(FungusWorld(cfg, seed=0))
    assert "u uranium" in text.splitlines()[-1]


def test_rich_panel_shows_grid_and_trace():
    world = FungusWorld.from_layout(LAYOUT)
    panel = render_rich(world, trace_line="reactive: seek ore")
    assert isinstance(panel, Panel)
    console = Console(record=True, width=120)
    console.print(panel)
    out = console.export_text()
    assert "0f.#" in out and "reactive: seek ore" in out and "cycle 0/500" in out
