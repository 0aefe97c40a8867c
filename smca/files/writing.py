"""Writing a file so that a reader sees the old one or the whole new one, never half.

The one atomic writer of smca: checkpoints, summaries, reports and graphs all go through
:func:`atomic_write`. It writes a temporary file beside the target, flushes it to disk,
gives it the old file's permissions (or the ones a new file would get) and renames it
over the target; on any failure, a full disk included, the temporary file is removed and
the target is left as it was. A write killed before it could clean up leaves its
temporary file, named with its pid; the next write to the same target removes it once
that process is gone. :func:`check_output_path` says before a run whether a path can be
written at all, so a long run is not lost to a typo at the end, and
:func:`check_distinct_paths` that no output lands on another output or on an input.
Nothing is written through a symbolic link or into a device or pipe.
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


_NAME_KEPT = 100
"""Characters of the target's name a temporary file's name keeps (a name near the file
system's 255 would not leave room for the rest)."""


def _temporary_prefix(target: Path) -> str:
    return f".{target.name[:_NAME_KEPT]}.{os.getpid()}."


def _remove_stale_temporaries(target: Path) -> None:
    """Remove the temporary files of writes to ``target`` whose writer was killed (their
    pid, in the name, no longer runs); a live writer's file is left alone."""
    try:
        names = os.listdir(target.parent)
    except OSError:
        return
    start = f".{target.name[:_NAME_KEPT]}."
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


def _lstat(path: str | os.PathLike[str], what: str) -> os.stat_result | None:
    """The entry at ``path`` itself (a link is not followed), or None if there is none;
    a name the file system refuses (too long, a loop of links) is one :class:`OutputError`."""
    try:
        return os.lstat(path)
    except FileNotFoundError:
        return None
    except OSError as error:
        if error.errno == errno.ENOTDIR:  # the folder is a file: said by the folder check
            return None
        raise OutputError(f"{path}: cannot be the {what}: {_describe(error)}") from None


def _refuse_special(path: str | os.PathLike[str], info: os.stat_result, what: str) -> None:
    """Only a regular file (or a new name) is written: never through a symbolic link,
    never into a folder, a device or a pipe (a FIFO would block for its reader)."""
    mode = info.st_mode
    if stat.S_ISLNK(mode):
        raise OutputError(
            f"{path}: is a symbolic link; smca never writes through a link, so give the "
            f"{what} the path of a regular file"
        )
    if stat.S_ISDIR(mode):
        raise OutputError(f"{path}: is a folder; give the {what} a file name")
    if not stat.S_ISREG(mode):
        kind = "a pipe" if stat.S_ISFIFO(mode) else "a device or socket"
        raise OutputError(f"{path}: is {kind}, not a regular file; give the {what} a file name")


def check_output_path(path: str | os.PathLike[str], what: str = "output") -> Path:
    """Refuse, before any work, a path that cannot be written: a folder, a symbolic link,
    a device or pipe, a missing or unwritable folder to put it in, or a read-only file.
    Returns the path."""
    target = Path(path)
    if str(path) == "":
        raise OutputError(f"no file name given for the {what}")
    info = _lstat(target, what)
    if info is not None:
        _refuse_special(path, info, what)
    folder = target.parent
    try:
        folder_info = os.stat(folder)
    except FileNotFoundError:
        raise OutputError(f"{path}: the folder {folder} does not exist (create it first)") from None
    except OSError as error:
        if error.errno == errno.ENOTDIR:
            raise OutputError(f"{path}: {folder} is not a folder") from None
        raise OutputError(f"{path}: cannot be the {what}: {_describe(error)}") from None
    if not stat.S_ISDIR(folder_info.st_mode):
        raise OutputError(f"{path}: {folder} is not a folder")
    if info is not None and not os.access(target, os.W_OK):
        raise OutputError(f"{path}: the file is read-only")
    try:
        descriptor, probe = tempfile.mkstemp(
            dir=folder, prefix=_temporary_prefix(target), suffix=".tmp"
        )
    except OSError as error:
        raise OutputError(f"{path}: cannot write in {folder}: {_describe(error)}") from None
    os.close(descriptor)
    os.unlink(probe)
    return target


def check_distinct_paths(
    outputs: dict[str, str | os.PathLike[str] | None],
    inputs: dict[str, str | os.PathLike[str] | None] | None = None,
) -> None:
    """Refuse, before any work, one file named for two outputs, or for an input and an
    output (``--save c.toml --config c.toml``): the second write, or the write over the
    input, would lose a file. Keys are what messages call each path (``"--save"``)."""
    seen: dict[tuple, str] = {}
    for role, paths in (("output", outputs), ("input", inputs or {})):
        for name, path in paths.items():
            if path is None or str(path) == "":
                continue
            key = _identity(path)
            if key in seen:
                first = seen[key]
                if role == "input":
                    raise OutputError(
                        f"{path}: given to {first} and to {name}; an output never replaces "
                        "an input, so write it under another name"
                    )
                raise OutputError(
                    f"{path}: given to both {first} and {name}; each output needs its own file"
                )
            if role == "output":
                seen[key] = name


def _identity(path: str | os.PathLike[str]) -> tuple:
    """What makes two paths one file: the device and inode when it exists (hard links,
    links to it, ``./x`` and ``x``), else the absolute normalised path."""
    try:
        info = os.stat(path)
        return ("inode", info.st_dev, info.st_ino)
    except OSError:
        return ("path", os.path.normcase(os.path.abspath(os.path.realpath(path))))


def check_output_folder(path: str | os.PathLike[str], what: str = "results") -> Path:
    """Refuse, before any work, a results folder that cannot be written: a file in its
    place, or (when it does not exist yet) no writable folder to create it in."""
    folder = Path(path)
    if str(path) == "":
        raise OutputError(f"no folder given for the {what}")
    existing, info = folder, None
    while info is None:  # the folder, or the nearest folder above it that exists
        try:
            info = os.stat(existing)
        except FileNotFoundError:
            if existing.parent == existing:
                break
            existing = existing.parent
        except OSError as error:  # a name too long, a loop of links, a file on the way
            reason = _describe(error)
            raise OutputError(f"{path}: cannot be the folder for the {what}: {reason}") from None
    if existing == folder and info is not None and not stat.S_ISDIR(info.st_mode):
        raise OutputError(f"{path}: is a file, not a folder for the {what}")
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
    permission bits. Only a regular file is replaced: a symbolic link, a folder, a device
    or a pipe at ``path`` is refused (the final rename never follows a link either).
    """
    target = Path(path)
    info = _lstat(target, "output")
    if info is not None:
        _refuse_special(path, info, "output")
        mode = stat.S_IMODE(info.st_mode)
    else:
        mode = _new_file_mode()
    _remove_stale_temporaries(target)
    try:
        descriptor, temporary = tempfile.mkstemp(
            dir=target.parent, prefix=_temporary_prefix(target), suffix=".tmp"
        )
    except OSError as error:
        raise OutputError(f"{path}: not written: {_describe(error)}") from None
    try:
        with os.fdopen(descriptor, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(temporary, mode)
        os.replace(temporary, target)
    except BaseException as error:
        Path(temporary).unlink(missing_ok=True)
        if isinstance(error, OSError) and error.errno in _FILE_SYSTEM_ERRORS:
            raise OutputError(f"{path}: not written: {_describe(error)}") from None
        raise
    sync_directory(target.parent)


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
    errno.ELOOP,
}
"""Errors of the file system, as opposed to errors of the code that writes the data."""


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """:func:`atomic_write` of ``text`` as UTF-8."""
    data = text.encode("utf-8")
    atomic_write(path, lambda handle: handle.write(data))
