"""The paper experiment's settings: preset, scenario, seeds, iterations, arms, and the
scenario config laid over the preset, in one validated model loadable from TOML.

A TOML file for ``smca experiment paper --config FILE`` looks like::

    preset = "paper"          # or "tuned"
    scenario = "link"         # or "field"
    seeds = 10
    iterations = [25, 50, 75, 100]

    [link]                    # any LinkConfig field, over the preset's values
    move_cost_db = 5.0
    [link.learning.madqrl]
    learning_rate = 0.0005

    [field]                   # any FieldConfig field (minds included)
    [field.minds]
    low_battery = 0.25
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar, Literal

from pydantic import ConfigDict, Field, field_validator, model_validator
from smca_experiments.paper_defaults import DEFAULT_SEEDS, DEFAULT_SLOTS, QUICK_SEEDS

from fungus_world.errors import ConfigError
from fungus_world.field import FieldConfig
from fungus_world.field.runner import FIELD_ARMS
from fungus_world.link import ARMS, LinkConfig, deep_merge
from fungus_world.loading import LoadableConfig, read_table
from smca.finite import FiniteModel

SCENARIOS: tuple[str, ...] = ("link", "field")
SCENARIO_ARMS: dict[str, tuple[str, ...]] = {"link": ARMS, "field": FIELD_ARMS}
"""The arms each scenario can run (the field's include its oracle)."""

PAPER_FIELD: dict[str, Any] = {
    "rows": 10,
    "cols": 10,
    "chargers": 2,
    "slots": DEFAULT_SLOTS["field"],
    "tasks": [
        {"name": "ploughing", "robots": 2, "base_slots": 6, "moisture_factor": -1.0},
        {"name": "levelling", "robots": 2, "base_slots": 4, "slope_factor": 5.0},
        {"name": "manuring", "robots": 2, "base_slots": 2},
        {"name": "sowing", "robots": 2, "base_slots": 3},
    ],
}
"""The field of the experiment: the paper's 1000 m x 1000 m on 10 x 10 cells of 100 m, two
robots per task of the paper's four (so the two pairs of each pipeline edge share a
channel and interfere), 2 chargers, T = 30 slots of 100 s (ours: the paper gives no grid,
robot count or slot count; sized so that the default run fits 10 minutes on 2 cores)."""


class PaperExperiment(LoadableConfig, FiniteModel):
    """Everything one run of ``smca experiment paper`` is made of."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    config_name: ClassVar[str] = "paper experiment"

    preset: Literal["paper", "tuned"] = Field("paper", description="The learners' preset.")
    scenario: Literal["link", "field"] = Field("field", description="Where the arms run.")
    seeds: int = Field(
        10,
        ge=1,
        le=10_000,
        description="Seeds; every arm runs every seed. Not given: the scenario's "
        f"DEFAULT_SEEDS ({DEFAULT_SEEDS['link']} in the link, {DEFAULT_SEEDS['field']} in the "
        "field).",
    )
    iterations: list[int] = Field(
        [25, 50, 75, 100],
        min_length=1,
        description="Iterations to report (the paper's 25, 50, 75, 100); the run lasts the "
        "largest. An iteration is an episode of T slots; learners persist across them.",
    )
    root_seed: int = Field(0, ge=0, description="The seeds split from this one.")
    arms: list[str] = Field(
        list(ARMS),
        min_length=2,
        description="Arms to compare. Not given: every arm of the scenario (SCENARIO_ARMS).",
    )
    link: dict[str, Any] = Field(
        default_factory=dict, description="LinkConfig fields over the preset's values."
    )
    field: dict[str, Any] = Field(
        default_factory=lambda: dict(PAPER_FIELD),
        description="FieldConfig fields over the preset's values, laid over PAPER_FIELD "
        "(the experiment's field) key by key.",
    )

    @field_validator("field", mode="before")
    @classmethod
    def _over_paper_field(cls, value: Any) -> Any:
        """A field table changes only what it names of PAPER_FIELD."""
        if isinstance(value, Mapping):
            return deep_merge(PAPER_FIELD, value)
        return value

    @model_validator(mode="before")
    @classmethod
    def _scenario_seeds(cls, data: Any) -> Any:
        """Seeds not given (or None): the scenario's default."""
        if isinstance(data, Mapping) and data.get("seeds") is None:
            data = dict(data)
            data["seeds"] = DEFAULT_SEEDS.get(data.get("scenario", "field"), 10)
        if isinstance(data, Mapping) and data.get("arms") is None:
            data = dict(data)
            data["arms"] = list(SCENARIO_ARMS.get(data.get("scenario", "field"), ARMS))
        return data

    @field_validator("iterations")
    @classmethod
    def _sorted_iterations(cls, value: list[int]) -> list[int]:
        if any(k < 1 for k in value):
            raise ValueError("every iteration must be at least 1")
        if max(value) > 100_000:
            raise ValueError("at most 100000 iterations")
        return sorted(set(value))

    @model_validator(mode="after")
    def _known_arms(self) -> PaperExperiment:
        known = SCENARIO_ARMS[self.scenario]
        unknown = [arm for arm in self.arms if arm not in known]
        if unknown:
            raise ValueError(
                f"arms: unknown arm {unknown[0]!r} in the {self.scenario}; use some of "
                f"{', '.join(known)}"
            )
        if len(set(self.arms)) != len(self.arms):
            raise ValueError("arms: an arm is listed twice")
        return self

    @model_validator(mode="after")
    def _scenario_config_valid(self) -> PaperExperiment:
        try:
            config = self.scenario_config()
        except ConfigError as exc:
            raise ValueError(f"{self.scenario}: {exc}") from None
        if self.scenario == "link" and "madqrl" in self.arms:
            config.check_memory(self.last_iteration)  # E unbounded: sized before the run
        return self

    def scenario_config(self) -> LinkConfig | FieldConfig:
        """The scenario's config: the preset with this experiment's table laid over it."""
        if self.scenario == "link":
            return LinkConfig.preset(self.preset, self.link)
        return FieldConfig.preset(self.preset, self.field)

    @property
    def last_iteration(self) -> int:
        return self.iterations[-1]

    def with_changes(self, **changes: Any) -> PaperExperiment:
        """A validated copy with ``changes`` (None values are ignored)."""
        data = self.model_dump()
        data.update({k: v for k, v in changes.items() if v is not None})
        return type(self).from_mapping(data)

    @classmethod
    def load(
        cls, path: str | None = None, overrides: Mapping[str, Any] | None = None
    ) -> PaperExperiment:
        """Defaults, then the file (if any), then ``overrides`` (None values ignored)."""
        data: dict[str, Any] = {}
        source = None
        if path is not None:
            data = read_table(path)
            source = str(path)
        given = {k: v for k, v in (overrides or {}).items() if v is not None}
        return cls.from_mapping(deep_merge(data, given), source=source)


def quick(experiment: PaperExperiment, seeds_given: bool = False) -> PaperExperiment:
    """The under-a-minute version: 2 seeds (unless given), a tenth of the iterations,
    a fifth of the slots. Its numbers make no claim about the paper."""
    iterations = sorted({max(1, k // 10) for k in experiment.iterations})
    changes: dict[str, Any] = {"iterations": iterations}
    if not seeds_given:
        changes["seeds"] = min(experiment.seeds, QUICK_SEEDS)
    table = dict(experiment.link if experiment.scenario == "link" else experiment.field)
    base = experiment.scenario_config()
    table["slots"] = max(5, base.slots // 5)
    changes[experiment.scenario] = table
    return experiment.with_changes(**changes)
