"""The testbed's error types, so callers (the CLI above all) catch one class per failure."""

from __future__ import annotations


class ConfigError(ValueError):
    """A world configuration could not be read or is invalid.

    The message is one line that names the file (when there is one) and the field,
    e.g. ``world.toml: size: Input should be greater than 0``, so the CLI can print it
    as it is and exit.
    """
