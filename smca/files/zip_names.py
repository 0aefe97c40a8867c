"""The member names of a zip archive read from its bytes as they stream past.

A learner's data sits as one member inside a mind checkpoint; it is copied out before
its learner reads it. Watching the local headers while copying lets a member that no
save writes be refused before its bytes are written anywhere, however large it is. An
archive that writes a member's size after its data (``torch.save`` does) can be followed
only to that member: the rest is named in its central directory, which the learner's own
``load`` checks before it reads anything.
"""

from __future__ import annotations

import struct
from collections.abc import Callable

from smca.files.errors import InputFileError

_LOCAL = struct.Struct("<4s5H3L2H")
_LOCAL_SIGNATURE = b"PK\x03\x04"
_END_OF_MEMBERS = (b"PK\x01\x02", b"PK\x05\x05", b"PK\x06\x06", b"PK\x05\x06")
_ZIP64_EXTRA = 0x0001
_DATA_DESCRIPTOR_FLAG = 0x8
_UNKNOWN_SIZE = 0xFFFFFFFF


class MemberNameGuard:
    """Fed an archive's bytes in order, raises :class:`InputFileError` at the first
    local header whose name ``allowed`` refuses (before that member's bytes are fed on).

    Args:
        allowed: whether a member name is one a save writes.
        source: what messages call the archive.
    """

    def __init__(self, allowed: Callable[[str], bool], source: str) -> None:
        self.allowed, self.source = allowed, source
        self._pending = b""  # bytes of a header not yet complete
        self._skip = 0  # member data still to pass
        self._done = False  # the central directory has begun

    def feed(self, data: bytes) -> None:
        view = memoryview(data)
        while view and not self._done:
            if self._skip:
                step = min(self._skip, len(view))
                self._skip -= step
                view = view[step:]
                continue
            before = len(self._pending)
            self._pending += bytes(view[: _LOCAL.size + 65535 * 2 - before])
            end = self._header()
            if end is None:  # the header continues in the next piece
                return
            self._pending = b""
            view = view[end - before :]

    def _header(self) -> int | None:
        """Parse the header the pending bytes begin with: its length, or None while it
        is incomplete."""
        buffered = self._pending
        if len(buffered) < 4:
            return None
        if buffered[:4] in _END_OF_MEMBERS:
            self._done = True
            return len(buffered)
        if buffered[:4] != _LOCAL_SIGNATURE:
            raise InputFileError(f"{self.source}: not a zip archive's member layout")
        if len(buffered) < _LOCAL.size:
            return None
        fields = _LOCAL.unpack_from(buffered)
        flags, compressed, name_length, extra_length = fields[2], fields[7], fields[9], fields[10]
        end = _LOCAL.size + name_length + extra_length
        if len(buffered) < end:
            return None
        name = buffered[_LOCAL.size : _LOCAL.size + name_length].decode("utf-8", "replace")
        if not self.allowed(name):
            raise InputFileError(f"{self.source}: holds {name!r}, which no save writes")
        if compressed == _UNKNOWN_SIZE:
            compressed = _zip64_size(buffered[_LOCAL.size + name_length : end], fields[8])
            if compressed is None:
                raise InputFileError(f"{self.source}: member {name!r} has a bad zip64 size")
        if flags & _DATA_DESCRIPTOR_FLAG:  # its size follows its data (torch.save's way):
            self._done = True  # the rest is named only in the directory the reader checks
            return end
        self._skip = compressed
        return end


def _zip64_size(extra: bytes, uncompressed: int) -> int | None:
    """The compressed size from a zip64 extra field (after the uncompressed size when
    that one is unknown too)."""
    at = 0
    while at + 4 <= len(extra):
        kind, length = struct.unpack_from("<2H", extra, at)
        body = extra[at + 4 : at + 4 + length]
        if kind == _ZIP64_EXTRA:
            index = 8 if uncompressed == _UNKNOWN_SIZE else 0
            if len(body) < index + 8:
                return None
            return struct.unpack_from("<Q", body, index)[0]
        at += 4 + length
    return None
