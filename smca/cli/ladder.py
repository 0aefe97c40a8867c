"""``smca experiment ladder``: the six cumulative minds in the classic world over many seeds."""

from __future__ import annotations

import argparse
from typing import Any

from rich.console import Console
from rich.table import Table
from smca_experiments.formatting import show

from smca.cli.shell import InputError, non_negative_int, positive_int
from smca.cli.sweep import (
    add_seed_batch_argument,
    add_sweep_arguments,
    check_inputs_apart,
    sweep_options,
)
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
    add_own_mind_arguments(ladder)
    ladder.add_argument(
        "--minds",
        metavar="NAME,...",
        type=standard_minds,
        help="the standard minds to sweep, comma separated, or none (with --mind-config) "
        "(default: all six)",
    )
    ladder.add_argument(
        "--out", metavar="DIR", default="runs/ladder", help="results folder (resumable)"
    )
    add_sweep_arguments(ladder)
    add_seed_batch_argument(ladder)
    ladder.set_defaults(handler=experiment_ladder)


def add_own_mind_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--mind-config",
        metavar="FILE",
        action="append",
        default=[],
        help="a mind of your own (TOML/JSON), swept on the same seeds beside the standard "
        "minds and paired against the standard mind of its top layer; repeat for more",
    )


def standard_minds(text: str) -> list[str]:
    """``reactive,learning`` -> those standard minds, in ladder order; ``none`` -> []."""
    from smca.minds import LADDER

    if text.strip() == "none":
        return []
    names = [name.strip() for name in text.split(",") if name.strip()]
    unknown = [name for name in names if name not in LADDER]
    if unknown or not names:
        raise argparse.ArgumentTypeError(
            f"expected standard minds ({', '.join(LADDER)}) or none, got {text!r}"
        )
    return [name for name in LADDER if name in names]


def own_minds(args: argparse.Namespace) -> list:
    """The --mind-config minds, each read and checked before anything runs."""
    from smca_experiments.own_minds import load_own_minds

    from smca.minds import LADDER

    return load_own_minds(args.mind_config, taken=LADDER)


def own_mind_inputs(args: argparse.Namespace) -> dict[str, str]:
    """The --mind-config files, keyed as messages name them, for the inputs-apart check."""
    return {f"--mind-config {path}": path for path in args.mind_config}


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
    if args.minds == [] and not args.mind_config:
        raise InputError("--minds none leaves nothing to sweep: give --mind-config FILE")
    own = own_minds(args)
    out = check_output_folder(args.out, "results")
    writes = ("ladder_runs.jsonl", "ladder_runs.jsonl.damaged", "ladder_summary.csv")
    inputs = {"--world": args.world, **own_mind_inputs(args)}
    check_inputs_apart(out, (*writes, "ladder_summary.json", "ladder.png"), inputs)
    options = sweep_options(args)
    with folder_lock(out):  # the sweep and the summaries after it
        result = run_ladder(
            out,
            seeds=args.seeds,
            cycles=args.cycles,
            train_episodes=args.train_episodes,
            world=world,
            decision_costs=args.decision_costs,
            minds=args.minds,
            own_minds=own,
            seed_batch=args.seed_batch,
            **options,
        )
    where = f"world {args.world}" if args.world else "default world"
    title = f"SMCA ladder, classic {where}: mean and 95% interval"
    caption = (
        f"n = {args.seeds} seeds per mind, the same seeds for every mind; 95% intervals: "
        "Student-t, efficiency percentile bootstrap"
    )
    show(console, interval_table(title, "mind", result["minds"], MEASURES, caption))
    if result["comparisons"]:
        show(console, comparison_table(result["comparisons"], args.seeds, list(result["minds"])))
    if result["own_comparisons"]:
        show(console, own_table(result["own_comparisons"], args.seeds))
    console.print(f"wrote {out}/ladder_summary.csv, ladder_summary.json, ladder.png")
    return 0


def own_table(comparisons: dict[str, Any], seeds: int) -> Table:
    """Each mind of one's own against the standard mind of its top layer."""
    rows = {f"{label} - {c['against']}": c for label, c in comparisons.items()}
    title = "your minds against the standard mind of their top layer, over the same seeds"
    return comparison_table(rows, seeds, [], title=title)


def comparison_table(
    comparisons: dict[str, Any], seeds: int, minds: list[str], title: str = ""
) -> Table:
    """Each mind minus the one below, paired over seeds: the difference, its 95% interval,
    p and (where the family was corrected) Holm's p, each on its own line of the cell."""
    from smca_experiments.formatting import (
        interval,
        name_column,
        number,
        number_column,
        p_value,
        significance_note,
        significant,
        stacked,
        table,
    )

    metrics_shown = ("life_expectancy", "efficiency")
    tests = [metrics[m] for metrics in comparisons.values() for m in metrics_shown]
    corrected = bool(tests) and all("p_holm" in c for c in tests)
    family = (
        f", and Holm's p over the family of these {len(tests)} tests (BH q beside it in "
        "ladder_summary.json)"
        if corrected
        else " (these tests are outside the ladder's family)"
    )
    out = table(
        title or "each mind minus the one below, paired over the same seeds",
        f"n = {seeds} seeds; difference, its 95% paired Student-t interval and the two-sided "
        f"paired t-test's p (one method for both metrics){family}; "
        + significance_note(quick=False, corrected=corrected),
    )
    name_column(out, "mind")
    for metric in metrics_shown:
        number_column(out, metric.replace("_", " "))
    for upper, metrics in comparisons.items():
        cells = []
        for metric in metrics_shown:
            c = metrics[metric]
            star = "*" if significant(c, quick=False) else ""
            cells.append(
                stacked(
                    number(c["diff"], sign=True) + star,
                    interval(c["low"], c["high"], sign=True),
                    f"p {p_value(c['p'])}",
                    f"Holm {p_value(c['p_holm'])}" if corrected else "",
                )
            )
        out.add_row(f"{upper} - {minds[minds.index(upper) - 1]}" if minds else upper, *cells)
    return out
