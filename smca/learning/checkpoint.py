"""Checkpoint plumbing shared by the learners: one error type, bounded reading, checks.

A checkpoint is data, never code. Learners write plain arrays and tensors (``numpy.savez``,
``torch.save`` of a dict of tensors) and read them back with pickle switched off and
within the limits of :mod:`smca.limits` (arrays through :class:`~smca.files.NpzReader`,
sized from their headers before allocation; torch files only when every member is
stored and the whole fits the limits). What a run cannot have written (NaN or infinite
values, a run-time setting outside its config's range, arrays of another shape) is
refused too. Whatever goes wrong surfaces as one :class:`CheckpointError`.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from smca.core.errors import SmcaError
from smca.files import BoundedZip, NpzReader, atomic_write, parse_json
from smca.limits import current_limits, over_limit

FORMAT_VERSION = 1
"""Version of the learner checkpoint layout; bump it when the layout changes."""

__all__ = [
    "FORMAT_VERSION",
    "CheckpointError",
    "atomic_write",
    "check_finite",
    "check_header",
    "check_members",
    "check_learner_bytes",
    "check_rows",
    "check_runtime",
    "saved_count",
    "check_tensor_storage",
    "check_torch_file",
    "check_torch_storages",
    "npz_member_names",
    "torch_member_names",
    "read_arrays",
    "read_json_text",
    "unreadable",
]


class CheckpointError(SmcaError, ValueError):
    """A learner checkpoint could not be read: missing, truncated, corrupt, hostile or of
    another format or version. Nothing in the file was executed."""


def unreadable(kind: str, path: str | os.PathLike[str], error: BaseException) -> CheckpointError:
    """The one error for a ``kind`` checkpoint at ``path`` that cannot be loaded."""
    detail = " ".join(str(error).split()) or type(error).__name__
    detail = detail.removeprefix(f"{path}: ").removeprefix(f"{path} ")
    return CheckpointError(f"cannot read {kind} checkpoint {path}: {detail}")


def check_header(found_format: object, found_version: object, expected_format: str) -> None:
    """Raise :class:`CheckpointError` unless a checkpoint names the expected format and
    the current :data:`FORMAT_VERSION`."""
    if found_format != expected_format:
        raise CheckpointError(f"not a {expected_format!r} checkpoint (format {found_format!r})")
    if type(found_version) is not int or found_version != FORMAT_VERSION:
        raise CheckpointError(
            f"checkpoint format version {found_version!r} is not supported "
            f"(this smca reads version {FORMAT_VERSION})"
        )


def read_arrays(path: str | os.PathLike[str]) -> NpzReader:
    """An ``.npz`` learner checkpoint opened for bounded reading."""
    return NpzReader(path, "learner checkpoint", "max_member_bytes")


def read_json_text(text: str, what: str) -> Any:
    """JSON text stored inside a checkpoint, within ``max_config_bytes`` and
    ``max_nesting``."""
    if len(text) > current_limits().max_config_bytes:
        raise CheckpointError(over_limit(what, len(text), "max_config_bytes"))
    return parse_json(text, what)


def check_torch_file(path: str | os.PathLike[str]) -> None:
    """Refuse a ``torch.save`` file that could cost more than its size to load: it must
    be a zip of stored (uncompressed) members, as ``torch.save`` writes, within the
    member limits."""
    with BoundedZip(path, "learner checkpoint", "max_member_bytes") as archive:
        if not archive.members_are_stored():
            raise CheckpointError("compressed members, which torch.save never writes")
        unknown = [name for name in archive.names() if not torch_member_names(name)]
        if unknown:
            raise CheckpointError(f"holds {unknown[0]!r}, which torch.save never writes")
        pickles = [name for name in archive.names() if name.endswith(".pkl")]
        if len(pickles) != 1:
            raise CheckpointError(f"{len(pickles)} pickle members, torch.save writes one")
        with archive.open(pickles[0], "max_config_bytes") as stream:
            stream.read_all()  # the object structure is JSON-sized, not array-sized


def check_tensor_storage(value: Any, where: str = "checkpoint") -> None:
    """Refuse, before any value is read, a tensor anywhere in ``value`` (a loaded dict of
    tensors and plain containers) whose shape claims more elements than its storage
    holds, as an ``expand()``-ed view does (200M rows over one element), or whose
    elements exceed ``max_array_bytes``: what no ``save`` writes, and what would cost
    the claimed size to check."""
    import torch

    stack: list[tuple[str, Any]] = [(where, value)]
    while stack:
        name, item = stack.pop()
        if isinstance(item, dict):
            stack.extend((f"{name}.{key}", child) for key, child in item.items())
        elif isinstance(item, list | tuple):
            stack.extend((f"{name}[{i}]", child) for i, child in enumerate(item))
        elif torch.is_tensor(item):
            size = item.numel() * item.element_size()
            if size > current_limits().max_array_bytes:
                raise CheckpointError(
                    over_limit(f"{name} of shape {tuple(item.shape)}", size, "max_array_bytes")
                )
            stored = item.untyped_storage().nbytes()
            if (
                not item.is_contiguous()
                or item.storage_offset() * item.element_size() + size > stored
            ):
                raise CheckpointError(
                    f"{name} of shape {tuple(item.shape)} is a view over {stored} bytes, "
                    "not a tensor of its own (no save writes one)"
                )


def check_rows(what: str, columns: dict[str, Any], capacity: int) -> None:
    """Refuse stored columns (of a replay memory, say) with more rows than the
    ``capacity`` the config declares, before any value of them is read."""
    for name, column in columns.items():
        count = column.shape[0] if getattr(column, "ndim", 0) else 0
        if count > capacity:
            raise CheckpointError(
                f"{what} column {name!r} holds {count} rows, more than the capacity {capacity}"
            )


def check_members(archive: NpzReader, arrays: Iterable[str]) -> None:
    """Refuse learner data holding a member no ``save`` writes (only ``arrays``): it
    would be carried and copied for nothing, whatever its size."""
    expected = {f"{name}.npy" for name in arrays}
    unknown = sorted(set(archive.names()) - expected)
    if unknown:
        raise CheckpointError(f"holds {', '.join(map(repr, unknown))}, which no save writes")


def npz_member_names(arrays: Iterable[str]) -> Callable[[str], bool]:
    """The member names a ``numpy.savez`` of ``arrays`` writes, as a test."""
    expected = frozenset(f"{name}.npy" for name in arrays)
    return expected.__contains__


_TORCH_MEMBER = re.compile(
    r"[^/]{1,255}/(data\.pkl|byteorder|version|\.format_version|\.storage_alignment"
    r"|\.data/version|\.data/serialization_id|data/[0-9]{1,9})"
)


def torch_member_names(name: str) -> bool:
    """Whether ``name`` is a member ``torch.save`` writes (one folder, a pickle, its
    storages ``data/<n>`` and its small records)."""
    return _TORCH_MEMBER.fullmatch(name) is not None


def check_torch_storages(path: str | os.PathLike[str], loaded: Any) -> None:
    """Refuse a ``torch.save`` file with storages its pickle never names: they cost
    disk and copying for nothing, and no ``save`` writes them."""
    import torch

    storages: set[int] = set()
    stack: list[Any] = [loaded]
    while stack:
        item = stack.pop()
        if isinstance(item, dict):
            stack.extend(item.values())
        elif isinstance(item, list | tuple):
            stack.extend(item)
        elif torch.is_tensor(item):
            storages.add(item.untyped_storage()._cdata)  # one per storage, views shared
    with BoundedZip(path, "learner checkpoint", "max_member_bytes") as archive:
        stored = [name for name in archive.names() if re.fullmatch(r"[^/]+/data/[0-9]+", name)]
    if len(stored) > len(storages):
        raise CheckpointError(
            f"holds {len(stored)} stored tensors, of which its contents use {len(storages)}"
        )


def check_finite(name: str, values: np.ndarray) -> None:
    """Refuse NaN and infinities, which no update writes into a table or a network."""
    if values.dtype.kind == "f" and not np.isfinite(values).all():
        raise CheckpointError(f"{name} holds NaN or infinite values, which no run writes")


COUNT_MAX = 2**63 - 1
"""Largest step count a checkpoint holds (an int64)."""


def saved_count(count: int) -> int:
    """A step count as a checkpoint stores it: held at :data:`COUNT_MAX`, so that a run
    continued from a checkpoint at the largest count saves one it loads again (no
    schedule reads a count that large)."""
    return min(int(count), COUNT_MAX)


def check_runtime(runtime: Any, expected: Iterable[str]) -> dict[str, Any]:
    """The run-time state of a checkpoint: a table of exactly ``expected``, with a
    whole, non-negative step count."""
    expected = set(expected)
    if not isinstance(runtime, dict) or set(runtime) != expected:
        found = sorted(runtime) if isinstance(runtime, dict) else type(runtime).__name__
        raise CheckpointError(f"run-time state holds {found}, expected {sorted(expected)}")
    for key in ("steps", "learn_slots"):
        value = runtime.get(key, 0)
        if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= COUNT_MAX:
            raise CheckpointError(f"run-time {key} = {value!r} is not a count of steps")
    return runtime


def check_learner_bytes(what: str, count: float) -> None:
    """Refuse a learner config that asks for more memory than ``max_learner_bytes``
    (raised as ``ValueError``, so that pydantic names the field)."""
    if count > current_limits().max_learner_bytes:
        raise ValueError(over_limit(what, math.ceil(count), "max_learner_bytes"))
