"""JSON and TOML documents whose nesting is bounded before a parser sees them.

Both parsers recurse once per nested array or table, so ``[[[[...]]]]`` ten thousand
deep ends in a RecursionError (and thousands of lines of traceback). The brackets are
counted first, outside strings and comments, in linear time; the parsed document is
then walked without recursion, which also catches depth built from dotted TOML keys.
"""

from __future__ import annotations

import json
import os
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np

from smca.files.errors import InputFileError
from smca.files.reading import read_bounded
from smca.limits import ENVIRONMENT_VARIABLE, current_limits

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

_JSON_ESCAPE = re.compile(rb"\\.", re.S)
_JSON_STRING = re.compile(rb'"[^"]*"')
# TOML strings (multi-line first) and comments, each matched in one left-to-right pass.
# No alternative can fail once it has started (an unterminated string ends at the end of
# its line or of the text, a lone backslash at the end is taken too), so the regex never
# backtracks over what it scanned: linear time, whatever the text.
_TOML_SKIPPED = re.compile(
    rb'"""(?:[^\\]|\\[\s\S]?)*?(?:"""(?:"{1,2})?|\Z)'
    rb"|'''[\s\S]*?(?:'''(?:'{1,2})?|\Z)"
    rb'|"(?:[^"\\\n]|\\[\s\S]?)*(?:"|$)'
    rb"|'[^'\n]*(?:'|$)"
    rb"|#[^\n]*",
    re.MULTILINE,
)
_NOT_BRACKETS = bytes(b for b in range(256) if b not in b"[]{}")
_KEY_SEPARATORS = b"=,[]{}\n"
_SEPARATORS_TO_NEWLINES = bytes.maketrans(_KEY_SEPARATORS, b"\n" * len(_KEY_SEPARATORS))
_NOT_DOT_OR_SEPARATOR = bytes(b for b in range(256) if b not in b"." + _KEY_SEPARATORS)
_CHUNK = 1 << 20


def _bracket_depth(brackets: bytes, limit: int) -> int:
    """Deepest running count of openers over closers (stops early past ``limit``)."""
    if brackets.count(b"[") + brackets.count(b"{") <= limit:
        return min(limit, brackets.count(b"[") + brackets.count(b"{"))
    codes = np.frombuffer(brackets, np.uint8)
    depth = deepest = 0
    for start in range(0, len(codes), _CHUNK):
        piece = codes[start : start + _CHUNK]
        steps = np.where((piece == ord("[")) | (piece == ord("{")), 1, -1).astype(np.int32)
        running = np.cumsum(steps) + depth
        deepest = max(deepest, int(running.max()))
        depth = int(running[-1])
        if deepest > limit:
            break
    return deepest


def _too_deep(source: str, limit: int) -> InputFileError:
    return InputFileError(
        f"{source}: nested more than {limit} levels deep; if it is meant, raise the limit "
        f"with {ENVIRONMENT_VARIABLE}=max_nesting=..."
    )


def nesting_depth(value: Any, limit: int | None = None, source: str = "document") -> int:
    """How deep ``value``'s dicts and lists nest (a scalar is 0), found without
    recursion; past ``limit`` (default: the ``max_nesting`` limit) it raises."""
    limit = current_limits().max_nesting if limit is None else limit
    deepest = 0
    stack: list[tuple[Any, int]] = [(value, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict):
            children = item.values()
        elif isinstance(item, list | tuple):
            children = item
        else:
            continue
        if depth > limit:
            raise _too_deep(source, limit)
        deepest = max(deepest, depth)
        stack.extend((child, depth + 1) for child in children)
    return deepest


def _refuse_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number in strict JSON")


def parse_json(data: bytes | str, source: str, strict: bool = False) -> Any:
    """A JSON document, its nesting checked before and after parsing; ``strict`` refuses
    ``NaN`` and ``Infinity``, which Python's json writes but the JSON standard lacks."""
    raw = data.encode("utf-8", "surrogatepass") if isinstance(data, str) else data
    limit = current_limits().max_nesting
    structure = _JSON_STRING.sub(b"", _JSON_ESCAPE.sub(b"", raw)).translate(None, _NOT_BRACKETS)
    if _bracket_depth(structure, limit) > limit:
        raise _too_deep(source, limit)
    try:
        value = json.loads(data, parse_constant=_refuse_constant if strict else None)
    except (ValueError, UnicodeDecodeError) as error:
        raise InputFileError(f"{source}: not valid JSON: {_one_line(str(error))}") from None
    except RecursionError:  # pragma: no cover - the bracket count above comes first
        raise _too_deep(source, limit) from None
    nesting_depth(value, limit, source)
    return value


def parse_toml(text: str, source: str) -> dict[str, Any]:
    """A TOML document, its nesting checked before and after parsing."""
    limit = current_limits().max_nesting
    raw = _TOML_SKIPPED.sub(b"", text.encode("utf-8", "surrogatepass"))
    # a table header [a] or [[a]] opens and closes on its line: only nesting counts
    if _bracket_depth(raw.translate(None, _NOT_BRACKETS), limit + 2) > limit + 2:
        raise _too_deep(source, limit)
    # a.b.c = 1 nests one table per dot; between two separators only a key has many dots
    dots = raw.translate(_SEPARATORS_TO_NEWLINES, _NOT_DOT_OR_SEPARATOR)
    if b"." * limit in dots:
        raise _too_deep(source, limit)
    try:
        value = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise InputFileError(f"{source}: not valid TOML: {_one_line(str(error))}") from None
    except RecursionError:  # pragma: no cover - the bracket count above comes first
        raise _too_deep(source, limit) from None
    nesting_depth(value, limit, source)
    return value


def read_document(path: str | os.PathLike[str], what: str = "config file") -> Any:
    """A ``.json`` or ``.toml`` file (by extension; anything else is read as TOML), read
    within ``max_config_bytes`` and ``max_nesting``."""
    data = read_bounded(path, "max_config_bytes", what)
    if Path(path).suffix.lower() == ".json":
        return parse_json(data, str(path))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise InputFileError(f"{path}: not UTF-8 text") from None
    return parse_toml(text, str(path))


def _one_line(text: str) -> str:
    return " ".join(text.split())
