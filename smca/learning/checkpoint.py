"""Checkpoint plumbing shared by the learners: one error type and an atomic write.

A checkpoint is data, never code. Learners write plain arrays and tensors (``numpy.savez``,
``torch.save`` of a dict of tensors) and read them back with pickle switched off
(``numpy.load(allow_pickle=False)``, ``torch.load(weights_only=True)``). Whatever goes
wrong while reading (a truncated or corrupt file, a wrong format version, a file from
another learner, a pickle that would run code) surfaces as one :class:`CheckpointError`.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

from smca.core.errors import SmcaError

FORMAT_VERSION = 1
"""Version of the learner checkpoint layout; bump it when the layout changes."""


class CheckpointError(SmcaError, ValueError):
    """A learner checkpoint could not be read: missing, truncated, corrupt, hostile or of
    another format or version. Nothing in the file was executed."""


def atomic_write(path: str | os.PathLike[str], write: Callable[[BinaryIO], None]) -> None:
    """Write a file so that readers see either the old file or the complete new one.

    ``write`` receives a binary file object opened on a temporary file in the same
    directory; once it returns, the data is flushed to disk and the temporary file is
    renamed over ``path`` with :func:`os.replace` (atomic on POSIX and Windows). If
    ``write`` raises, the temporary file is removed and ``path`` is left untouched.
    """
    target = Path(path)
    fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp_name, target)
    except BaseException:
        Path(tmp_name).unlink(missing_ok=True)
        raise


def check_header(found_format: object, found_version: object, expected_format: str) -> None:
    """Raise :class:`CheckpointError` unless a checkpoint names the expected format and
    the current :data:`FORMAT_VERSION`."""
    if found_format != expected_format:
        raise CheckpointError(f"not a {expected_format!r} checkpoint (format {found_format!r})")
    if found_version != FORMAT_VERSION:
        raise CheckpointError(
            f"checkpoint format version {found_version!r} is not supported "
            f"(this smca reads version {FORMAT_VERSION})"
        )
