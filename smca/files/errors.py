"""The two ways a file can fail smca: it cannot be read as what it should be, or not written."""

from __future__ import annotations

from smca.core.errors import SmcaError


class InputFileError(SmcaError, ValueError):
    """A file could not be read within the limits, or is not what it should be. The
    message is one line that starts with the file's name."""


class OutputError(SmcaError, OSError):
    """A file could not be written; whatever was there before is left as it was."""
