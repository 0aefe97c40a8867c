"""Writing a file so that a reader sees the old one or the whole new one, never half.

The one atomic writer of smca: checkpoints, summaries, reports and graphs all go through
:func:`atomic_write`. It writes a temporary file beside the target, flushes it to disk,
gives it the old file's permissions (or the ones a new file would get) and renames it
over the target; on any failure, a full disk included, the temporary file is removed and
the target is left as it was. A write killed before it could clean up leaves its
temporary file, named with its pid; the next write to the same target removes it once
that process is gone. :func:`check_output_path` says before a run whether a path can be
written at all, so a long run is not lost to a typo at the end.
"""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

from smca.files.errors import OutputError


def _describe(error: OSError) -> str:
    return error.strerror or " ".join(str(error).split()) or type(error).__name__


def _new_file_mode() -> int:
    """The permissions ``open`` gives a new file: 0o666 less the umask."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def sync_directory(directory: Path) -> None:
    """Make a new or replaced directory entry survive a crash (a no-op where unsupported)."""
    try:
        descriptor = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(descriptor)
    except OSError:
        pass
    finally:
        os.close(descriptor)


def _temporary_prefix(target: Path) -> str:
    return f".{target.name}.{os.getpid()}."


def _remove_stale_temporaries(target: Path) -> None:
    """Remove the temporary files of writes to ``target`` whose writer was killed (their
    pid, in the name, no longer runs); a live writer's file is left alone."""
    try:
        names = os.listdir(target.parent)
    except OSError:
        return
    start = f".{target.name}."
    for name in names:
        if not (name.startswith(start) and name.endswith(".tmp")):
            continue
        pid = name[len(start) :].partition(".")[0]
        if not pid.isdigit() or int(pid) == os.getpid() or _running(int(pid)):
            continue
        try:
            os.unlink(target.parent / name)
        except OSError:
            pass


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # it exists (another user's process) or we cannot tell
        return True
    return True


def check_output_path(path: str | os.PathLike[str], what: str = "output") -> Path:
    """Refuse, before any work, a path that cannot be written: a folder, a missing or
    unwritable folder to put it in, or a read-only file. Returns the path."""
    target = Path(path)
    if str(path) == "":
        raise OutputError(f"no file name given for the {what}")
    if target.is_dir():
        raise OutputError(f"{path}: is a folder; give the {what} a file name")
    if target.exists() and not target.is_file():
        return target  # a device or pipe (/dev/stdout): written in place, checked when written
    real = target.resolve() if target.is_symlink() else target
    folder = real.parent
    if not folder.exists():
        raise OutputError(f"{path}: the folder {folder} does not exist (create it first)")
    if not folder.is_dir():
        raise OutputError(f"{path}: {folder} is not a folder")
    if real.exists() and not os.access(real, os.W_OK):
        raise OutputError(f"{path}: the file is read-only")
    try:
        descriptor, probe = tempfile.mkstemp(
            dir=folder, prefix=_temporary_prefix(real), suffix=".tmp"
        )
    except OSError as error:
        raise OutputError(f"{path}: cannot write in {folder}: {_describe(error)}") from None
    os.close(descriptor)
    os.unlink(probe)
    return target


def check_output_folder(path: str | os.PathLike[str], what: str = "results") -> Path:
    """Refuse, before any work, a results folder that cannot be written: a file in its
    place, or (when it does not exist yet) no writable folder to create it in."""
    folder = Path(path)
    if str(path) == "":
        raise OutputError(f"no folder given for the {what}")
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{path}: is a file, not a folder for the {what}")
    existing = folder
    while not existing.exists():
        if existing.parent == existing:
            break
        existing = existing.parent
    if not existing.is_dir():
        raise OutputError(f"{path}: {existing} is not a folder")
    try:
        descriptor, probe = tempfile.mkstemp(dir=existing, prefix=".smca-probe.", suffix=".tmp")
    except OSError as error:
        raise OutputError(f"{path}: cannot write in {existing}: {_describe(error)}") from None
    os.close(descriptor)
    os.unlink(probe)
    return folder


def atomic_write(path: str | os.PathLike[str], write: Callable[[BinaryIO], None]) -> None:
    """Write ``path`` through ``write(handle)``, all or nothing.

    ``write`` gets a binary file opened on a temporary file in the target's folder. An
    error raised by ``write`` propagates unchanged; a failure of the file system (no
    space, no permission, no folder) becomes one :class:`OutputError` line. Either way
    the temporary file is gone and ``path`` is untouched. An existing target keeps its
    permission bits; a symbolic link is followed, so the file it points to is replaced.
    A device or pipe (``/dev/stdout``) is written in place.
    """
    target = Path(path)
    if target.exists() and not target.is_file() and not target.is_dir():
        _write_in_place(target, write)
        return
    real = target.resolve() if target.is_symlink() else target
    try:
        mode = stat.S_IMODE(real.stat().st_mode)
    except FileNotFoundError:
        mode = _new_file_mode()
    except OSError as error:
        raise OutputError(f"{path}: not written: {_describe(error)}") from None
    _remove_stale_temporaries(real)
    try:
        descriptor, temporary = tempfile.mkstemp(
            dir=real.parent, prefix=_temporary_prefix(real), suffix=".tmp"
        )
    except OSError as error:
        raise OutputError(f"{path}: not written: {_describe(error)}") from None
    try:
        with os.fdopen(descriptor, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(temporary, mode)
        os.replace(temporary, real)
    except BaseException as error:
        Path(temporary).unlink(missing_ok=True)
        if isinstance(error, OSError) and error.errno in _FILE_SYSTEM_ERRORS:
            raise OutputError(f"{path}: not written: {_describe(error)}") from None
        raise
    sync_directory(real.parent)


_FILE_SYSTEM_ERRORS = {
    errno.ENOSPC,
    errno.EDQUOT,
    errno.EFBIG,
    errno.EACCES,
    errno.EPERM,
    errno.EROFS,
    errno.ENOENT,
    errno.EISDIR,
    errno.ENOTDIR,
    errno.EIO,
    errno.ENAMETOOLONG,
}
"""Errors of the file system, as opposed to errors of the code that writes the data."""


def _write_in_place(target: Path, write: Callable[[BinaryIO], None]) -> None:
    try:
        with target.open("wb") as handle:
            write(handle)
            handle.flush()
    except OSError as error:
        if error.errno in _FILE_SYSTEM_ERRORS:
            raise OutputError(f"{target}: not written: {_describe(error)}") from None
        raise


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """:func:`atomic_write` of ``text`` as UTF-8."""
    data = text.encode("utf-8")
    atomic_write(path, lambda handle: handle.write(data))
