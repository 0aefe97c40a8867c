"""``smca experiment ladder``: the six cumulative minds in the classic world over many seeds."""

from __future__ import annotations

import argparse
from typing import Any

from rich.console import Console
from rich.table import Table

from smca.cli.shell import non_negative_int, positive_int
from smca.cli.sweep import add_sweep_arguments, check_inputs_apart, sweep_options
from smca.files import check_output_folder


def add_parser(experiments: Any) -> None:
    ladder = experiments.add_parser("ladder", help="the six cumulative minds in the classic world")
    ladder.add_argument("--seeds", type=positive_int, default=30, help="seeds per mind")
    ladder.add_argument("--cycles", type=positive_int, default=500, help="cycles per run")
    ladder.add_argument(
        "--train-episodes",
        type=non_negative_int,
        default=10,
        help="lives each learning mind lives before the measured one",
    )
    ladder.add_argument(
        "--world", metavar="FILE", help="world config (TOML or JSON; default: the default world)"
    )
    ladder.add_argument(
        "--decision-costs",
        metavar="LEVEL=ENERGY,...",
        type=decision_costs,
        help="energy a layer costs each cycle it is consulted, e.g. deliberative=0,metacontrol=0 "
        f"(default: {default_costs()})",
    )
    ladder.add_argument("--out", default="runs/ladder", help="results folder (resumable)")
    add_sweep_arguments(ladder)
    ladder.set_defaults(handler=experiment_ladder)


def default_costs() -> str:
    from smca.core.mind import DEFAULT_DECISION_COSTS

    return ", ".join(f"{level} {cost:g}" for level, cost in DEFAULT_DECISION_COSTS.items())


def decision_costs(text: str) -> dict[str, float]:
    """``deliberative=0,metacontrol=0.2`` -> {level: energy}, every level and value checked."""
    from smca.core.levels import LEVELS

    costs: dict[str, float] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        level, sep, value = part.partition("=")
        level = level.strip()
        if not sep or level not in LEVELS:
            raise argparse.ArgumentTypeError(
                f"expected LEVEL=ENERGY with LEVEL one of {', '.join(LEVELS)}, got {part!r}"
            )
        try:
            energy = float(value)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{level}: {value.strip()!r} is not a number"
            ) from None
        if not 0.0 <= energy < float("inf"):
            raise argparse.ArgumentTypeError(
                f"{level}: a decision cost is at least 0, got {energy}"
            )
        costs[level] = energy
    if not costs:
        raise argparse.ArgumentTypeError("give at least one LEVEL=ENERGY")
    return costs


def world_mapping(path: str | None) -> dict[str, Any]:
    """The world config a file describes, validated, as the fields that differ from the
    default world (what the run configs and their keys hold)."""
    if path is None:
        return {}
    from fungus_world.classic import WorldConfig

    return WorldConfig.from_file(path).model_dump(mode="json", exclude_defaults=True)


def experiment_ladder(args: argparse.Namespace, console: Console) -> int:
    from smca_experiments.ladder import MEASURES, run_ladder
    from smca_experiments.lock import folder_lock
    from smca_experiments.report import summary_table as interval_table

    world = world_mapping(args.world)
    out = check_output_folder(args.out, "results")
    writes = ("ladder_runs.jsonl", "ladder_runs.jsonl.damaged", "ladder_summary.csv")
    check_inputs_apart(out, (*writes, "ladder_summary.json", "ladder.png"), {"--world": args.world})
    options = sweep_options(args)
    with folder_lock(out):  # the sweep and the summaries after it
        result = run_ladder(
            out,
            seeds=args.seeds,
            cycles=args.cycles,
            train_episodes=args.train_episodes,
            world=world,
            decision_costs=args.decision_costs,
            **options,
        )
    where = f"world {args.world}" if args.world else "default world"
    title = f"SMCA ladder, classic {where}: mean [95% interval] over {args.seeds} seeds"
    console.print(interval_table(title, "mind", result["minds"], MEASURES))
    if result["comparisons"]:
        console.print(comparison_table(result["comparisons"], args.seeds))
    console.print(f"wrote {out}/ladder_summary.csv, ladder_summary.json, ladder.png")
    return 0


def comparison_table(comparisons: dict[str, Any], seeds: int) -> Table:
    """Each mind minus the one below, paired over seeds: diff [95% interval] and p."""
    table = Table(
        title=f"each mind minus the one below, paired over {seeds} seeds: diff [95% interval], p",
        header_style="bold",
    )
    table.add_column("mind")
    for metric in ("life_expectancy", "efficiency"):
        table.add_column(metric.replace("_", " "), justify="right")
    for upper, metrics in comparisons.items():
        cells = []
        for metric in ("life_expectancy", "efficiency"):
            c = metrics[metric]
            digits = 1 if metric == "life_expectancy" else 3
            cells.append(
                f"{c['diff']:+.{digits}f} [{c['low']:+.{digits}f}, {c['high']:+.{digits}f}], "
                f"p={c['p']:.3g}"
            )
        table.add_row(upper, *cells)
    return table
