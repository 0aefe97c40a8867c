"""Parameters an agent declares with their ranges, checked on every assignment.

A tunable parameter can be set by a mind config (the constructor), by a higher layer at
run time (``mind.adjust``) and by a checkpoint; all three go through one declaration:

    class Wander(ReflexiveAgent):
        turn_probability = Tunable(Probability)

so a value no run could produce (a NaN, a string, a negative count, a window of 10^12
cycles) is refused the same way wherever it comes from. Reading the attribute costs
nothing extra: the descriptor only intercepts assignment.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import Field, Strict, TypeAdapter, ValidationError

MAX_CYCLES = 10**9
"""The longest span in cycles a parameter may name (windows, holds, patience): far more
than any run, small enough that a count derived from it fits in memory."""

SEED_MAX = 2**63 - 1
"""Largest seed: numpy takes any non-negative integer, torch one below 2**64."""

Probability = Annotated[float, Strict(), Field(ge=0.0, le=1.0, allow_inf_nan=False)]
"""A probability or share: a finite number in [0, 1]."""
FiniteFloat = Annotated[float, Strict(), Field(allow_inf_nan=False)]
"""Any finite number."""
NonNegativeFloat = Annotated[float, Strict(), Field(ge=0.0, allow_inf_nan=False)]
"""A finite number, zero or more."""
PositiveFloat = Annotated[float, Strict(), Field(gt=0.0, allow_inf_nan=False)]
"""A finite number above zero."""
Cycles = Annotated[int, Strict(), Field(ge=1, le=MAX_CYCLES)]
"""A whole number of cycles (or of events), at least one."""
Count = Annotated[int, Strict(), Field(ge=0, le=MAX_CYCLES)]
"""A whole number of cycles (or of events), zero allowed."""
MAX_WINDOW = 10_000
"""The longest window of past slots an observation may hold (a radio link's W)."""
Window = Annotated[int, Strict(), Field(ge=0, le=MAX_WINDOW)]
"""A number of past slots kept in an observation."""
MAX_CELL_PIXELS = 256
"""The largest side, in pixels, of one grid cell in a rendered frame."""
CellPixels = Annotated[int, Strict(), Field(ge=1, le=MAX_CELL_PIXELS)]
"""The side of one grid cell in a rendered frame."""
KindNames = tuple[Annotated[str, Strict()], ...]
"""Names of cell kinds (a list in a config file)."""
DecisionCost = Annotated[float, Strict(), Field(ge=0.0, allow_inf_nan=False)]
"""Energy a layer costs each time it is consulted: finite, not negative."""
Seed = Annotated[int, Strict(), Field(ge=0, le=SEED_MAX)]
"""A seed of a random generator."""


def _message(name: str, error: ValidationError) -> str:
    first = error.errors(include_url=False)[0]
    detail = first["msg"].removeprefix("Value error, ")
    return f"{name}: {detail}, got {first['input']!r}"


class Tunable:
    """A validated attribute: assignment checks the value against ``annotation`` (a
    type with pydantic constraints, such as :data:`Probability`) and stores what the
    check returns; a refused value raises ``ValueError`` naming the parameter and
    leaves the old value in place."""

    def __init__(self, annotation: Any) -> None:
        self.adapter = TypeAdapter(annotation)
        self.name = "value"

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def validate(self, value: Any) -> Any:
        try:
            return self.adapter.validate_python(value)
        except ValidationError as error:
            raise ValueError(_message(self.name, error)) from None

    def __set__(self, instance: Any, value: Any) -> None:
        instance.__dict__[self.name] = self.validate(value)


_ADAPTERS: dict[int, tuple[Any, TypeAdapter]] = {}


def check_value(annotation: Any, value: Any, name: str) -> Any:
    """``value`` checked against ``annotation`` (as :class:`Tunable` checks it)."""
    known = _ADAPTERS.get(id(annotation))
    if known is None or known[0] is not annotation:
        known = _ADAPTERS[id(annotation)] = (annotation, TypeAdapter(annotation))
    try:
        return known[1].validate_python(value)
    except ValidationError as error:
        raise ValueError(_message(name, error)) from None
