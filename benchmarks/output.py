"""Where a benchmark's figures go: one JSON file, checked before the first round (a run of
many minutes is not lost to a typo at its end) and written whole with smca's own writer
(no symbolic link followed, never half a file)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from smca.files.documents import read_document
from smca.files.errors import InputFileError, OutputError
from smca.files.writing import atomic_write_text, check_output_path


def json_target(parser: argparse.ArgumentParser, path: str | Path | None) -> Path | None:
    """``path`` made ready for the figures (its folder created), or the parser's error
    naming why it cannot be written; ``None`` stays ``None``."""
    if path is None:
        return None
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return check_output_path(path, "benchmark figures")
    except OutputError as error:  # an OSError too: its message names the path already
        parser.error(f"--json {error}")
    except OSError as error:
        parser.error(f"--json {path}: {error.strerror or error}")
    return None  # pragma: no cover - parser.error exits


def earlier_figures(parser: argparse.ArgumentParser, path: Path | None) -> dict[str, Any]:
    """The figures a former run left in ``path`` (read within smca's limits), to keep
    the parts not measured now; ``{}`` where there is no such file."""
    if path is None or not path.is_file():
        return {}
    try:
        figures = read_document(path, "benchmark figures")
    except InputFileError as error:
        parser.error(f"--json {error}")
    if not isinstance(figures, dict):
        parser.error(f"--json {path}: holds no JSON object of figures")
    return figures


def write_json(path: Path | None, figures: Any, indent: int = 2) -> None:
    """Write ``figures`` to ``path`` (nothing where ``path`` is ``None``)."""
    if path is not None:
        atomic_write_text(path, json.dumps(figures, indent=indent) + "\n")
