"""The BDI society's tunable numbers, in one validated config.

Every default here is ours (the SMCA papers give none), chosen to be consistent with the
Fungus World notes: E_low = 30 and E_high = 60 choose the dominant desire, and the
utility of an option is ``value - path_cost * path_length - risk``, in energy units.
"""

from __future__ import annotations

from pydantic import ConfigDict, Field, ValidationError, model_validator

from smca.finite import FiniteModel

MAX_MARGIN = 256
"""Widest planning margin: 256 unknown cells on every side of the known map."""


class BDIParameters(FiniteModel):
    """Thresholds, values and planning costs shared by a society of BDI agents.

    One instance is shared by every agent of :func:`deliberative_agents`, so the desire
    thresholds are one set for the whole layer: ``mind.adjust("bdi_eat.e_low", 25)``
    changes what every BDI agent of that society believes "hungry" means. Assignments
    are validated; a rejected one changes nothing.
    """

    model_config = ConfigDict(validate_assignment=True, extra="forbid")

    # -- desires: which one dominates -----------------------------------------------
    e_low: float = Field(30.0, ge=0)
    """Below this energy the dominant desire is to eat (notes, section 5)."""
    e_high: float = Field(60.0, ge=0)
    """At or above this energy the dominant desire is to collect (notes, section 5)."""

    # -- utility: value - path_cost * path_length - risk -------------------------------
    energy_values: dict[str, float] = Field(
        default_factory=lambda: {"standard_fungus": 10.0, "small_fungus": 5.0, "medicine": 20.0}
    )
    """Energy an item is worth. Fungus as the world pays it (capped by the room left
    under the energy cap); medicine 20, about the energy 20 cycles of disease cost."""
    score_values: dict[str, float] = Field(
        default_factory=lambda: {"ore": 1.0, "golden_ore": 5.0, "crystal": 3.0}
    )
    """Score an item is worth, as the world pays it. These kinds are the ones collected."""
    hunger_weight: float = Field(1.0, ge=0)
    """How much more food is worth as energy falls: worth times
    ``1 + hunger_weight * (e_high - energy) / e_high`` below ``e_high``."""
    exchange_rate: float = Field(4.0, ge=0)
    """Energy units one score point is worth: puts energy and score on one scale."""
    path_cost: float = Field(1.0, ge=0)
    """Energy per step of path: a move costs one energy more than staying."""
    bad_fungus_risk: float = Field(2.0, ge=0)
    """Risk per bad-fungus cell next to the path (a misstep makes the robot ill)."""
    age_risk: float = Field(0.05, ge=0)
    """Risk per cycle of the target's belief age: an old sighting may be gone."""
    explore_value: float = Field(8.0, ge=0)
    """What reaching the edge of the known map is worth: at the default densities
    each step into new ground shows about 0.6 items. Revisiting known ground is
    worth nothing (it is done only when nothing else is)."""
    step_energy: float = Field(2.0, ge=0)
    """Energy one step costs the body (metabolism and move): a target farther than
    ``energy / step_energy`` steps cannot be reached alive and is no option."""

    # -- planning: A* over the believed map ---------------------------------------------
    impassable: tuple[str, ...] = ("bad_fungus",)
    """Kinds the planner never steps on (blocking cells are never passable)."""
    unknown_passable: bool = True
    """Whether A* may plan through cells never seen."""
    unknown_penalty: float = Field(1.0, ge=0)
    """Extra cost per step into a cell never seen (when ``unknown_passable``)."""
    margin: int = Field(2, ge=0, le=MAX_MARGIN, strict=True)
    """Unknown cells added around the known map's bounding box for planning (its grid
    enters the memory estimate of a world that hosts the mind)."""
    max_evaluations: int = Field(12, ge=1, le=10_000)
    """At most this many A* plans per option search and cycle (branch and bound)."""

    # -- intentions: commitment and reconsideration -----------------------------------
    switch_margin: float = Field(2.0, ge=0)
    """A new option must beat the committed one by this much utility to replace it."""
    max_plan_age: int = Field(40, ge=1, le=10**9)
    """A plan older than this many cycles is stale and is made afresh."""

    @model_validator(mode="after")
    def _thresholds_in_order(self) -> BDIParameters:
        if self.e_low > self.e_high:
            raise ValueError(f"e_low ({self.e_low}) must not exceed e_high ({self.e_high})")
        return self

    def __setattr__(self, name: str, value: object) -> None:
        # validate the whole config with the new value first, so a rejected change
        # (say e_low above e_high) leaves every value as it was
        if name in type(self).model_fields:
            try:
                type(self).model_validate({**self.__dict__, name: value})
            except ValidationError as error:  # one line naming the field, not pydantic's page
                first = error.errors(include_url=False)[0]
                detail = first["msg"].removeprefix("Value error, ")
                if first["loc"]:
                    where = ".".join(str(part) for part in first["loc"])
                    detail = f"{where}: {detail}, got {first['input']!r}"
                raise ValueError(detail) from None
        super().__setattr__(name, value)

    def value_scale(self, kind: str) -> float | None:
        """An item's worth in energy units before the body's state counts, or ``None``."""
        if kind in self.energy_values:
            return self.energy_values[kind]
        if kind in self.score_values:
            return self.score_values[kind] * self.exchange_rate
        return None


PARAMETER_NAMES: tuple[str, ...] = tuple(BDIParameters.model_fields)
"""Names of every tunable BDI parameter (each BDI agent exposes all of them)."""
