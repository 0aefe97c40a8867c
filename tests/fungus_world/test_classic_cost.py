"""A step's work grows with robots, not cells: nothing after reset scans the grid."""

from __future__ import annotations

import numpy as np

from fungus_world import FungusWorld, WorldConfig
from fungus_world.classic import placement


def test_respawn_and_revival_never_scan_the_grid(monkeypatch):
    scans = []
    full_scan = placement.free_cells

    def counting(cells, occupancy):
        scans.append(cells.size)
        return full_scan(cells, occupancy)

    monkeypatch.setattr(placement, "free_cells", counting)
    config = WorldConfig.scaled(60, 40, energy_start=2, respawn_dead=True, max_cycles=30)
    world = FungusWorld(config, seed=5)
    assert scans == [60 * 60], "reset places everything with one scan"
    rng = np.random.default_rng(0)
    deaths = appeared = 0
    while not world.done:
        before = world.grid.copy()
        deaths += int(world.step_batch(rng.integers(0, 9, config.robots)).died.sum())
        appeared += int(((before == 0) & (world.grid != 0)).sum())
    assert scans == [60 * 60], "no step scanned the grid"
    assert deaths > 0 and appeared > 0 and world.alive.sum() > 0


def test_rejection_sampling_only_reads_the_cells_it_tries():
    rng = np.random.default_rng(1)
    cells = np.zeros((1000, 1000), dtype=np.int8)
    occupancy = np.full(cells.shape, -1, dtype=np.int32)
    where, items = placement.sample_free_cells(rng, cells, occupancy, 5, 4)
    assert where.shape == (5, 2) and items.tolist() == [0, 1, 2, 3, 4]
    full = np.ones_like(cells)
    where, items = placement.sample_free_cells(rng, full, occupancy, 5, 4)
    assert where.shape == (0, 2) and items.size == 0, "a full grid drops the items"
