"""``.npz`` files (as ``numpy.savez`` writes them) read within limits, pickle never allowed.

``numpy.load`` sizes each array from its ``.npy`` header and fills it from the member
as it decompresses, so a small file can claim, and then fill, gigabytes. Here a header
is parsed on its own, its dtype and element count are checked against the limits (and,
when the caller knows it, the shape it must have) before any allocation, and exactly
that many bytes are then read, counted while decompressing.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np
from numpy.lib import format as npy_format

from smca.files.archive import BoundedZip
from smca.files.errors import InputFileError
from smca.limits import current_limits, over_limit

_MAX_HEADER_BYTES = 10_000  # numpy's own default


class NpzReader:
    """The arrays of an ``.npz`` file, each read and checked on request.

    Args:
        path: the file.
        what: what messages call it.
        size_limit: the :class:`~smca.limits.Limits` field that caps its size on disk.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        what: str = "array file",
        size_limit: str = "max_member_bytes",
    ) -> None:
        self.source = str(path)
        self._zip = BoundedZip(path, what, size_limit)

    def __contains__(self, name: object) -> bool:
        return f"{name}.npy" in self._zip

    def names(self) -> list[str]:
        """The members, as the archive's directory lists them (nothing is read)."""
        return self._zip.names()

    def header(self, name: str) -> tuple[np.dtype, tuple[int, ...]]:
        """The dtype and shape array ``name`` declares, checked against the limits."""
        with self._zip.open(f"{name}.npy") as stream:
            return self._header(stream, name)[:2]

    def _header(self, stream: Any, name: str) -> tuple[np.dtype, tuple[int, ...], bool]:
        where = f"{self.source}: array {name!r}"
        try:
            version = npy_format.read_magic(stream)
            if version == (1, 0):
                shape, fortran, dtype = npy_format.read_array_header_1_0(
                    stream, max_header_size=_MAX_HEADER_BYTES
                )
            elif version == (2, 0):
                shape, fortran, dtype = npy_format.read_array_header_2_0(
                    stream, max_header_size=_MAX_HEADER_BYTES
                )
            else:
                raise ValueError(f"npy format version {version} is not read here")
        except (ValueError, TypeError, SyntaxError, OverflowError) as error:
            raise InputFileError(f"{where}: bad array header ({error})") from None
        if dtype.hasobject:
            raise InputFileError(f"{where}: holds Python objects (pickle), which are not read")
        if not all(isinstance(n, int) and n >= 0 for n in shape):
            raise InputFileError(f"{where}: bad shape {shape}")
        size = math.prod(shape) * dtype.itemsize
        if size > current_limits().max_array_bytes:
            raise InputFileError(
                over_limit(f"{where} of shape {shape} ({dtype})", size, "max_array_bytes")
            )
        return dtype, tuple(shape), bool(fortran)

    def array(
        self,
        name: str,
        dtype: np.dtype | str | None = None,
        shape: tuple[int, ...] | None = None,
        kind: str | None = None,
    ) -> np.ndarray:
        """Array ``name``; with ``dtype``, ``shape`` or ``kind`` (a dtype kind, ``"U"`` for
        text) given, a header that disagrees is refused before the data is read."""
        where = f"{self.source}: array {name!r}"
        if f"{name}.npy" not in self._zip:
            raise InputFileError(f"{where} is missing")
        with self._zip.open(f"{name}.npy") as stream:
            found_dtype, found_shape, fortran = self._header(stream, name)
            if dtype is not None and found_dtype != np.dtype(dtype):
                raise InputFileError(f"{where} is {found_dtype}, expected {np.dtype(dtype)}")
            if kind is not None and found_dtype.kind != kind:
                raise InputFileError(f"{where} is {found_dtype}, not of kind {kind!r}")
            if shape is not None and found_shape != tuple(shape):
                raise InputFileError(f"{where} has shape {found_shape}, expected {tuple(shape)}")
            count = math.prod(found_shape)
            data = stream.read_exactly(count * found_dtype.itemsize)
            if not stream.at_end():
                raise InputFileError(f"{where}: more data than its header declares")
        array = np.frombuffer(data, dtype=found_dtype, count=count)
        return array.reshape(found_shape, order="F" if fortran else "C")

    def text(self, name: str) -> str:
        """A 0-d text array (how ``savez`` stores a string), at most ``max_config_bytes``
        characters."""
        dtype, shape = self.header(name)
        where = f"{self.source}: array {name!r}"
        if dtype.kind != "U" or shape != ():
            raise InputFileError(f"{where} is not a text")
        if dtype.itemsize // 4 > current_limits().max_config_bytes:
            raise InputFileError(over_limit(f"{where}", dtype.itemsize // 4, "max_config_bytes"))
        return str(self.array(name, kind="U", shape=()))

    def integer(self, name: str) -> int:
        """A 0-d integer array, as a Python int."""
        value = self.array(name, shape=())
        if value.dtype.kind not in "iu":
            raise InputFileError(f"{self.source}: array {name!r} is not a whole number")
        return int(value)

    def close(self) -> None:
        self._zip.close()

    def __enter__(self) -> NpzReader:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
