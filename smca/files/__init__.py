"""The files smca is handed and the files it writes: read within limits, written atomically.

Readers measure what they read (the size on disk, bytes counted while decompressing,
array headers and nesting depth before anything is built) and compare it with
:mod:`smca.limits`; what a file says about itself is never trusted. Every failure is one
:class:`InputFileError` (reading) or :class:`OutputError` (writing) line that names the
file.
"""

from smca.files.archive import BoundedZip
from smca.files.arrays import NpzReader
from smca.files.documents import nesting_depth, parse_json, parse_toml, read_document
from smca.files.errors import InputFileError, OutputError
from smca.files.reading import check_input_file, read_bounded
from smca.files.writing import (
    atomic_write,
    atomic_write_text,
    check_distinct_paths,
    check_output_folder,
    check_output_path,
)

__all__ = [
    "BoundedZip",
    "InputFileError",
    "NpzReader",
    "OutputError",
    "atomic_write",
    "atomic_write_text",
    "check_distinct_paths",
    "check_input_file",
    "check_output_folder",
    "check_output_path",
    "nesting_depth",
    "parse_json",
    "parse_toml",
    "read_bounded",
    "read_document",
]
