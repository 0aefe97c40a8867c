"""An RGB picture of a classic world: the adapters' ``render_mode="rgb_array"`` and the frames
of a recorded run (``smca run classic --record``)."""

from __future__ import annotations

import zlib

import numpy as np

from fungus_world.classic.config import WorldConfig
from fungus_world.classic.world import FungusWorld

COLOURS: dict[str, tuple[int, int, int]] = {
    "empty": (30, 30, 30),
    "block": (200, 200, 200),
    "standard_fungus": (0, 200, 0),
    "small_fungus": (120, 230, 120),
    "bad_fungus": (220, 30, 30),
    "ore": (200, 180, 40),
    "golden_ore": (255, 215, 0),
    "crystal": (200, 60, 220),
    "medicine": (60, 90, 255),
    "border": (0, 0, 0),
}
"""Colour of each default kind; other kinds get a colour derived from their name."""

ROBOT = (0, 230, 230)
ROBOT_CORE = (0, 0, 0)


def kind_colour(name: str) -> tuple[int, int, int]:
    """The colour a kind is drawn in (stable across runs for kinds without a set colour)."""
    if name in COLOURS:
        return COLOURS[name]
    h = zlib.crc32(name.encode("utf-8"))
    return (64 + h % 192, 64 + (h >> 8) % 192, 64 + (h >> 16) % 192)


FRAME_COPIES = 3
"""Frames an ``rgb_array`` render holds at its peak (the image, each ``repeat`` step)."""


def frame_bytes(config: WorldConfig, cell_pixels: int) -> int:
    """Bytes one ``rgb_array`` render of a world of ``config`` may take."""
    return config.rows * cell_pixels * config.cols * cell_pixels * 3 * FRAME_COPIES


def check_frame_fits(config: WorldConfig, cell_pixels: int) -> None:
    """Refuse frames that with the world they show exceed ``max_world_bytes``, naming
    ``cell_pixels``, before the first render."""
    from fungus_world.classic.footprint import estimated_parts

    parts = {**estimated_parts(config), "cell_pixels": frame_bytes(config, cell_pixels)}
    message = config.over_memory(parts)
    if message is not None:
        raise ValueError(message)


def rgb_frame(world: FungusWorld, cell_pixels: int = 8) -> np.ndarray:
    """(rows * cell_pixels, cols * cell_pixels, 3) uint8 image: one square a cell, living
    robots as cyan squares with a dark centre."""
    if cell_pixels < 1:
        raise ValueError(f"cell_pixels must be >= 1, got {cell_pixels}")
    palette = np.array([kind_colour(name) for name in world.table.names], dtype=np.uint8)
    image = palette[world.grid]
    alive = world.alive
    positions = world.positions[alive]
    image[positions[:, 0], positions[:, 1]] = ROBOT
    frame = image.repeat(cell_pixels, axis=0).repeat(cell_pixels, axis=1)
    if cell_pixels >= 3:
        inset = cell_pixels // 3
        for r, c in positions.tolist():
            top, left = r * cell_pixels + inset, c * cell_pixels + inset
            frame[top : top + cell_pixels - 2 * inset, left : left + cell_pixels - 2 * inset] = (
                ROBOT_CORE
            )
    return frame
