"""The field's static map: terrain heights, soil moisture, rocks, trees and chargers.

Drawn once per seed. Terrain is a smooth random field (Gaussian-filtered white noise,
``terrain_relief_m`` std, hills of ``terrain_correlation_m``) plus coffee-row ridges
(a raised cosine across the rows, crests every ``ridge_period_cells`` rows). It feeds the
radio's effective antenna height (antenna + terrain). Moisture mixes its own smooth field
with inverted height (water gathers downhill), scaled to ``moisture_mean`` and
``moisture_std`` and clipped to [0, 1]. Slope is the terrain's gradient magnitude (m/m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fungus_world.field.config import FieldConfig, duration_slots

EMPTY, TASK, DONE, CHARGER, ROCK, TREE, BORDER_CODE = range(7)
KIND_NAMES: tuple[str, ...] = ("empty", "task", "done", "charger", "rock", "tree", "border")
"""Cell kinds of a field percept, by code. ``task`` and ``done`` are from the perceiving
robot's point of view (cells it knows ready for its task; cells where its task is done)."""
BLOCKING = np.array([False, False, False, False, True, True, True])
"""Kinds a robot cannot enter, by code."""


def smooth_field(
    shape: tuple[int, int], length_cells: float, rng: np.random.Generator
) -> np.ndarray:
    """Unit-std Gaussian random field smoothed over ``length_cells`` (FFT filtering,
    padded against wrap-around)."""
    rows, cols = shape
    pad = int(np.ceil(3 * length_cells))
    noise = rng.standard_normal((rows + 2 * pad, cols + 2 * pad))
    ky = np.fft.fftfreq(noise.shape[0])[:, None]
    kx = np.fft.rfftfreq(noise.shape[1])[None, :]
    kernel = np.exp(-2.0 * (np.pi * length_cells) ** 2 * (kx**2 + ky**2))
    field = np.fft.irfft2(np.fft.rfft2(noise) * kernel, s=noise.shape)[
        pad : pad + rows, pad : pad + cols
    ]
    std = field.std()
    return (field - field.mean()) / std if std > 0 else np.zeros(shape)


@dataclass(frozen=True)
class FieldMap:
    """The static field of one seed; arrays are (rows, cols), indexed [row, col]."""

    height_m: np.ndarray
    moisture: np.ndarray
    slope: np.ndarray
    cells: np.ndarray
    """Static kind codes: EMPTY, CHARGER, ROCK or TREE."""
    durations: np.ndarray
    """(n_tasks, rows, cols) slots each task takes on each cell (tasks in config order)."""

    @property
    def workable(self) -> np.ndarray:
        """Cells that take tasks: not blocked and not a charger."""
        return self.cells == EMPTY

    @property
    def chargers(self) -> np.ndarray:
        """(n, 2) cells of the charging stations."""
        return np.argwhere(self.cells == CHARGER)


def build_map(config: FieldConfig, rng: np.random.Generator) -> FieldMap:
    """Draw the static field of one seed."""
    shape = (config.rows, config.cols)
    cell_h, cell_w = config.cell_size_m
    cell = min(cell_h, cell_w)
    hills = config.terrain_relief_m * smooth_field(shape, config.terrain_correlation_m / cell, rng)
    rows = np.arange(config.rows)[:, None]
    ridges = (
        config.ridge_height_m * 0.5 * (1 + np.cos(2 * np.pi * rows / config.ridge_period_cells))
    )
    height = hills + np.broadcast_to(ridges, shape)
    height = height - height.min()

    gy, gx = np.gradient(height, cell_h, cell_w)
    slope = np.hypot(gx, gy)

    wet = smooth_field(shape, config.moisture_correlation_m / cell, rng)
    low = -(height - height.mean())
    low = low / low.std() if low.std() > 0 else np.zeros(shape)
    w = config.moisture_downhill
    mixed = (1 - w) * wet + w * low
    mixed = mixed / mixed.std() if mixed.std() > 0 else mixed
    moisture = np.clip(config.moisture_mean + config.moisture_std * mixed, 0.0, 1.0)

    cells = np.full(shape, EMPTY, dtype=np.int8)
    n = config.rows * config.cols
    n_rock = round(config.rock_fraction * n)
    n_tree = round(config.tree_fraction * n)
    chosen = rng.choice(n, size=n_rock + n_tree + config.chargers, replace=False)
    flat = cells.reshape(-1)
    flat[chosen[:n_rock]] = ROCK
    flat[chosen[n_rock : n_rock + n_tree]] = TREE
    flat[chosen[n_rock + n_tree :]] = CHARGER

    durations = np.stack([duration_slots(spec, moisture, slope) for spec in config.tasks])
    for array in (height, moisture, slope, cells, durations):
        array.setflags(write=False)
    return FieldMap(height, moisture, slope, cells, durations)
