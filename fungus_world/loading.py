"""Loading pydantic configs from TOML, JSON or plain mappings, with one-line errors.

Every config of the testbed (world, field, link) loads the same way: ``from_file`` reads
a ``.toml`` or ``.json`` file (optionally one table of it), ``from_mapping`` validates,
and every failure is one :class:`~fungus_world.errors.ConfigError` line naming the file
and the field.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any, ClassVar

from pydantic import ValidationError

from fungus_world.errors import ConfigError
from smca.files import InputFileError, read_document


class LoadableConfig:
    """Mixin for pydantic configs (put it before ``BaseModel``): ``from_mapping``,
    ``from_file``, and constructors whose validation errors are one ``ConfigError``."""

    config_name: ClassVar[str] = "config"
    """What error messages call this config ("world", "field", ...)."""

    def __init__(self, /, **data: Any) -> None:
        try:
            super().__init__(**data)
        except ValidationError as exc:
            raise ConfigError(describe(exc)) from None

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], source: str | None = None):
        """Validate a plain mapping (parsed TOML/JSON); ``source`` names it in errors."""
        if not isinstance(data, Mapping):
            raise ConfigError(
                _prefix(source, f"a {cls.config_name} config must be a table of fields")
            )
        try:
            return cls.model_validate(dict(data))
        except ValidationError as exc:
            raise ConfigError(describe(exc, source)) from None

    @classmethod
    def from_file(cls, path: str | Path, section: str | None = None):
        """Load a ``.toml`` or ``.json`` file; ``section`` picks a table inside it."""
        data = read_table(path)
        if section is not None:
            if section not in data:
                raise ConfigError(f"{path}: no [{section}] table")
            data = data[section]
        return cls.from_mapping(data, source=str(path))


def read_table(path: str | Path) -> dict[str, Any]:
    """The top-level table of a TOML or JSON file, read within the limits of
    :mod:`smca.limits` (file size, nesting depth), with one-line errors."""
    suffix = Path(path).suffix.lower()
    if suffix not in (".toml", ".json"):
        raise ConfigError(f"{path}: unknown config format {suffix!r} (use .toml or .json)")
    try:
        data = read_document(path, "config file")
    except InputFileError as error:
        raise ConfigError(str(error)) from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: a config must be a table of fields")
    return data


def describe(exc: ValidationError, source: str | None = None) -> str:
    """One line per pydantic error joined by '; ', each as ``field.path: message``."""
    parts = []
    for error in exc.errors(include_url=False):
        where = ".".join(str(part) for part in error["loc"])
        message = _one_line(error["msg"].removeprefix("Value error, "))
        parts.append(f"{where}: {message}" if where else message)
    return _prefix(source, "; ".join(parts))


def _prefix(source: str | None, message: str) -> str:
    return f"{source}: {message}" if source else message


def _one_line(text: str) -> str:
    return " ".join(text.split())
