"""The six SMCA levels, bottom up."""

from __future__ import annotations

LEVELS: tuple[str, ...] = (
    "reflexive",
    "reactive",
    "deliberative",
    "learning",
    "metacontrol",
    "metacognition",
)


def level_rank(level: str) -> int:
    """Position of ``level`` in the ladder (0 = reflexive)."""
    try:
        return LEVELS.index(level)
    except ValueError:
        raise ValueError(f"unknown level {level!r}; expected one of {', '.join(LEVELS)}") from None
