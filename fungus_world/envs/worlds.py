"""Building and reseeding the classic world behind the RL adapters."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from fungus_world.classic.config import WorldConfig
from fungus_world.classic.layout import Layout
from fungus_world.classic.world import FungusWorld

RENDER_MODES: tuple[str, ...] = ("ansi", "rgb_array")


def action_code(action: Any, n: int, who: str = "action") -> int:
    """``action`` as an int in ``0..n-1``, as ``Discrete(n)`` holds it: a Python or numpy
    int (or a 0-d integer array). Anything else (``1.7``, ``"3"``, ``True``) raises rather
    than being rounded or parsed."""
    value = action
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        raise TypeError(
            f"{who} must be an int in 0..{n - 1} (Discrete({n})), got {action!r} "
            f"({type(action).__name__})"
        )
    if not 0 <= value < n:
        raise ValueError(f"{who} must be an int in 0..{n - 1} (Discrete({n})), got {value}")
    return int(value)


def coerce_config(config: WorldConfig | Mapping[str, Any] | None) -> WorldConfig:
    """``config`` as a :class:`WorldConfig` (a mapping is validated; ``None``: defaults)."""
    if config is None:
        return WorldConfig()
    if isinstance(config, WorldConfig):
        return config
    if isinstance(config, Mapping):
        return WorldConfig.from_mapping(config)
    raise TypeError(f"config must be a WorldConfig or a mapping, not {type(config).__name__}")


def build_world(
    config: WorldConfig | Mapping[str, Any] | None,
    layout: Layout | None,
    max_cycles: int | None,
) -> FungusWorld:
    """The world an adapter drives: ``config`` (with ``max_cycles`` when given), drawn from
    ``layout`` when given. Robots must stay dead: an RL episode of a robot ends at its death."""
    cfg = coerce_config(config)
    if max_cycles is not None:
        if max_cycles < 1:
            raise ValueError(f"max_cycles must be >= 1, got {max_cycles}")
        cfg = cfg.updated(max_cycles=int(max_cycles))
    if cfg.respawn_dead:
        raise ValueError(
            "respawn_dead: the RL adapters end a robot's episode when it dies; "
            "use respawn_dead = false"
        )
    if layout is not None:
        return FungusWorld.from_layout(layout, cfg)
    return FungusWorld(cfg)


def draw_world_seed(rng: np.random.Generator) -> int:
    """A world seed drawn from an adapter's generator, so a seeded reset fixes the world."""
    return int(rng.integers(0, 2**63 - 1, dtype=np.int64))


def check_render_mode(render_mode: str | None) -> None:
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(
            f"unknown render_mode {render_mode!r}; use one of {', '.join(RENDER_MODES)} or None"
        )
