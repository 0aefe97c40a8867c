"""A recorded run: the grid the live view draws, one frame every few cycles, written as an
animated GIF (Pillow) or, where ffmpeg is installed, an MP4 (matplotlib's FFMpegWriter).

Each frame is the world as :func:`~fungus_world.classic.pixels.rgb_frame` draws it, under
a band that says the cycle, the robots alive and what the first robot's dominating agent
chose, as the live view's title and subtitle do. A GIF's frames are kept in memory as
palette images (one byte a pixel) until the run ends, so :func:`check_recording` refuses,
before the run starts, a recording that would need more than :data:`MAX_RECORDING_BYTES`;
an MP4 streams its frames to ffmpeg as they come.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from fungus_world.classic.pixels import rgb_frame
from fungus_world.errors import ConfigError

if TYPE_CHECKING:
    from fungus_world.classic.world import FungusWorld

FORMATS = (".gif", ".mp4")
MAX_RECORDING_BYTES = 256 * 1024 * 1024
"""Most memory a GIF's frames may take (ours: a 500-cycle run of the default world, one
frame a cycle, takes about 60 MiB)."""
FRAME_SECONDS = 0.1
"""How long each frame shows (10 frames a second)."""
BAND_PIXELS = 34
"""Height of the text band over the grid."""


def cell_pixels(rows: int, cols: int) -> int:
    """Pixels per cell: about 480 pixels for the larger side, 2 to 16 a cell."""
    return int(min(16, max(2, 480 // max(rows, cols, 1))))


def frame_shape(rows: int, cols: int) -> tuple[int, int]:
    """(height, width) in pixels of one frame of a ``rows`` x ``cols`` grid."""
    side = cell_pixels(rows, cols)
    return rows * side + BAND_PIXELS, max(cols * side, 240)


def ffmpeg_available() -> bool:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import animation

    return animation.writers.is_available("ffmpeg")


def check_recording(path: str | os.PathLike[str], shape: tuple[int, int], frames: int) -> None:
    """Refuse, before a run, a recording that cannot be written: a format other than GIF
    or MP4, an MP4 without ffmpeg, or GIF frames beyond :data:`MAX_RECORDING_BYTES`."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise ConfigError(f"--record {path}: write a .gif (or an .mp4 where ffmpeg is installed)")
    if suffix == ".mp4" and not ffmpeg_available():
        raise ConfigError(
            f"--record {path}: an MP4 needs ffmpeg, which is not installed; write a .gif instead"
        )
    need = frames * shape[0] * shape[1]
    if suffix == ".gif" and need > MAX_RECORDING_BYTES:
        raise ConfigError(
            f"--record {path}: {frames} frames of {shape[1]} x {shape[0]} pixels need "
            f"{need / 2**20:.0f} MiB, above {MAX_RECORDING_BYTES / 2**20:.0f} MiB; record "
            "fewer frames (--every N) or fewer cycles"
        )


class Recording:
    """The frames of one run, captured by :meth:`capture` and written by :meth:`save`."""

    def __init__(self, path: str | os.PathLike[str], world: FungusWorld) -> None:
        self.path = Path(path)
        rows, cols = world.grid.shape
        self.cell = cell_pixels(rows, cols)
        self.shape = frame_shape(rows, cols)
        self.frames: list[Any] = []
        self._palette = None
        self._video = None
        if self.path.suffix.lower() == ".mp4":
            self._video = _Video(self.path, self.shape)

    @property
    def count(self) -> int:
        """Frames captured so far."""
        return self._video.count if self._video is not None else len(self.frames)

    def capture(self, world: FungusWorld, line: str | None = None) -> None:
        """Add the world as it is now, with ``line`` (the dominating agent's choice)."""
        from PIL import Image, ImageDraw

        height, width = self.shape
        canvas = np.zeros((height, width, 3), dtype=np.uint8)
        grid = rgb_frame(world, self.cell)
        canvas[BAND_PIXELS : BAND_PIXELS + grid.shape[0], : grid.shape[1]] = grid
        image = Image.fromarray(canvas)
        draw = ImageDraw.Draw(image)
        font = _font()
        title = f"cycle {world.cycle}/{world.config.max_cycles}"
        title += f"  alive {int(world.alive.sum())}/{world.n_robots}"
        draw.text((4, 2), title, fill=(255, 255, 255), font=font)
        if line:
            draw.text((4, 17), line, fill=(0, 230, 230), font=font)
        if self._video is not None:
            self._video.add(np.asarray(image))
            return
        if self._palette is None:
            self._palette = image.quantize(colors=64, dither=Image.Dither.NONE)
        self.frames.append(image.quantize(palette=self._palette, dither=Image.Dither.NONE))

    def discard(self) -> None:
        """Drop what was captured (a run that stopped): nothing is written."""
        self.frames.clear()
        if self._video is not None:
            self._video.abandon()
            self._video = None

    def save(self) -> Path:
        """Write the file (atomically: a temporary file beside it, renamed over it)."""
        from smca.files import atomic_write

        if self._video is not None:
            self._video.finish()
            return self.path
        if not self.frames:
            raise ValueError("a recording needs at least one frame")
        first, *rest = self.frames
        atomic_write(
            self.path,
            lambda handle: first.save(
                handle,
                format="GIF",
                save_all=True,
                append_images=rest,
                duration=int(FRAME_SECONDS * 1000),
                loop=0,
                optimize=False,
            ),
        )
        return self.path


def _font():
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=12)
    except TypeError:  # Pillow without FreeType: the bitmap font
        return ImageFont.load_default()


class _Video:
    """Frames streamed to ffmpeg through matplotlib, into a temporary file that is renamed
    over the target when the run ends."""

    def __init__(self, path: Path, shape: tuple[int, int]) -> None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.animation import FFMpegWriter

        height, width = shape
        dpi = 100
        self.path = path
        self.temporary = path.with_name(f".{path.name}.recording.mp4")
        self.figure = plt.figure(figsize=(width / dpi, height / dpi), dpi=dpi)
        axes = self.figure.add_axes((0, 0, 1, 1))
        axes.axis("off")
        self.image = axes.imshow(np.zeros((height, width, 3), dtype=np.uint8))
        self.writer = FFMpegWriter(fps=round(1 / FRAME_SECONDS))
        self.writer.setup(self.figure, str(self.temporary), dpi=dpi)
        self.count = 0

    def add(self, frame: np.ndarray) -> None:
        self.image.set_data(frame)
        self.writer.grab_frame()
        self.count += 1

    def abandon(self) -> None:
        import matplotlib.pyplot as plt

        try:
            self.writer.finish()
        finally:
            plt.close(self.figure)
            self.temporary.unlink(missing_ok=True)

    def finish(self) -> None:
        import matplotlib.pyplot as plt

        self.writer.finish()
        plt.close(self.figure)
        os.replace(self.temporary, self.path)
