"""An RGB picture of a classic world, for ``render_mode="rgb_array"`` (the drawing lives in
:mod:`fungus_world.classic.pixels`, so recordings need no RL extra)."""

from fungus_world.classic.pixels import (
    COLOURS,
    FRAME_COPIES,
    ROBOT,
    ROBOT_CORE,
    check_frame_fits,
    frame_bytes,
    kind_colour,
    rgb_frame,
)

__all__ = [
    "COLOURS",
    "FRAME_COPIES",
    "ROBOT",
    "ROBOT_CORE",
    "check_frame_fits",
    "frame_bytes",
    "kind_colour",
    "rgb_frame",
]
