"""One sweep at a time per results folder: a lock file that names its owner.

Two sweeps writing one folder would both run the seeds that are missing and append the
same records twice. A sweep holds the lock file ``.smca-sweep.lock`` in its folder: an
operating-system lock on the open file (``flock``), which the kernel drops when the
process ends however it ends, with the owner's pid, host and start time written inside
for the message a second sweep gets. A lock file left behind by a dead process is
therefore not locked, and the next sweep takes it over. Within one process the lock is
re-entrant, so a command may hold its folder around a sweep that locks it again.
"""

from __future__ import annotations

import errno
import json
import os
import socket
import stat
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from smca.core.errors import SmcaError
from smca.files import OutputError

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: sweeps are not locked
    fcntl = None  # type: ignore[assignment]

LOCK_NAME = ".smca-sweep.lock"
_OWNER_BYTES = 4096
_held: dict[Path, int] = {}


class FolderInUseError(SmcaError, RuntimeError):
    """Another sweep is writing to the results folder."""


def _owner(descriptor: int) -> str:
    try:
        os.lseek(descriptor, 0, os.SEEK_SET)
        owner = json.loads(os.read(descriptor, _OWNER_BYTES))
        pid, host, since = int(owner["pid"]), str(owner["host"]), float(owner["since"])
    except (OSError, ValueError, KeyError, TypeError):
        return "another process"
    started = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(since))
    return f"process {pid} on {host}, since {started}"


_FLAGS = os.O_RDWR | os.O_CREAT | os.O_CLOEXEC | getattr(os, "O_NOFOLLOW", 0)
_FLAGS |= getattr(os, "O_NONBLOCK", 0)  # a pipe in its place must not block the open


def _open_lock_file(path: Path) -> int:
    """``path`` opened (created if missing) as a regular file of its own: a symbolic link
    there is never followed (its target would be truncated), and a folder, pipe or
    device there is refused, each as one :class:`~smca.files.OutputError` line."""
    try:
        descriptor = os.open(path, _FLAGS, 0o644)
    except OSError as error:
        if error.errno == errno.ELOOP or path.is_symlink():
            reason = "is a symbolic link; a sweep never writes through one"
        elif error.errno == errno.EISDIR:
            reason = "is a folder"
        else:
            reason = f"cannot be opened: {error.strerror or type(error).__name__}"
        raise OutputError(
            f"{path}: {reason}; the sweep's lock file must be a plain file of its own "
            "(remove what is there)"
        ) from None
    if not stat.S_ISREG(os.fstat(descriptor).st_mode):
        os.close(descriptor)
        raise OutputError(
            f"{path}: is not a regular file; the sweep's lock file must be a plain file "
            "of its own (remove what is there)"
        )
    return descriptor


def _open_locked(path: Path) -> int:
    """A descriptor of ``path`` holding its lock, or :class:`FolderInUseError`."""
    while True:
        descriptor = _open_lock_file(path)
        try:
            fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            owner = _owner(descriptor)
            os.close(descriptor)
            raise FolderInUseError(
                f"{path.parent} is in use by another sweep ({owner}; lock file {path}); "
                "wait for it to finish, or give this one another --out"
            ) from None
        try:  # the last owner may have removed the file between our open and our lock
            if os.stat(path).st_ino == os.fstat(descriptor).st_ino:
                return descriptor
        except FileNotFoundError:
            pass
        os.close(descriptor)


@contextmanager
def folder_lock(folder: str | os.PathLike[str]) -> Iterator[Path]:
    """Hold ``folder`` (created if missing) for one sweep; raise :class:`FolderInUseError`
    if another process holds it."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    key = folder.resolve()
    path = folder / LOCK_NAME
    if key in _held or fcntl is None:
        _held[key] = _held.get(key, 0) + 1
        try:
            yield path
        finally:
            _held[key] -= 1
            if not _held[key]:
                del _held[key]
        return
    descriptor = _open_locked(path)
    try:
        owner = {"pid": os.getpid(), "host": socket.gethostname(), "since": time.time()}
        os.ftruncate(descriptor, 0)
        os.write(descriptor, json.dumps(owner).encode())
        _held[key] = 1
        yield path
    finally:
        _held.pop(key, None)
        try:
            os.unlink(path)  # while still locked, so no one locks a file that is going
        except OSError:
            pass
        os.close(descriptor)
