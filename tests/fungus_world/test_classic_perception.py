"""Percepts: windows cut in bulk agree with a cell-by-cell reference; radius requests."""

from __future__ import annotations

import numpy as np
import pytest

from fungus_world import FungusWorld, WorldConfig
from smca.core.action import Action, Move
from smca.core.percept import BORDER


def reference_window(world: FungusWorld, robot: int, radius: int):
    """The window, blocked and robots masks of one robot, one cell at a time."""
    rows, cols = world.shape
    r0, c0 = world.positions[robot]
    border = world.legend[BORDER]
    others = {tuple(p) for i, p in enumerate(world.positions.tolist()) if world.alive[i]}
    others.discard((r0, c0))
    side = 2 * radius + 1
    window = np.full((side, side), border)
    robots = np.zeros((side, side), dtype=bool)
    for i in range(side):
        for j in range(side):
            r, c = r0 + i - radius, c0 + j - radius
            if 0 <= r < rows and 0 <= c < cols:
                window[i, j] = world.grid[r, c]
                robots[i, j] = (r, c) in others
    return window, world.table.blocks[window], robots


@pytest.mark.parametrize("seed", range(4))
def test_windows_match_the_reference(seed):
    cfg = WorldConfig(size=9, height=7, robots=6, max_radius=4)
    world = FungusWorld(cfg, seed=seed)
    rng = np.random.default_rng(seed)
    for robot in range(cfg.robots):
        world.set_radius(robot, int(rng.integers(1, 5)))
    for _ in range(5):
        for p in world.percepts():
            i = p.extras["robot"]
            window, blocked, robots = reference_window(world, i, p.radius)
            assert p.radius == world.radius[i]
            assert np.array_equal(p.window, window)
            assert np.array_equal(p.blocked, blocked)
            assert np.array_equal(p.robots, robots)
            assert p.position == tuple(world.positions[i])
            assert p.energy == world.energy[i] and p.cycle == world.cycle
        world.step([Action(Move(int(m))) for m in rng.integers(0, 9, cfg.robots)])


def test_percept_fields_and_legend():
    world = FungusWorld.from_layout("0f.\n1#.", WorldConfig(radius=1))
    p0, p1 = world.percepts()
    assert (p0.extras["robot"], p1.extras["robot"]) == (0, 1)
    assert p0.legend is world.legend and p0.legend["empty"] == 0
    assert p0.legend[BORDER] == max(p0.legend.values())
    assert p0.window.shape == (3, 3) and p0.kind_at(0, 1) == "standard_fungus"
    assert p0.kind_at(-1, 0) == BORDER and p0.blocked[0, 1] and not p0.is_free(-1, 0)
    assert p0.sees("block") and p0.robots[2, 1] and not p0.robots[1, 1]
    assert p0.energy_cap == 100 and p0.heading is not Move.STAY
    with pytest.raises(ValueError):
        p0.window[0, 0] = 0


def test_radius_changes_take_effect():
    world = FungusWorld(WorldConfig(robots=2), seed=1)
    assert [p.radius for p in world.percepts()] == [3, 3]
    assert world.set_radius(0, 5) == 5 and world.set_radius(1, 0) == 1
    assert [p.window.shape for p in world.percepts()] == [(11, 11), (3, 3)]
    assert world.set_radius(0, 99) == 5
    result = world.step([Action(perception_radius=2), Action(perception_radius=4)])
    assert [p.radius for p in result.percepts] == [2, 4]
    assert sorted(b.radius for b in world.window_batches()) == [2, 4]


def test_percepts_can_be_skipped():
    world = FungusWorld(WorldConfig(robots=3), seed=2)
    assert world.step([None, None, None], observe=False).percepts is None
