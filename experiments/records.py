"""The results file: one JSON line per finished run, durable as soon as it is written.

A sweep killed at any moment leaves at worst a cut-off last line: bytes after the last
newline that are not a record (a record is written with its newline in one write).
Reopening for append moves that fragment to a side file (``<name>.damaged``), says so on
stderr, and rewrites the file without it (atomically), so lines added later stay
parseable and nothing is dropped unseen; :func:`load_records` (read only) passes over
it. A whole line that is not a record, wherever it is, the last one included, is not
something a crash produces, so it stops the sweep with the file and line rather than
being skipped or redone. The file is opened without following a symbolic link.
"""

from __future__ import annotations

import json
import math
import os
import stat
import sys
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import numpy as np

from smca.core.errors import SmcaError
from smca.files import InputFileError, OutputError, atomic_write, parse_json, read_bounded
from smca.files.writing import sync_directory
from smca.limits import current_limits

FIELDS = ("key", "experiment", "config", "seed", "result", "wall_seconds")
DAMAGED_SUFFIX = ".damaged"
"""What the side file of a results file adds to its name."""

ResultCheck = Callable[[Any], "str | None"]
"""What an experiment says about one stored result: ``None`` if its summaries can read
it, else what is wrong (``"result lacks life_expectancy"``)."""


class CorruptRecordsError(SmcaError, ValueError):
    """A whole line of a results file is not a record of the sweep."""


def load_records(path: str | os.PathLike[str]) -> dict[str, dict[str, Any]]:
    """Finished runs by key; a missing file is an empty sweep, a cut-off last line is
    passed over (a sweep that appends moves it to the side file first)."""
    records, _, _ = _scan(Path(path))
    return records


def damaged_line(path: Path, number: int, problem: str) -> CorruptRecordsError:
    """The error for line ``number`` (1-based) of results file ``path``."""
    return CorruptRecordsError(
        f"{path}, line {number}: {problem}. Only a cut-off last line (no newline, as a "
        "killed run leaves) is set aside on its own; fix or delete this line, then rerun "
        "the sweep."
    )


def _scan(path: Path) -> tuple[dict[str, dict[str, Any]], int | None, dict[str, int]]:
    """Records, the byte length of the intact part when a cut-off tail follows it, and
    the line number of each record."""
    if not path.exists() and not path.is_symlink():
        return {}, None, {}
    data = read_bounded(path, "max_records_bytes", "results file")
    records: dict[str, dict[str, Any]] = {}
    numbers: dict[str, int] = {}
    lines = data.split(b"\n")
    cut_off = not data.endswith(b"\n") and bool(lines[-1].strip())
    start = 0
    for number, raw in enumerate(lines):
        end = start + len(raw)
        if raw.strip():
            record, problem = _parse(raw)
            if problem is None:
                if record["key"] not in records:
                    records[record["key"]] = record
                    numbers[record["key"]] = number + 1
            elif cut_off and number == len(lines) - 1:
                return records, start, numbers
            else:
                raise damaged_line(path, number + 1, problem)
        start = end + 1
    if data and not data.endswith(b"\n"):
        return records, len(data), numbers
    return records, None, numbers


def _parse(raw: bytes) -> tuple[dict[str, Any], str | None]:
    if len(raw) > current_limits().max_config_bytes:
        return {}, "longer than any record (over the max_config_bytes limit)"
    try:
        record = parse_json(raw.decode("utf-8"), "line", strict=True)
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
    if not isinstance(record["experiment"], str) or not isinstance(record["config"], dict):
        return {}, "experiment is not a string or config not a JSON object"
    if isinstance(record["seed"], bool) or not isinstance(record["seed"], int):
        return {}, "seed is not a whole number"
    if not isinstance(record["result"], dict):
        return {}, f"result is {type(record['result']).__name__}, not a JSON object"
    wall = record["wall_seconds"]
    if isinstance(wall, bool) or not isinstance(wall, int | float) or not wall >= 0:
        return {}, "wall_seconds is not a number of seconds"
    return record, None


def check_number_fields(fields: tuple[str, ...]) -> ResultCheck:
    """A :data:`ResultCheck` for results whose ``fields`` are finite numbers."""

    def check(result: Any) -> str | None:
        missing = [name for name in fields if name not in result]
        if missing:
            return f"result lacks {', '.join(missing)}"
        for name in fields:
            value = result[name]
            if isinstance(value, bool) or not isinstance(value, int | float):
                return f"result {name} = {value!r:.40} is not a number"
            if not math.isfinite(value):
                return f"result {name} = {value!r} is not finite"
        return None

    return check


def _rewrite(path: Path, keep: int) -> None:
    """Move the cut-off tail after the first ``keep`` bytes of ``path`` to its side file
    (appended, so earlier ones stay), then replace ``path`` by those bytes plus a final
    newline, all or nothing; say so on stderr."""
    data = read_bounded(path, "max_records_bytes", "results file")
    intact, tail = data[:keep], data[keep:]
    if intact and not intact.endswith(b"\n"):
        intact += b"\n"
    side = path.with_name(path.name + DAMAGED_SUFFIX)
    with _open_append(side) as handle:
        handle.write(tail + b"\n")
        handle.flush()
        os.fsync(handle.fileno())
    atomic_write(path, lambda target: target.write(intact))
    print(
        f"smca: note: {path} ended in a cut-off line ({len(tail)} bytes, as a killed run "
        f"leaves); it was moved to {side} and that run is done again",
        file=sys.stderr,
    )


_APPEND = os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_CLOEXEC | getattr(os, "O_NOFOLLOW", 0)


def _open_append(path: Path) -> IO[bytes]:
    """``path`` opened to append, never through a symbolic link, and only a regular file."""
    try:
        descriptor = os.open(path, _APPEND | getattr(os, "O_NONBLOCK", 0), 0o666)
    except OSError as error:
        reason = "is a symbolic link" if path.is_symlink() else error.strerror or str(error)
        raise OutputError(f"{path}: not written: {reason}") from None
    if not stat.S_ISREG(os.fstat(descriptor).st_mode):
        os.close(descriptor)
        raise OutputError(f"{path}: not written: not a regular file")
    return os.fdopen(descriptor, "ab")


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
        if self.path.is_symlink():
            raise OutputError(f"{self.path}: is a symbolic link; a sweep never writes through one")
        self.records, keep, self.lines = _scan(self.path)
        if keep is not None:
            _rewrite(self.path, keep)
        existed = self.path.exists()
        self._file = _open_append(self.path)
        if not existed:
            sync_directory(self.path.parent)

    def check(self, keys: Any, check_result: ResultCheck | None) -> None:
        """Refuse, naming its line, a stored record among ``keys`` whose result
        ``check_result`` finds wrong (what a summary could not read)."""
        if check_result is None:
            return
        for key in keys:
            record = self.records.get(key)
            if record is None:
                continue
            problem = check_result(record["result"])
            if problem is not None:
                raise damaged_line(self.path, self.lines.get(key, 0), problem)

    def append(self, record: dict[str, Any]) -> dict[str, Any]:
        """Write one record durably; return it as it reads back from disk."""
        line = json.dumps(record, ensure_ascii=False, default=_json_default, allow_nan=False)
        stored = json.loads(line)
        self._file.write((line + "\n").encode("utf-8"))
        self._file.flush()
        os.fsync(self._file.fileno())
        if stored["key"] not in self.records:
            self.records[stored["key"]] = stored
            self.lines[stored["key"]] = len(self.lines) + 1
        return stored

    def close(self) -> None:
        self._file.close()

    def __enter__(self) -> RecordLog:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
