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
from smca_experiments.ladder import (
    CHECK_RESULT,
    MEASURES,
    PAIRED,
    RUN_FUNCTION,
    by_mind_and_seed,
    ladder_specs,
)
from smca_experiments.ladder import paired_comparisons as pair_minds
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


def map_specs(grid: LadderGrid, size: RunSize, minds: Sequence[str], root_seed: int = 0) -> list:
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
) -> dict[str, Any]:
    """Run (or resume) the map of ``grid_path`` into ``out`` and write its files."""
    from smca.minds import LADDER

    grid = load_grid(grid_path)
    size = grid.quick if quick else grid.full
    if seeds is not None:
        size = size.model_copy(update={"seeds": seeds})
    out.mkdir(parents=True, exist_ok=True)
    specs = map_specs(grid, size, LADDER, root_seed)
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
    summary = summarise_map(grid, size, records, LADDER, root_seed)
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
) -> dict[str, Any]:
    """The JSON of the map: per condition, each mind's summary and each layer's paired
    comparison with the mind below."""
    conditions = []
    for condition in grid.conditions:
        mine = [r for r in records if r["config"].get("condition") == condition.name]
        groups = {m: [r["result"] for r in mine if r["config"]["mind"] == m] for m in minds}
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
            }
        )
    return {
        "experiment": "ladder_map",
        "root_seed": root_seed,
        "seeds": size.seeds,
        "cycles": size.cycles,
        "train_episodes": size.train_episodes,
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
    """Layer -> the conditions where it beats the mind below on some metric (paired
    p < ``alpha``, positive difference)."""
    out: dict[str, list[str]] = {layer: [] for layer in UPPER_LAYERS}
    for condition in summary["conditions"]:
        for layer, metrics in condition["comparisons"].items():
            if any(c["p"] < alpha and c["diff"] > 0 for c in metrics.values()):
                out[layer].append(condition["name"])
    return out


def _cell(c: Mapping[str, Any], digits: int) -> str:
    mark = "**" if c["p"] < 0.05 else ""
    return (
        f"{mark}{c['diff']:+.{digits}f}{mark} [{c['low']:+.{digits}f}, {c['high']:+.{digits}f}]"
        f" p={c['p']:.2g}"
    )


def markdown_report(summary: Mapping[str, Any]) -> str:
    """The map as Markdown: the paired gains per condition and layer, then each
    condition's six minds."""
    n = summary["seeds"]
    lines = [
        "# SMCA ladder map",
        "",
        f"Six cumulative minds in every condition of the declared grid ({summary['grid']}), "
        f"{n} seeds each (the same seeds for every mind and condition), up to "
        f"{summary['cycles']} cycles per life, {_lives(summary['train_episodes'])} before the "
        "measured one for the minds that learn. Every condition declared is reported.",
        "",
        "## Each layer against the mind below",
        "",
        f"Paired difference upper - lower over n = {n} seeds, with its 95% interval "
        "(life: paired Student-t; efficiency: paired percentile bootstrap) and the paired "
        "t-test's p; **bold** where p < 0.05.",
        "",
    ]
    for metric, digits, unit in (("life_expectancy", 1, "cycles"), ("efficiency", 3, "")):
        label = metric.replace("_", " ") + (f" ({unit})" if unit else " (proportion)")
        lines += [f"### {label}", "", "| condition | " + " | ".join(UPPER_LAYERS) + " |"]
        lines.append("|---|" + "---|" * len(UPPER_LAYERS))
        for condition in summary["conditions"]:
            name = condition["name"] + (" (default)" if condition["default"] else "")
            cells = [_cell(condition["comparisons"][u][metric], digits) for u in UPPER_LAYERS]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
        lines.append("")
    won = wins(summary)
    lines += ["## Where each layer wins", ""]
    for layer in UPPER_LAYERS:
        where = ", ".join(won[layer]) if won[layer] else "nowhere in this grid"
        lines.append(f"- {layer} beats {_below(layer)} (p < 0.05, either metric): {where}")
    lines += ["", "## The conditions", ""]
    for condition in summary["conditions"]:
        lines += [
            f"### {condition['name']}" + (" (default)" if condition["default"] else ""),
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


def _lives(count: int) -> str:
    return f"{count} training {'life' if count == 1 else 'lives'}"


def _below(layer: str) -> str:
    from smca.minds import LADDER

    return LADDER[LADDER.index(layer) - 1]


def _interval(value: Mapping[str, float]) -> str:
    return f"{value['mean']:.3g} [{value['low']:.3g}, {value['high']:.3g}]"


def heat_map(path: Path, summary: Mapping[str, Any]) -> Path:
    """Two panels (life, efficiency): rows the layers, columns the conditions, colour
    the paired gain over the mind below; a dot marks p < 0.05."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    conditions = summary["conditions"]
    names = [c["name"] + (" (default)" if c["default"] else "") for c in conditions]
    fig, axes = plt.subplots(
        1, 2, figsize=(2.0 + 1.3 * len(conditions) * 2, 4.2), squeeze=False, constrained_layout=True
    )
    for ax, (metric, digits) in zip(
        axes[0], (("life_expectancy", 1), ("efficiency", 2)), strict=True
    ):
        gain = np.array(
            [[c["comparisons"][u][metric]["diff"] for c in conditions] for u in UPPER_LAYERS]
        )
        p = np.array([[c["comparisons"][u][metric]["p"] for c in conditions] for u in UPPER_LAYERS])
        top = float(np.abs(gain).max()) or 1.0
        image = ax.imshow(gain, cmap="RdBu", vmin=-top, vmax=top, aspect="auto")
        for i in range(gain.shape[0]):
            for j in range(gain.shape[1]):
                star = " *" if p[i, j] < 0.05 else ""
                ax.text(
                    j, i, f"{gain[i, j]:+.{digits}f}{star}", ha="center", va="center", fontsize=7
                )
        ax.set_xticks(range(len(names)), names, rotation=35, ha="right", fontsize=8)
        ax.set_yticks(
            range(len(UPPER_LAYERS)), [f"{u} - {_below(u)}" for u in UPPER_LAYERS], fontsize=8
        )
        unit = "cycles" if metric == "life_expectancy" else "proportion"
        ax.set_title(f"{metric.replace('_', ' ')} gain ({unit})", fontsize=10)
        fig.colorbar(image, ax=ax, shrink=0.8)
    fig.suptitle(
        f"Paired gain of each layer over the mind below, mean over n = {summary['seeds']} seeds "
        "(* paired t-test p < 0.05; intervals in ladder_map.md: life paired Student-t, "
        "efficiency paired percentile bootstrap)",
        fontsize=10,
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
