"""``smca experiment ladder``: the six cumulative minds in the classic world over many seeds."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.console import Console

from smca.cli.shell import non_negative_int, positive_int
from smca.cli.sweep import add_sweep_arguments, sweep_options


def add_parser(experiments: Any) -> None:
    ladder = experiments.add_parser("ladder", help="the six cumulative minds in the classic world")
    ladder.add_argument(
        "--seeds", type=positive_int, default=30, help="seeds per mind (default 30)"
    )
    ladder.add_argument("--cycles", type=positive_int, default=500, help="cycles per run")
    ladder.add_argument(
        "--train-episodes",
        type=non_negative_int,
        default=20,
        help="lives each mind lives before the measured one (default 20)",
    )
    ladder.add_argument("--out", default="runs/ladder", help="results folder (resumable)")
    add_sweep_arguments(ladder)
    ladder.set_defaults(handler=experiment_ladder)


def experiment_ladder(args: argparse.Namespace, console: Console) -> int:
    from experiments.ladder import MEASURES, run_ladder
    from experiments.report import summary_table as interval_table

    out = Path(args.out)
    result = run_ladder(
        out,
        seeds=args.seeds,
        cycles=args.cycles,
        train_episodes=args.train_episodes,
        **sweep_options(args),
    )
    title = f"SMCA ladder, classic world: mean [95% interval] over {args.seeds} seeds"
    console.print(interval_table(title, "mind", result["minds"], MEASURES))
    console.print(f"wrote {out}/ladder_summary.csv, ladder_summary.json, ladder.png")
    return 0
