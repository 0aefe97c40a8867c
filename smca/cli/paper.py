"""``smca experiment paper``: MADQRL-SMCA against Q-Learning-SMCA, beside the paper's claims."""

from __future__ import annotations

import argparse
from typing import Any

from rich.console import Console
from rich.table import Table

from smca.cli.shell import InputError, positive_int
from smca.cli.sweep import add_sweep_arguments, sweep_options
from smca.files import check_output_folder


def add_parser(experiments: Any) -> None:
    paper = experiments.add_parser("paper", help="MADQRL vs Q-learning in the field (the paper)")
    paper.add_argument(
        "--seeds", type=positive_int, help="seeds per learner (default: 10, --quick 2)"
    )
    paper.add_argument(
        "--iterations",
        help="iterations to report, comma separated (default: 25,50,75,100, --quick 2,5,7,10)",
    )
    paper.add_argument(
        "--slots", type=positive_int, help="slots per iteration (default: 50, --quick 10)"
    )
    paper.add_argument("--out", default="runs/paper", help="results folder (resumable)")
    paper.add_argument(
        "--quick",
        action="store_true",
        help="a one-minute version: fewer seeds, slots and iterations, unless given",
    )
    add_sweep_arguments(paper)
    paper.set_defaults(handler=experiment_paper)


FULL = {"seeds": 10, "slots": 50, "iterations": "25,50,75,100"}
QUICK = {"seeds": 2, "slots": 10, "iterations": "2,5,7,10"}
"""The defaults of a full run and of ``--quick``; what is given on the command line wins."""


def paper_settings(args: argparse.Namespace) -> tuple[int, int, list[int]]:
    """Seeds, slots per iteration and iterations: what was given, else the defaults of a
    full or a ``--quick`` run."""
    defaults = QUICK if args.quick else FULL
    seeds = defaults["seeds"] if args.seeds is None else args.seeds
    slots = defaults["slots"] if args.slots is None else args.slots
    text = defaults["iterations"] if args.iterations is None else args.iterations
    try:
        iterations = sorted({int(k) for k in text.split(",") if k.strip()})
    except ValueError:
        raise InputError(
            f"--iterations: expected numbers like 25,50,75,100, got {text!r}"
        ) from None
    if not iterations or iterations[0] < 1:
        raise InputError("--iterations: every iteration must be at least 1")
    return seeds, slots, iterations


def experiment_paper(args: argparse.Namespace, console: Console) -> int:
    from experiments.lock import folder_lock
    from experiments.paper import LABELS, LEARNERS, METRICS, PAPER_CLAIMS, run_paper

    seeds, slots, iterations = paper_settings(args)
    out = check_output_folder(args.out, "results")
    options = sweep_options(args)
    with folder_lock(out):  # the sweep and the report after it
        result = run_paper(out, seeds=seeds, iterations=iterations, slots=slots, **options)
    table = Table(
        title=f"MADQRL-SMCA vs Q-Learning-SMCA: {seeds} seeds, {slots} slots/iteration",
        header_style="bold",
    )
    table.add_column("metric")
    table.add_column("iteration", justify="right")
    for learner in LEARNERS:
        table.add_column(LABELS[learner], justify="right")
    table.add_column("ours", justify="right")
    table.add_column("paper", justify="right")
    for metric, label, _ in METRICS:
        for k in [str(k) for k in iterations] + ["average"]:
            row = [label if k == str(iterations[0]) else "", k]
            for learner in LEARNERS:
                value = result["stats"][learner][metric].get(k)
                row.append("" if value is None else f"{value['mean']:.4g}")
            gain = result["improvement"][metric][k]
            claim = PAPER_CLAIMS[metric].get(int(k) if k != "average" else "average")
            row += [f"{gain:+.1f}%", "-" if claim is None else f"+{claim:.2f}%"]
            table.add_row(*row)
    console.print(table)
    console.print(
        f"wrote {out}/paper_report.md, paper_summary.json and fig2-4 PNGs "
        f"in {result['wall_seconds']:.0f} s"
    )
    return 0
