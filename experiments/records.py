"""The results file: one JSON line per finished run, durable as soon as it is written.

A sweep killed at any moment leaves at worst a cut-off last line. Reading skips it;
reopening for append rewrites the file without it (atomically), so lines added later
stay parseable. Damage anywhere else is not something a crash produces, so it stops the
sweep with the file and line rather than being skipped silently.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import IO, Any

import numpy as np

from smca.core.errors import SmcaError
from smca.files import InputFileError, atomic_write, parse_json, read_bounded
from smca.files.writing import sync_directory
from smca.limits import current_limits

FIELDS = ("key", "experiment", "config", "seed", "result", "wall_seconds")


class CorruptRecordsError(SmcaError, ValueError):
    """A line before the last one of a results file is not a record."""


def load_records(path: str | os.PathLike[str]) -> dict[str, dict[str, Any]]:
    """Finished runs by key; a missing file is an empty sweep, a cut-off last line is skipped."""
    records, _ = _scan(Path(path))
    return records


def _scan(path: Path) -> tuple[dict[str, dict[str, Any]], int | None]:
    """Records and, when the tail needs rewriting, the byte length of the intact part."""
    if not path.exists() and not path.is_symlink():
        return {}, None
    data = read_bounded(path, "max_records_bytes", "results file")
    records: dict[str, dict[str, Any]] = {}
    lines = data.split(b"\n")
    last = max((i for i, raw in enumerate(lines) if raw.strip()), default=-1)
    start = 0
    for number, raw in enumerate(lines):
        end = start + len(raw)
        if raw.strip():
            record, problem = _parse(raw)
            if problem is None:
                records.setdefault(record["key"], record)
            elif number == last:
                return records, start
            else:
                raise CorruptRecordsError(
                    f"{path}, line {number + 1}: {problem}. Only a cut-off last line is "
                    "repaired on its own; fix or delete this line, then rerun the sweep."
                )
        start = end + 1
    if data and not data.endswith(b"\n"):
        return records, len(data)
    return records, None


def _parse(raw: bytes) -> tuple[dict[str, Any], str | None]:
    if len(raw) > current_limits().max_config_bytes:
        return {}, "longer than any record (over the max_config_bytes limit)"
    try:
        record = parse_json(raw.decode("utf-8"), "line")
    except UnicodeDecodeError as error:
        return {}, f"not valid JSON ({error})"
    except InputFileError as error:
        problem = str(error).removeprefix("line: ")
        if problem.startswith("not valid JSON: "):
            problem = f"not valid JSON ({problem.removeprefix('not valid JSON: ')})"
        return {}, problem
    if not isinstance(record, dict):
        return {}, "not a JSON object"
    missing = [name for name in FIELDS if name not in record]
    if missing:
        return {}, f"missing field(s) {', '.join(missing)}"
    if not isinstance(record["key"], str):
        return {}, "key is not a string"
    return record, None


def _rewrite(path: Path, keep: int) -> None:
    """Replace `path` by its first `keep` bytes plus a final newline, all or nothing."""
    with path.open("rb") as source:
        intact = source.read(keep)
    if intact and not intact.endswith(b"\n"):
        intact += b"\n"
    atomic_write(path, lambda target: target.write(intact))


def _json_default(value: Any) -> Any:
    """Accept numpy scalars and arrays in results, the usual output of a numpy computation."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


class RecordLog:
    """Appends records to a results file, each one on disk before the next run is recorded.

    Opening repairs a cut-off last line, so only the process holding the log may write the
    file: one sweep per file at a time.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.records, keep = _scan(self.path)
        if keep is not None:
            _rewrite(self.path, keep)
        existed = self.path.exists()
        self._file: IO[str] = self.path.open("a", encoding="utf-8")
        if not existed:
            sync_directory(self.path.parent)

    def append(self, record: dict[str, Any]) -> dict[str, Any]:
        """Write one record durably; return it as it reads back from disk."""
        line = json.dumps(record, ensure_ascii=False, default=_json_default)
        stored = json.loads(line)
        self._file.write(line + "\n")
        self._file.flush()
        os.fsync(self._file.fileno())
        self.records.setdefault(stored["key"], stored)
        return stored

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> RecordLog:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
