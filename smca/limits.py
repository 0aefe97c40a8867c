"""How much smca reads from a file it is handed, and how much memory a config may ask for.

Every reader checks these limits against what it measures (the size the file system
reports, bytes counted while decompressing, an array header parsed before anything is
allocated), never against what a file says about itself. The defaults fit every run the
project ships with room to spare; a larger study raises one with the environment
variable ``SMCA_LIMITS`` (``SMCA_LIMITS="max_world_bytes=8GiB max_nesting=200"``), read
once per process so that sweep workers inherit it, or in Python with :func:`use_limits`.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from smca.core.errors import SmcaError

ENVIRONMENT_VARIABLE = "SMCA_LIMITS"

KiB, MiB, GiB = 2**10, 2**20, 2**30


class LimitsError(SmcaError, ValueError):
    """``SMCA_LIMITS`` (or a change to the limits) names an unknown limit or a bad value."""


class Limits(BaseModel):
    """Upper bounds on input files and on the memory a config may ask for (all ours)."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    max_checkpoint_bytes: int = Field(1 * GiB, ge=1)
    """Largest checkpoint file, by its size on disk (checked before reading)."""
    max_config_bytes: int = Field(16 * MiB, ge=1)
    """Largest config file (world, mind, link, field; TOML or JSON), and largest JSON text
    inside a checkpoint (manifest, learner config, run-time state)."""
    max_records_bytes: int = Field(256 * MiB, ge=1)
    """Largest results file of a sweep (JSON lines), by its size on disk."""
    max_member_bytes: int = Field(512 * MiB, ge=1)
    """Most bytes one member of a zip archive may decompress to, counted while
    decompressing (the size the archive declares is not trusted)."""
    max_members: int = Field(4096, ge=1)
    """Most members in a zip archive (checkpoint, learner data)."""
    max_array_bytes: int = Field(512 * MiB, ge=1)
    """Largest array in a checkpoint (elements x item size, from its header, before any
    allocation)."""
    max_nesting: int = Field(64, ge=1)
    """Deepest nesting of tables and arrays in a JSON or TOML document (checked before
    parsing)."""
    max_world_bytes: int = Field(1 * GiB, ge=1)
    """Most memory a classic world config may ask for, estimated from its grid and robots
    before anything is allocated."""
    max_learner_bytes: int = Field(256 * MiB, ge=1)
    """Most memory a learner config may ask for: a dense Q-table, or a deep learner's
    network, optimiser state and replay memory."""


_UNITS = {"": 1, "b": 1, "k": KiB, "kb": KiB, "kib": KiB, "m": MiB, "mb": MiB, "mib": MiB}
_UNITS.update({"g": GiB, "gb": GiB, "gib": GiB})
_VALUE = re.compile(r"^\s*(\d+)\s*([a-zA-Z]*)\s*$")


def parse_limits(text: str, base: Limits | None = None) -> Limits:
    """``base`` (default: the defaults) changed by ``"name=value ..."`` (comma or space
    separated; sizes may end in KiB, MiB or GiB)."""
    changes: dict[str, Any] = {}
    for item in re.split(r"[,\s]+", text.strip()):
        if not item:
            continue
        name, equals, value = item.partition("=")
        if not equals:
            raise LimitsError(f"{ENVIRONMENT_VARIABLE}: expected name=value, got {item!r}")
        if name not in Limits.model_fields:
            raise LimitsError(
                f"{ENVIRONMENT_VARIABLE}: unknown limit {name!r}; limits are "
                f"{', '.join(Limits.model_fields)}"
            )
        match = _VALUE.match(value)
        if match is None or match.group(2).lower() not in _UNITS:
            raise LimitsError(
                f"{ENVIRONMENT_VARIABLE}: {name}: expected a whole number (with KiB, MiB or "
                f"GiB for sizes), got {value!r}"
            )
        changes[name] = int(match.group(1)) * _UNITS[match.group(2).lower()]
    return _changed(base or Limits(), changes, ENVIRONMENT_VARIABLE)


def _changed(base: Limits, changes: dict[str, Any], source: str) -> Limits:
    try:
        return Limits.model_validate({**base.model_dump(), **changes})
    except ValidationError as error:
        first = error.errors(include_url=False)[0]
        where = ".".join(str(part) for part in first["loc"])
        raise LimitsError(f"{source}: {where}: {first['msg']}") from None


_current: Limits | None = None


def current_limits() -> Limits:
    """The limits in force: ``SMCA_LIMITS`` over the defaults, unless :func:`use_limits`
    or :func:`set_limits` changed them."""
    global _current
    if _current is None:
        _current = parse_limits(os.environ.get(ENVIRONMENT_VARIABLE, ""))
    return _current


def set_limits(limits: Limits) -> None:
    """Put ``limits`` in force for the rest of this process."""
    global _current
    _current = limits


@contextmanager
def use_limits(**changes: int) -> Iterator[Limits]:
    """Change some limits inside a ``with`` block: ``with use_limits(max_nesting=200):``."""
    global _current
    before = current_limits()
    _current = _changed(before, changes, "limits")
    try:
        yield _current
    finally:
        _current = before


def describe_size(count: float) -> str:
    """``1536`` -> ``'1.5 KiB'``: sizes in messages, in binary units."""
    if count < 1024:
        return f"{count:.0f} B"
    for unit in ("KiB", "MiB", "GiB", "TiB", "PiB"):
        count /= 1024
        if count < 1024 or unit == "PiB":
            break
    return f"{count:.1f} {unit}"


def over_limit(what: str, amount: int | None, name: str) -> str:
    """The message for ``what`` (of ``amount`` bytes, None: not known, only that it is
    more) over the limit ``name``, with how to raise it."""
    limit = getattr(current_limits(), name)
    size = "" if amount is None else f" ({describe_size(amount)})"
    return (
        f"{what}{size} is over the {describe_size(limit)} limit; if it is meant, raise "
        f"it with {ENVIRONMENT_VARIABLE}={name}=..."
    )
