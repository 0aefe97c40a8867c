"""Every parameter of the classic Fungus World in one validated model.

The defaults follow the testbed notes (20x20 grid, about 10% blocks, the fungus,
ore and medicine table, energy 50 of 100). Nothing the world does is a constant in
code: a researcher changes a value here, in Python or in a TOML/JSON file.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from typing import Any, ClassVar

from pydantic import ConfigDict, Field, ValidationError, field_validator, model_validator

from fungus_world.classic.footprint import estimated_parts
from fungus_world.errors import ConfigError
from fungus_world.loading import LoadableConfig, describe
from smca.core.percept import BORDER
from smca.finite import FiniteModel
from smca.limits import ENVIRONMENT_VARIABLE, current_limits, describe_size

EMPTY = "empty"
"""Kind name of a cell that holds nothing (code 0)."""

REFERENCE_AREA = 20 * 20
"""Area the default counts and respawn rates are meant for; :meth:`WorldConfig.scaled`
multiplies them by area / REFERENCE_AREA."""

MAX_RATE = 1e6
"""Most new items a kind may expect per cycle (a bound far above any grid's room, which
keeps the Poisson draws, and ``food_regrowth`` times it, finite)."""

MAX_SCALE = 1000.0
"""Largest factor ``food_abundance``, ``food_regrowth`` and ``hazard_density`` may scale
counts and rates by (a thousand times the default world's fungus)."""

MAX_RADIUS = 1000
"""Largest perception radius (a 2001 x 2001 window); the memory estimate refuses far
less than this with the default limits."""

MAX_KINDS = 120
"""Cell codes are int8: empty, the kinds and the border must fit below 127."""


class KindSpec(FiniteModel):
    """What one kind of cell content does to a robot that enters its cell."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    count: int | None = Field(default=0, ge=0, strict=True)
    """Items placed at reset. ``None`` (blocking kinds only): ``block_fraction`` of the cells."""
    energy_delta: float = 0.0
    """Energy gained on entry (negative for harmful fungus)."""
    score: float = 0.0
    """Value collected on entry; kinds with score > 0 count towards efficiency."""
    diseases: bool = False
    """Entering makes the robot diseased."""
    cures: bool = False
    """Entering cures the robot."""
    blocks: bool = False
    """Impassable: a move into it fails. Blocks are never consumed."""
    respawn_rate: float = Field(default=0.0, ge=0.0, le=MAX_RATE)
    """Expected new items per cycle (Poisson), each placed at a random empty, unoccupied cell."""

    @model_validator(mode="after")
    def _consistent(self) -> KindSpec:
        if self.blocks and (
            self.energy_delta or self.score or self.diseases or self.cures or self.respawn_rate
        ):
            raise ValueError(
                "a blocking kind is never entered, so it takes no energy_delta, score, "
                "diseases, cures or respawn_rate"
            )
        if self.count is None and not self.blocks:
            raise ValueError("count: only a blocking kind may leave count unset")
        return self


DEFAULT_KINDS: Mapping[str, KindSpec] = {
    "block": KindSpec(count=None, blocks=True),
    "standard_fungus": KindSpec(count=12, energy_delta=10.0, respawn_rate=0.02),
    "small_fungus": KindSpec(count=12, energy_delta=5.0, respawn_rate=0.02),
    "bad_fungus": KindSpec(count=6, energy_delta=-10.0, diseases=True, respawn_rate=0.01),
    "ore": KindSpec(count=10, score=1.0),
    "golden_ore": KindSpec(count=4, score=5.0),
    "crystal": KindSpec(count=4, score=3.0),
    "medicine": KindSpec(count=3, cures=True, respawn_rate=0.005),
}
"""The notes' default cell table, in code order (code 1 is ``block``)."""


class WorldShift(FiniteModel):
    """A change of the world during an episode, as cycle ``cycle`` begins.

    The percepts of cycle ``cycle`` already see the changed world; every episode (every
    reset) starts from the unchanged config and meets the same shifts again.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    cycle: int = Field(gt=0, strict=True)
    """The cycle from which the change holds."""
    food_regrowth: float | None = Field(default=None, ge=0.0, le=MAX_SCALE)
    """From now on the food kinds respawn at their rates times this (instead of times the
    world's ``food_regrowth``); ``None`` leaves the rates as they are."""
    relocate: tuple[str, ...] = ()
    """Kinds whose items move: each is taken off the grid and placed afresh, in newly
    drawn patches when the world is clustered (later respawns follow the new patches),
    else at random free cells. Items are conserved where there is room."""


NEW_KIND_PRESENCE = ("count", "respawn_rate")
NEW_KIND_EFFECTS = ("energy_delta", "score", "diseases", "cures", "blocks")


def merge_kinds(base: Mapping[str, KindSpec], patch: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` updated by ``patch``: a table updates a known kind field by field,
    a :class:`KindSpec` replaces it or adds a kind. A table under a new name adds a kind
    only if it says how many there are (``count`` or ``respawn_rate``) and what entering
    one does (one of :data:`NEW_KIND_EFFECTS`); anything less is taken for a misspelt
    kind and refused, naming the nearest known one."""
    merged: dict[str, Any] = dict(base)
    for name, spec in patch.items():
        if isinstance(spec, Mapping):
            if isinstance(merged.get(name), KindSpec):
                spec = {**merged[name].model_dump(), **spec}
            elif name not in merged:
                _check_new_kind(name, spec, merged)
        merged[name] = spec
    return merged


def is_harmful(spec: KindSpec) -> bool:
    """A kind that diseases or takes energy (bad fungus)."""
    return not spec.blocks and (spec.diseases or spec.energy_delta < 0)


def is_food(spec: KindSpec) -> bool:
    """A kind that gives energy and does no harm (standard and small fungus)."""
    return not spec.blocks and spec.energy_delta > 0 and not is_harmful(spec)


def _check_new_kind(name: str, spec: Mapping[str, Any], known: Mapping[str, Any]) -> None:
    missing = []
    if not any(key in spec for key in NEW_KIND_PRESENCE):
        missing.append(" or ".join(NEW_KIND_PRESENCE))
    if not any(key in spec for key in NEW_KIND_EFFECTS):
        missing.append("what entering it does (" + ", ".join(NEW_KIND_EFFECTS) + ")")
    if not missing:
        return
    near = difflib.get_close_matches(str(name), [str(k) for k in known], n=1)
    hint = f"did you mean {near[0]!r}? " if near else ""
    raise ValueError(
        f"{name!r} is not a kind of this world ({', '.join(map(str, known))}); {hint}"
        f"a new kind needs {' and '.join(missing)}"
    )


class WorldConfig(LoadableConfig, FiniteModel):
    """Parameters of one classic Fungus World.

    ``kinds`` is merged onto :data:`DEFAULT_KINDS`: ``[kinds.ore] count = 20`` in TOML
    changes only the ore count; a new name adds a kind when its table gives a count (or
    respawn rate) and an effect (``[kinds.uranium]`` with ``count = 2``, ``score = 9``).
    A kind is left out of a run by giving it ``count = 0`` and ``respawn_rate = 0``.

    Loaders and the constructor raise :class:`~fungus_world.errors.ConfigError`.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)
    config_name: ClassVar[str] = "world"

    size: int = Field(default=20, gt=0, strict=True)
    """Side of the square grid."""
    height: int | None = Field(default=None, gt=0, strict=True)
    """Rows, when the grid is not square (default: ``size``)."""
    width: int | None = Field(default=None, gt=0, strict=True)
    """Columns, when the grid is not square (default: ``size``)."""
    robots: int = Field(default=1, gt=0, strict=True)
    """Robots sharing the world; no two stand in one cell."""
    block_fraction: float = Field(default=0.10, ge=0.0, lt=1.0)
    """Share of cells holding a blocking kind whose ``count`` is unset."""
    kinds: dict[str, KindSpec] = Field(default_factory=lambda: dict(DEFAULT_KINDS))
    """Kind name -> what its cells do; codes follow this order, starting at 1."""

    energy_start: float = Field(default=50.0, gt=0.0)
    """Energy of a robot at reset."""
    energy_cap: float = Field(default=100.0, gt=0.0)
    """Most energy a robot can hold; gains beyond it are lost."""
    base_cost: float = Field(default=1.0, ge=0.0)
    """Energy every living robot pays each cycle."""
    move_cost: float = Field(default=1.0, ge=0.0)
    """Extra energy for a cycle in which the robot tried to move (refused moves too)."""
    disease_cost: float = Field(default=1.0, ge=0.0)
    """Extra energy for a cycle spent diseased."""
    charge_decision_cost: bool = True
    """Charge each action's ``decision_cost`` (the cost of thinking) as energy."""

    radius: int = Field(default=3, ge=0, le=MAX_RADIUS, strict=True)
    """Initial Chebyshev radius of the perception window."""
    min_radius: int = Field(default=1, ge=0, le=MAX_RADIUS, strict=True)
    """Smallest radius a mind may request."""
    max_radius: int = Field(default=5, ge=0, le=MAX_RADIUS, strict=True)
    """Largest radius a mind may request."""

    max_cycles: int = Field(default=500, gt=0, strict=True)
    """The run ends after this many cycles."""
    respawn_dead: bool = False
    """Revive a dead robot with start energy at a random free cell (default: dead stays dead)."""
    respawn_attempts: int = Field(default=8, gt=0, strict=True)
    """Random cells tried per new item before it is dropped (the world never scans for room)."""
    record_energy_trace: bool = True
    """Keep every robot's energy of every cycle in the metrics."""

    # -- conditions: scarcity, hazards, dispersion, change ---------------------------
    food_abundance: float = Field(default=1.0, ge=0.0, le=MAX_SCALE)
    """Scales the reset count of every food kind (``energy_delta > 0``, not harmful):
    below 1 a scarce world. Counts are rounded to whole items."""
    food_regrowth: float = Field(default=1.0, ge=0.0, le=MAX_SCALE)
    """Scales the respawn rate of every food kind (0: eaten food never grows back)."""
    hazard_density: float = Field(default=1.0, ge=0.0, le=MAX_SCALE)
    """Scales the reset count and the respawn rate of every harmful kind (one that
    diseases or takes energy: bad fungus)."""
    clusters: int = Field(default=0, ge=0, strict=True)
    """0: items are placed uniformly at random. ``n > 0``: the clustered kinds are placed,
    and respawn, only within ``cluster_radius`` (Chebyshev) of ``n`` patch centres drawn
    at reset, so most of the grid is bare. With ``2 * cluster_radius + 1`` no wider than
    the perception window, a robot between patches sees nothing worth having."""
    cluster_radius: int = Field(default=2, ge=0, strict=True)
    """Half-width of a patch (a patch is a square of side ``2 * cluster_radius + 1``)."""
    clustered_kinds: tuple[str, ...] | None = None
    """The kinds that grow in patches (default: every item kind, not blocks)."""
    shifts: tuple[WorldShift, ...] = ()
    """Changes during an episode, in cycle order (see :class:`WorldShift`)."""

    @field_validator("kinds", mode="before")
    @classmethod
    def _onto_defaults(cls, value: Any) -> Any:
        return merge_kinds(DEFAULT_KINDS, value) if isinstance(value, Mapping) else value

    @field_validator("kinds")
    @classmethod
    def _kind_names(cls, kinds: dict[str, KindSpec]) -> dict[str, KindSpec]:
        for name in kinds:
            if name in (EMPTY, BORDER) or not name:
                raise ValueError(f"{name!r} is not a usable kind name")
        if len(kinds) > MAX_KINDS:
            raise ValueError(f"at most {MAX_KINDS} kinds fit in the int8 cell codes")
        return kinds

    @model_validator(mode="after")
    def _conditions(self) -> WorldConfig:
        items = [name for name, spec in self.kinds.items() if not spec.blocks]
        for name in self.clustered_kinds or ():
            if name not in items:
                raise ValueError(f"clustered_kinds: {name!r} is not an item kind of this world")
        cycles = [shift.cycle for shift in self.shifts]
        if cycles != sorted(set(cycles)):
            raise ValueError("shifts: cycles must be distinct and in increasing order")
        for shift in self.shifts:
            for name in shift.relocate:
                if name not in items:
                    raise ValueError(f"shifts: cannot relocate {name!r}, not an item kind")
        return self

    @model_validator(mode="after")
    def _fits(self) -> WorldConfig:
        self._fits_memory()
        if self.energy_start > self.energy_cap:
            raise ValueError("energy_start: must not exceed energy_cap")
        if self.min_radius > self.max_radius:
            raise ValueError("min_radius: must not exceed max_radius")
        if not self.min_radius <= self.radius <= self.max_radius:
            raise ValueError("radius: must lie within [min_radius, max_radius]")
        counts = self.counts()
        blocks = sum(n for name, n in counts.items() if self.kinds[name].blocks)
        items = sum(counts.values()) - blocks
        if blocks + items + self.robots > self.cells:
            raise ValueError(
                f"robots: the {self.rows}x{self.cols} grid has {self.cells} cells, too few for "
                f"{blocks} blocks, {items} items and {self.robots} robots"
            )
        return self

    def _fits_memory(self) -> None:
        """Refuse, naming the field, a world that would take more memory than the
        ``max_world_bytes`` limit (estimated by :mod:`fungus_world.classic.footprint`)."""
        message = self.over_memory(estimated_parts(self))
        if message is not None:
            raise ValueError(message)

    def over_memory(self, parts: dict[str, int]) -> str | None:
        """The message for a world whose estimated ``parts`` (bytes by the field that
        asks for them) exceed ``max_world_bytes``, naming the largest; None if they fit."""
        total = sum(parts.values())
        limit = current_limits().max_world_bytes
        if total <= limit:
            return None
        field = max(parts, key=parts.__getitem__)
        share = {
            "robots": f"{self.robots} robots",
            "max_radius": "the perception windows",
            "margin": "the BDI planning grids",
            "cell_pixels": "one rendered frame",
        }.get(field, "the grid")
        return (
            f"{field}: a {self.rows}x{self.cols} world with {self.robots} robots needs "
            f"about {describe_size(total)} ({describe_size(parts[field])} for {share}; "
            f"estimated before allocating), over the {describe_size(limit)} limit; if it "
            f"is meant, raise it with {ENVIRONMENT_VARIABLE}=max_world_bytes=..."
        )

    @property
    def rows(self) -> int:
        return self.height if self.height is not None else self.size

    @property
    def cols(self) -> int:
        return self.width if self.width is not None else self.size

    @property
    def shape(self) -> tuple[int, int]:
        return self.rows, self.cols

    @property
    def cells(self) -> int:
        return self.rows * self.cols

    def counts(self) -> dict[str, int]:
        """Items of each kind placed at reset: unset block counts resolved, food counts
        times ``food_abundance`` and harmful ones times ``hazard_density`` (rounded)."""
        blocks = round(self.block_fraction * self.cells)
        out = {}
        for name, spec in self.kinds.items():
            if spec.count is None:
                out[name] = blocks
            else:
                out[name] = round(spec.count * self._count_factor(spec))
        return out

    def respawn_rates(self, food_regrowth: float | None = None) -> dict[str, float]:
        """Expected new items per cycle of each kind: food times ``food_regrowth`` (this
        config's, or the one given: a shift's), harmful kinds times ``hazard_density``."""
        regrowth = self.food_regrowth if food_regrowth is None else food_regrowth
        out = {}
        for name, spec in self.kinds.items():
            factor = regrowth if is_food(spec) else self.hazard_density if is_harmful(spec) else 1.0
            out[name] = spec.respawn_rate * factor
        return out

    def _count_factor(self, spec: KindSpec) -> float:
        if is_food(spec):
            return self.food_abundance
        if is_harmful(spec):
            return self.hazard_density
        return 1.0

    def clustered(self) -> tuple[str, ...]:
        """The kinds placed in patches (none when ``clusters`` is 0)."""
        if not self.clusters:
            return ()
        if self.clustered_kinds is not None:
            return self.clustered_kinds
        return tuple(name for name, spec in self.kinds.items() if not spec.blocks)

    def updated(self, **changes: Any) -> WorldConfig:
        """A validated copy with ``changes``; ``kinds`` changes merge onto this config's kinds."""
        data = self.model_dump()
        if "kinds" in changes:
            changes = {**changes, "kinds": merge_kinds(self.kinds, changes["kinds"])}
        return type(self)(**{**data, **changes})

    @classmethod
    def scaled(cls, size: int, robots: int, **changes: Any) -> WorldConfig:
        """A ``size`` x ``size`` world whose item counts and respawn rates are the (default or
        given) table's times area / 20x20, so big worlds keep the default density."""
        rows = changes.get("height") or size
        cols = changes.get("width") or size
        factor = rows * cols / REFERENCE_AREA
        kinds = {}
        for name, spec in merge_kinds(DEFAULT_KINDS, changes.get("kinds", {})).items():
            try:
                spec = spec if isinstance(spec, KindSpec) else KindSpec.model_validate(spec)
            except ValidationError as exc:
                raise ConfigError(f"kinds.{name}: {describe(exc)}") from None
            count = None if spec.count is None else round(spec.count * factor)
            rate = spec.respawn_rate * factor
            kinds[name] = spec.model_copy(update={"count": count, "respawn_rate": rate})
        return cls(**{**changes, "size": size, "robots": robots, "kinds": kinds})
