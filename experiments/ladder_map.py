"""The ladder map: the six minds over a declared grid of world conditions.

Where does each SMCA layer pay for itself? The grid (a TOML file in the repository,
:data:`GRID`) declares the conditions before anything is run; every condition is run on
the same seeds for every mind and every one is reported. For each condition, each mind
is paired against the one below it on life expectancy and efficiency (paired t interval
and p), corrected over the map's family (:mod:`smca_experiments.map_family`).

Files written to the output folder: ``ladder_map_runs.jsonl`` (one record per run, as it
ends; an interrupted map resumes), ``ladder_map.json``, ``ladder_map.md`` and
``ladder_map.png`` (a heat map of each layer's paired gain per condition).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

from pydantic import ConfigDict, Field, field_validator, model_validator
from smca_experiments.ladder import (
    BATCH_FUNCTION,
    CHECK_RESULT,
    MEASURES,
    PAIRED,
    RUN_FUNCTION,
    SEED_BATCH,
    by_mind_and_seed,
    ladder_specs,
)
from smca_experiments.ladder import paired_comparisons as pair_minds
from smca_experiments.ladder_map_figure import heat_map
from smca_experiments.ladder_map_report import (
    UPPER_LAYERS,
    condition_label,
    markdown_report,
    wins,
)
from smca_experiments.own_minds import OwnMind, own_comparisons
from smca_experiments.report import summarise, write_json
from smca_experiments.runner import run_sweep

from fungus_world.errors import ConfigError
from fungus_world.loading import LoadableConfig
from smca.finite import FiniteModel

GRID = Path(__file__).with_name("ladder_grid.toml")
"""The declared grid of the committed map."""

__all__ = ["GRID", "UPPER_LAYERS", "condition_label", "heat_map", "markdown_report", "wins"]


class Condition(FiniteModel):
    """One world condition of the grid."""

    model_config = ConfigDict(extra="forbid", frozen=True, use_attribute_docstrings=True)

    name: str
    """Short name: letters, digits, ``-`` and ``_``."""
    description: str = ""
    """What the condition asks of a mind, in a sentence."""
    default: bool = False
    """The default world (exactly one condition of a grid is)."""
    world: dict[str, Any] = Field(default_factory=dict)
    """World config fields that differ from the default world (see ``WorldConfig``)."""
    decision_costs: dict[str, float] | None = None
    """Energy per consulted layer, by level, where it differs from the minds' defaults."""
    explore_when_measured: bool = False
    """Learners keep exploring in the measured life, with the epsilon their training lives
    left them (by default they act on what they learned): a robot that learns while it
    lives, as SMCA's do."""
    robustness_of: str | None = None
    """A near-duplicate of the condition named here (most runs the same, or nearly): run
    and reported as a robustness check of it, but its tests are not in the map's family
    and it is no separate place where a layer wins."""

    @field_validator("name")
    @classmethod
    def _name(cls, name: str) -> str:
        if not re.fullmatch(r"[A-Za-z0-9_-]{1,40}", name):
            raise ValueError("use 1-40 letters, digits, '-' or '_'")
        return name

    @field_validator("world")
    @classmethod
    def _world(cls, world: dict[str, Any]) -> dict[str, Any]:
        from fungus_world.classic import WorldConfig

        try:
            WorldConfig.from_mapping(world)
        except ConfigError as error:
            raise ValueError(str(error)) from None
        return world

    @field_validator("decision_costs")
    @classmethod
    def _costs(cls, costs: dict[str, float] | None) -> dict[str, float] | None:
        from smca.core.levels import LEVELS

        for level, value in (costs or {}).items():
            if level not in LEVELS:
                raise ValueError(f"{level!r} is not a level ({', '.join(LEVELS)})")
            if not value >= 0:
                raise ValueError(f"{level}: a decision cost is at least 0, got {value}")
        return costs


class RunSize(FiniteModel):
    """How big each run of the map is."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    seeds: int = Field(30, ge=2)
    cycles: int = Field(500, ge=1)
    train_episodes: int = Field(20, ge=0)


class LadderGrid(LoadableConfig, FiniteModel):
    """A declared grid: the run size, a smaller ``quick`` size, and the conditions."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    config_name: ClassVar[str] = "ladder grid"

    root_seed: int = Field(0, ge=0)
    """The root the map's seeds split from: not the ladder's (0), so that the map's default
    condition is a fresh sample rather than the ladder's first seeds again."""
    full: RunSize = RunSize()
    quick: RunSize = RunSize(seeds=2, cycles=60, train_episodes=1)
    conditions: tuple[Condition, ...] = Field(min_length=1)

    @model_validator(mode="after")
    def _one_default_and_distinct_names(self) -> LadderGrid:
        names = [c.name for c in self.conditions]
        if len(set(names)) != len(names):
            raise ValueError("conditions: names must be distinct")
        defaults = [c.name for c in self.conditions if c.default]
        if len(defaults) != 1:
            raise ValueError(f"conditions: exactly one needs default = true, found {len(defaults)}")
        primary = {c.name for c in self.conditions if c.robustness_of is None}
        for condition in self.conditions:
            if condition.robustness_of is not None and condition.robustness_of not in primary:
                raise ValueError(
                    f"conditions.{condition.name}.robustness_of: {condition.robustness_of!r} "
                    "is not a condition of the grid that is itself no robustness check"
                )
        return self


def load_grid(path: str | Path = GRID) -> LadderGrid:
    return LadderGrid.from_file(path)


def map_specs(
    grid: LadderGrid,
    size: RunSize,
    minds: Sequence[str],
    root_seed: int = 0,
    own: Sequence[OwnMind] = (),
) -> list:
    """Every run of the map: each mind (and each of ``own``) in each condition, on the
    same seeds."""
    specs = []
    for condition in grid.conditions:
        extra: dict[str, Any] = {"condition": condition.name}
        if condition.decision_costs:
            extra["decision_costs"] = dict(condition.decision_costs)
        if condition.explore_when_measured:
            extra["explore_when_measured"] = True
        specs += ladder_specs(
            minds,
            size.seeds,
            size.cycles,
            root_seed,
            size.train_episodes,
            condition.world,
            extra,
            experiment="ladder_map",
            own=own,
        )
    return specs


def run_ladder_map(
    out: Path,
    *,
    grid_path: str | Path = GRID,
    quick: bool = False,
    seeds: int | None = None,
    root_seed: int | None = None,
    executor: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
    own_minds: Sequence[OwnMind] = (),
    seed_batch: int = SEED_BATCH,
) -> dict[str, Any]:
    """Run (or resume) the map of ``grid_path`` into ``out`` and write its files
    (``root_seed`` None: the grid's); ``own_minds`` (mind configs of one's own) run beside
    the six on the same seeds, each paired against the standard mind of its top layer;
    ``seed_batch`` seeds of one mind and condition run as one batch (1: one at a time),
    which changes no record."""
    from smca.minds import LADDER

    grid = load_grid(grid_path)
    if root_seed is None:
        root_seed = grid.root_seed
    size = grid.quick if quick else grid.full
    if seeds is not None:
        size = size.model_copy(update={"seeds": seeds})
    out.mkdir(parents=True, exist_ok=True)
    specs = map_specs(grid, size, LADDER, root_seed, own_minds)
    records = run_sweep(
        RUN_FUNCTION,
        specs,
        out / "ladder_map_runs.jsonl",
        executor=executor,
        workers=workers,
        address=address,
        progress=progress,
        check_result=CHECK_RESULT,
        seed_batch=seed_batch,
        batch_function=BATCH_FUNCTION,
    )
    summary = summarise_map(grid, size, records, LADDER, root_seed, own_minds)
    summary["grid"] = _shown(grid_path)
    summary["quick"] = quick
    summary["sum_of_run_seconds"] = round(sum(r["wall_seconds"] for r in records), 1)
    write_json(out / "ladder_map.json", summary)
    (out / "ladder_map.md").write_text(markdown_report(summary), encoding="utf-8")
    heat_map(out / "ladder_map.png", summary)
    return {**summary, "out": str(out)}


def _shown(path: Path) -> str:
    """``path`` relative to the working directory where it lies inside it (so a
    committed report names the repository's file, not one machine's folders)."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def summarise_map(
    grid: LadderGrid,
    size: RunSize,
    records: Sequence[Mapping[str, Any]],
    minds: Sequence[str],
    root_seed: int = 0,
    own: Sequence[OwnMind] = (),
) -> dict[str, Any]:
    """The JSON of the map: per condition, each mind's summary, each layer's paired
    comparison with the mind below and each own mind's with its counterpart."""
    conditions = []
    names = [*minds, *(m.label for m in own)]
    for condition in grid.conditions:
        mine = [r for r in records if r["config"].get("condition") == condition.name]
        groups = {m: [r["result"] for r in mine if r["config"]["mind"] == m] for m in names}
        conditions.append(
            {
                "name": condition.name,
                "description": condition.description,
                "default": condition.default,
                "world": condition.world,
                "decision_costs": condition.decision_costs,
                "explore_when_measured": condition.explore_when_measured,
                "robustness_of": condition.robustness_of,
                "minds": summarise(groups, MEASURES),
                "comparisons": pair_minds(by_mind_and_seed(mine), list(minds)),
                "own_comparisons": own_comparisons(by_mind_and_seed(mine), own, PAIRED),
            }
        )
    from smca_experiments.map_family import correct_map

    families = correct_map(conditions, records, list(minds), size.seeds)
    return {
        "experiment": "ladder_map",
        "root_seed": root_seed,
        "seeds": size.seeds,
        "cycles": size.cycles,
        "train_episodes": size.train_episodes,
        "own_minds": {m.label: {"source": m.source, "against": m.counterpart} for m in own},
        "intervals": {
            "minds": "mean and 95% interval over seeds: Student-t; efficiency: percentile "
            "bootstrap (10000 resamples, inside [0, 1])",
            "comparisons": "paired over seeds: 95% Student-t interval and two-sided paired "
            "t-test (one method for both)",
            "correction": "Holm over the family (p_holm), Benjamini-Hochberg q beside (q_bh); "
            "the primary conditions' distinct tests are one family, the robustness checks "
            "another; a test whose two minds ran as in the default condition on every seed "
            "is the default's test again (duplicate_of_default) and takes its values",
            **(
                {
                    "own_comparisons": "each own mind against its counterpart: the same paired "
                    "t, outside the family, p uncorrected"
                }
                if own
                else {}
            ),
        },
        "families": families,
        "conditions": conditions,
    }
