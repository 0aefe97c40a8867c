"""Zip archives read within limits: a checkpoint, or the learner data inside one.

What an archive declares (member sizes, entry counts) can lie, so nothing is sized from
it: the central directory is bounded from the end record before :mod:`zipfile` parses
it, only stored and deflated members are read (a bzip2 or lzma member can expand a
thousandfold in one call), and every member's bytes are counted while decompressing.
"""

from __future__ import annotations

import os
import shutil
import struct
import zipfile
import zlib
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO

from smca.files.errors import InputFileError
from smca.files.reading import check_input_file
from smca.files.zip_names import MemberNameGuard
from smca.limits import ENVIRONMENT_VARIABLE, current_limits, describe_size, over_limit

_END_RECORD = struct.Struct("<4s4H2LH")
_END_SIGNATURE = b"PK\x05\x06"
_ZIP64_LOCATOR = struct.Struct("<4sLQL")
_ZIP64_END = struct.Struct("<4sQ2H2L4Q")
_ZIP64_SIGNATURE = (b"PK\x06\x07", b"PK\x06\x06")  # locator, end record
_DIRECTORY_BYTES_PER_MEMBER = 256
"""Room each member may take in the central directory (46 bytes and its name)."""
_CHUNK = 1 << 16
_READABLE = (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED)


class BoundedZip:
    """A zip file opened for bounded reading; use as a context manager.

    Args:
        path: the archive.
        what: what messages call it ("checkpoint", "learner data").
        size_limit: the :class:`~smca.limits.Limits` field that caps its size on disk.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        what: str = "archive",
        size_limit: str = "max_checkpoint_bytes",
    ) -> None:
        self.source = str(path)
        self.what = what
        size = check_input_file(path, size_limit, what)
        limits = current_limits()
        self._member_limit = limits.max_member_bytes
        self._handle: IO[bytes] = Path(path).open("rb")
        try:
            self._check_directory(size, limits.max_members)
            self._zip = zipfile.ZipFile(self._handle)
            self._check_members(limits.max_members)
        except BaseException as error:
            self._handle.close()
            if isinstance(error, Exception) and not isinstance(error, InputFileError):
                raise self.unreadable(error) from None  # whatever zipfile makes of it
            raise

    def unreadable(self, error: BaseException) -> InputFileError:
        detail = " ".join(str(error).split()) or type(error).__name__
        return InputFileError(f"{self.source}: not a readable {self.what} ({detail})")

    def _check_directory(self, size: int, max_members: int) -> None:
        """Bound the member list from the end record(s), before zipfile reads it whole."""
        tail_length = min(size, _END_RECORD.size + 65535)
        self._handle.seek(size - tail_length)
        tail = self._handle.read(tail_length)
        at = tail.rfind(_END_SIGNATURE)
        if at < 0 or len(tail) - at < _END_RECORD.size:
            raise InputFileError(f"{self.source}: not a readable {self.what} (not a zip archive)")
        record = _END_RECORD.unpack(tail[at : at + _END_RECORD.size])
        entries, directory_bytes = record[4], record[5]
        locator = at - _ZIP64_LOCATOR.size
        if locator >= 0 and tail[locator : locator + 4] == _ZIP64_SIGNATURE[0]:
            start = locator - _ZIP64_END.size  # where zipfile looks for it, too
            if start < 0 or tail[start : start + 4] != _ZIP64_SIGNATURE[1]:
                raise InputFileError(f"{self.source}: not a readable {self.what} (bad zip64)")
            zip64 = _ZIP64_END.unpack(tail[start : start + _ZIP64_END.size])
            entries, directory_bytes = zip64[7], zip64[8]
        if entries > max_members or directory_bytes > max_members * _DIRECTORY_BYTES_PER_MEMBER:
            raise InputFileError(
                f"{self.source}: a member list of {entries} members in "
                f"{describe_size(directory_bytes)}, more than the {max_members} members "
                f"allowed; if it is meant, raise it with {ENVIRONMENT_VARIABLE}=max_members=..."
            )

    def _check_members(self, max_members: int) -> None:
        infos = self._zip.infolist()
        if len(infos) > max_members:
            raise InputFileError(
                f"{self.source}: {len(infos)} members, more than the {max_members} allowed"
            )
        names = [info.filename for info in infos]
        if len(set(names)) != len(names):
            raise InputFileError(f"{self.source}: two members share a name")

    # --- reading ----------------------------------------------------------------------------

    def names(self) -> list[str]:
        return self._zip.namelist()

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name in self._zip.NameToInfo

    def _info(self, name: str) -> zipfile.ZipInfo:
        info = self._zip.NameToInfo.get(name) if isinstance(name, str) else None
        if info is None:
            raise InputFileError(f"{self.source}: no member {name!r}")
        if info.flag_bits & 0x1:
            raise InputFileError(f"{self.source}: member {name!r} is encrypted")
        if info.compress_type not in _READABLE:
            raise InputFileError(
                f"{self.source}: member {name!r} uses compression {info.compress_type}; "
                "only stored and deflated members are read"
            )
        return info

    @contextmanager
    def open(self, name: str, limit: str = "max_member_bytes") -> Iterator[CountedStream]:
        """A stream of member ``name`` that refuses to yield more bytes than the limit
        named ``limit`` (and never more than ``max_member_bytes``)."""
        limits = current_limits()
        if getattr(limits, limit) > self._member_limit:
            limit = "max_member_bytes"
        info = self._info(name)
        try:
            with self._zip.open(info) as raw:
                yield CountedStream(raw, limit, f"{self.source}: member {name!r}")
        except InputFileError:
            raise
        except (zipfile.BadZipFile, EOFError, OSError, ValueError, zlib.error) as error:
            raise self.unreadable(error) from None
        except (NotImplementedError, RuntimeError) as error:  # a method or flag zipfile lacks
            raise self.unreadable(error) from None

    def read(self, name: str, limit: str = "max_member_bytes") -> bytes:
        """All of member ``name``, counted while decompressing against ``limit``."""
        with self.open(name, limit) as stream:
            return stream.read_all()

    def extract(
        self,
        name: str,
        target: str | os.PathLike[str],
        member_names: Callable[[str], bool] | None = None,
    ) -> None:
        """Copy member ``name`` to the file ``target`` in chunks (never whole in memory).

        With ``member_names``, the member is itself a zip archive whose members must be
        names it accepts: one it refuses stops the copy before its bytes are written.
        """
        if member_names is None:
            with self.open(name) as stream, Path(target).open("wb") as out:
                shutil.copyfileobj(stream, out, _CHUNK)
            return
        guard = MemberNameGuard(member_names, f"{self.source}: member {name!r}")
        with self.open(name) as stream, Path(target).open("wb") as out:
            while piece := stream.read(_CHUNK):
                guard.feed(piece)
                out.write(piece)

    def members_are_stored(self) -> bool:
        """Whether every member is stored uncompressed with consistent sizes (as
        ``torch.save`` writes them): then reading costs no more than the file's size."""
        return all(
            info.compress_type == zipfile.ZIP_STORED and info.file_size == info.compress_size
            for info in self._zip.infolist()
        )

    def stored_bytes(self) -> int:
        return sum(info.compress_size for info in self._zip.infolist())

    def close(self) -> None:
        self._zip.close()
        self._handle.close()

    def __enter__(self) -> BoundedZip:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


class CountedStream:
    """A read-only stream that raises :class:`InputFileError` once more bytes have come
    out of it than the limit named ``limit_name`` allows."""

    def __init__(self, raw: IO[bytes], limit_name: str, source: str) -> None:
        self._raw = raw
        self.limit_name = limit_name
        self.limit = getattr(current_limits(), limit_name)
        self.count = 0
        self.source = source

    def read(self, size: int | None = -1) -> bytes:
        room = self.limit + 1 - self.count
        size = room if size is None or size < 0 else min(size, room)
        data = bytearray()
        while size > 0:
            piece = self._raw.read(min(size, _CHUNK))
            if not piece:
                break
            data += piece
            size -= len(piece)
        self.count += len(data)
        if self.count > self.limit:
            raise InputFileError(over_limit(f"{self.source} decompressed", None, self.limit_name))
        return bytes(data)

    def read_exactly(self, size: int) -> bytearray:
        data = bytearray()
        while len(data) < size:
            piece = self.read(min(size - len(data), _CHUNK * 16))
            if not piece:
                raise InputFileError(f"{self.source}: cut off (ends early)")
            data += piece
        return data

    def read_all(self) -> bytes:
        data = bytearray()
        while True:
            piece = self.read(_CHUNK * 16)
            if not piece:
                return bytes(data)
            data += piece

    def at_end(self) -> bool:
        return self._raw.read(1) == b""
