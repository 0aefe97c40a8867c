"""The ladder map: the six minds over a declared grid of world conditions.

Where does each SMCA layer pay for itself? The grid (a TOML file in the repository,
:data:`GRID`) declares the conditions before anything is run; every condition is run on
the same seeds for every mind and every one is reported. For each condition, each mind
is paired against the one below it on life expectancy (Student-t interval) and
efficiency (a proportion: percentile bootstrap interval), with the paired t-test's p.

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
from smca_experiments.formatting import (
    QUICK_NOTE,
    estimate,
    p_value,
    significance_note,
    significant,
)
from smca_experiments.ladder import (
    CHECK_RESULT,
    MEASURES,
    PAIRED,
    RUN_FUNCTION,
    by_mind_and_seed,
    ladder_specs,
)
from smca_experiments.ladder import paired_comparisons as pair_minds
from smca_experiments.own_minds import OwnMind, own_comparisons
from smca_experiments.report import summarise, write_json
from smca_experiments.runner import run_sweep

from fungus_world.errors import ConfigError
from fungus_world.loading import LoadableConfig
from smca.finite import FiniteModel

GRID = Path(__file__).with_name("ladder_grid.toml")
"""The declared grid of the committed map."""

UPPER_LAYERS: tuple[str, ...] = (
    "reactive",
    "deliberative",
    "learning",
    "metacontrol",
    "metacognition",
)
"""The minds compared with the one below them, bottom up."""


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
    root_seed: int = 0,
    executor: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
    own_minds: Sequence[OwnMind] = (),
) -> dict[str, Any]:
    """Run (or resume) the map of ``grid_path`` into ``out`` and write its files;
    ``own_minds`` (mind configs of one's own) run beside the six on the same seeds, each
    paired against the standard mind of its top layer."""
    from smca.minds import LADDER

    grid = load_grid(grid_path)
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
                "minds": summarise(groups, MEASURES),
                "comparisons": pair_minds(by_mind_and_seed(mine), list(minds)),
                "own_comparisons": own_comparisons(by_mind_and_seed(mine), own, PAIRED),
            }
        )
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
            "comparisons": {
                metric: ("paired Student-t" if kind == "t" else "paired percentile bootstrap")
                for metric, kind in PAIRED.items()
            },
            "p": "two-sided paired t-test over seeds",
        },
        "conditions": conditions,
    }


def wins(summary: Mapping[str, Any], alpha: float = 0.05) -> dict[str, list[str]]:
    """Layer -> the conditions where it beats the mind below on some metric (marked
    significant by :func:`smca_experiments.formatting.significant` at ``alpha``, positive
    difference); nowhere in a quick map, which makes no claim."""
    quick = bool(summary.get("quick"))
    out: dict[str, list[str]] = {layer: [] for layer in UPPER_LAYERS}
    for condition in summary["conditions"]:
        for layer, metrics in condition["comparisons"].items():
            if any(
                significant(c, quick=quick, alpha=alpha) and c["diff"] > 0 for c in metrics.values()
            ):
                out[layer].append(condition["name"])
    return out


def condition_label(condition: Mapping[str, Any]) -> str:
    """A condition's name, with "(default)" after it where it is the default world and
    its name does not say so already."""
    name = condition["name"]
    return name if not condition["default"] or "default" in name else f"{name} (default)"


def _cell(c: Mapping[str, Any], quick: bool) -> str:
    mark = "**" if significant(c, quick=quick) else ""
    return f"{mark}{estimate(c, key='diff', sign=True)}{mark} p {p_value(c['p'])}"


def markdown_report(summary: Mapping[str, Any]) -> str:
    """The map as Markdown: the paired gains per condition and layer, then each
    condition's six minds."""
    n = summary["seeds"]
    quick = bool(summary.get("quick"))
    lines = [
        "# SMCA ladder map",
        "",
        *([f"**{QUICK_NOTE[0].upper()}{QUICK_NOTE[1:]}.**", ""] if quick else []),
        f"Six cumulative minds in every condition of the declared grid ({summary['grid']}), "
        f"{n} seeds each (the same seeds for every mind and condition), up to "
        f"{summary['cycles']} cycles per life, {_lives(summary['train_episodes'])} before the "
        "measured one for the minds that learn. Every condition declared is reported.",
        "",
        "## Each layer against the mind below",
        "",
        f"Paired difference upper - lower over n = {n} seeds, with its 95% interval "
        "(life: paired Student-t; efficiency: paired percentile bootstrap) and the paired "
        "t-test's p; " + significance_note(quick, marker="**bold**") + ".",
        "",
    ]
    for metric, unit in (("life_expectancy", "cycles"), ("efficiency", "")):
        label = metric.replace("_", " ") + (f" ({unit})" if unit else " (proportion)")
        lines += [f"### {label}", "", "| condition | " + " | ".join(UPPER_LAYERS) + " |"]
        lines.append("|---|" + "---|" * len(UPPER_LAYERS))
        for condition in summary["conditions"]:
            cells = [_cell(condition["comparisons"][u][metric], quick) for u in UPPER_LAYERS]
            lines.append(f"| {condition_label(condition)} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += _own_minds_section(summary, quick)
    won = wins(summary)
    lines += ["## Where each layer wins", ""]
    for layer in UPPER_LAYERS:
        where = ", ".join(won[layer]) if won[layer] else "nowhere in this grid"
        if quick:
            where = "not said (a quick map makes no claim)"
        lines.append(f"- {layer} beats {_below(layer)} (marked, either metric): {where}")
    lines += ["", "## The conditions", ""]
    for condition in summary["conditions"]:
        lines += [
            f"### {condition_label(condition)}",
            "",
            condition["description"] or "",
            "",
            (f"World fields: `{condition['world']}`" if condition["world"] else "The default world")
            + (
                f"; decision costs: `{condition['decision_costs']}`"
                if condition["decision_costs"]
                else ""
            )
            + (
                "; learners keep exploring in the measured life"
                if condition.get("explore_when_measured")
                else ""
            ),
            "",
            f"Mean [95% interval] over n = {n} seeds (life, resources, decision cost: "
            "Student-t; efficiency: percentile bootstrap).",
            "",
            "| mind | " + " | ".join(m.column for m in MEASURES) + " |",
            "|---|" + "---|" * len(MEASURES),
        ]
        for mind, values in condition["minds"].items():
            cells = [_interval(values[m.key]) for m in MEASURES]
            lines.append(f"| {mind} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines)


def _own_minds_section(summary: Mapping[str, Any], quick: bool) -> list[str]:
    """Each mind of one's own against the standard mind of its top layer, per condition."""
    own = summary.get("own_minds") or {}
    if not own:
        return []
    lines = [
        "## Your minds against the standard mind of their top layer",
        "",
        f"Paired difference own - standard over the same n = {summary['seeds']} seeds, 95% "
        "interval as above and the paired t-test's p; "
        + significance_note(quick, marker="**bold**")
        + ".",
        "",
    ]
    for label, about in own.items():
        lines += [
            f"### {label} - {about['against']} (from `{about['source']}`)",
            "",
            "| condition | life expectancy (cycles) | efficiency |",
            "|---|---|---|",
        ]
        for condition in summary["conditions"]:
            found = condition.get("own_comparisons", {}).get(label)
            if found is None:
                continue
            cells = [_cell(found[m], quick) for m in ("life_expectancy", "efficiency")]
            lines.append(f"| {condition_label(condition)} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def _lives(count: int) -> str:
    return f"{count} training {'life' if count == 1 else 'lives'}"


def _below(layer: str) -> str:
    from smca.minds import LADDER

    return LADDER[LADDER.index(layer) - 1]


def _interval(value: Mapping[str, float]) -> str:
    return estimate(value)


def heat_map(path: Path, summary: Mapping[str, Any]) -> Path:
    """The map's figure, one heat map per metric (:mod:`smca_experiments.ladder_map_figure`)."""
    from smca_experiments.ladder_map_figure import heat_map as draw

    return draw(path, summary)
