"""Reading a whole file, after the file system (not the file) says it is small enough."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from smca.files.errors import InputFileError
from smca.limits import current_limits, over_limit


def check_input_file(path: str | os.PathLike[str], limit: str, what: str = "file") -> int:
    """The size of regular file ``path``, checked against the limit named ``limit``
    (a field of :class:`~smca.limits.Limits`) before anything is read."""
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise InputFileError(f"{path}: no such file") from None
    except OSError as error:
        raise InputFileError(f"{path}: cannot be read: {error.strerror}") from None
    if stat.S_ISDIR(info.st_mode):
        raise InputFileError(f"{path}: is a folder, not a {what}")
    if not stat.S_ISREG(info.st_mode):
        raise InputFileError(f"{path}: not a regular file, so not a {what}")
    if info.st_size > getattr(current_limits(), limit):
        raise InputFileError(f"{path}: " + over_limit(f"the {what}", info.st_size, limit))
    return info.st_size


def read_bounded(path: str | os.PathLike[str], limit: str, what: str = "file") -> bytes:
    """The bytes of ``path``: its size checked first, and never more than the limit read
    (a file that grows while read, or a /proc file that reports size 0, stops there)."""
    check_input_file(path, limit, what)
    cap = getattr(current_limits(), limit)
    try:
        with Path(path).open("rb") as handle:
            data = handle.read(cap + 1)
    except OSError as error:
        raise InputFileError(f"{path}: cannot be read: {error.strerror}") from None
    if len(data) > cap:
        raise InputFileError(f"{path}: " + over_limit(f"the {what}", None, limit))
    return data
