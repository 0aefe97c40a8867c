"""A progress bar for sweeps: runs done of total, runs per second, time left.

It draws on stderr, so tables printed on stdout stay clean; when stderr is not a terminal
(a log file, a CI job) rich draws nothing until the end instead of control codes.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Protocol

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    ProgressColumn,
    Task,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)
from rich.text import Text


class Advance(Protocol):
    def __call__(self) -> None: ...


class RateColumn(ProgressColumn):
    """Runs finished per second in this session (resumed runs do not count)."""

    def render(self, task: Task) -> Text:
        speed = task.finished_speed or task.speed
        if speed is None:
            return Text("-- runs/s", style="progress.data.speed")
        return Text(f"{speed:.2f} runs/s", style="progress.data.speed")


@contextmanager
def sweep_progress(label: str, total: int, done: int, *, enabled: bool) -> Iterator[Advance]:
    """Yield a callable that marks one more run finished; with `enabled=False`, silence."""
    if not enabled:
        yield lambda: None
        return
    progress = Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        RateColumn(),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        transient=False,
    )
    with progress:
        task = progress.add_task(label, total=total, completed=done)
        yield lambda: progress.advance(task)
