"""``smca experiment paper``: every arm on the same seeds, paired tests, the paper's claims."""

from __future__ import annotations

import argparse
import math
from typing import Any

from rich.console import Console
from rich.table import Table

from smca.cli.link import PRESETS
from smca.cli.shell import InputError, positive_int
from smca.cli.sweep import add_sweep_arguments, sweep_options
from smca.files import check_output_folder


def add_parser(experiments: Any) -> None:
    paper = experiments.add_parser(
        "paper", help="MADQRL vs Q-learning and arms without learning (the paper)"
    )
    paper.add_argument(
        "--scenario",
        choices=("link", "field"),
        help="link: the paper's robots A and B; field: the agriculture field (default: field)",
    )
    paper.add_argument(
        "--preset", choices=PRESETS, help="paper, or tuned: our engineering (default: paper)"
    )
    paper.add_argument(
        "--config",
        metavar="FILE",
        help="experiment settings (TOML or JSON: preset, scenario, seeds, iterations, arms, "
        "[link] / [field] tables over the preset); flags given here win",
    )
    paper.add_argument(
        "--seeds",
        type=positive_int,
        help="seeds per arm (default: 7 in the link, 10 in the field; --quick 2)",
    )
    paper.add_argument(
        "--iterations",
        help="iterations to report, comma separated (default: 25,50,75,100, --quick a tenth)",
    )
    paper.add_argument(
        "--arms",
        help="arms, comma separated (default: every arm of the scenario: madqrl, qlearning, "
        "qlearning-compact, full-power, random, and in the link oracle)",
    )
    paper.add_argument(
        "--slots",
        type=positive_int,
        help="slots per iteration (default: the scenario's, 50 in the field, 100 in the link; "
        "--quick a fifth)",
    )
    paper.add_argument("--out", help="results folder, resumable (default: runs/paper/<scenario>)")
    paper.add_argument(
        "--quick",
        action="store_true",
        help="an under-a-minute version (2 seeds, a tenth of the iterations, a fifth of the "
        "slots, unless given) that makes no claim about the paper",
    )
    add_sweep_arguments(paper)
    paper.set_defaults(handler=experiment_paper)


def _iterations(text: str | None) -> list[int] | None:
    if text is None:
        return None
    try:
        values = sorted({int(k) for k in text.split(",") if k.strip()})
    except ValueError:
        raise InputError(
            f"--iterations: expected numbers like 25,50,75,100, got {text!r}"
        ) from None
    if not values or values[0] < 1:
        raise InputError("--iterations: every iteration must be at least 1")
    return values


def paper_experiment(args: argparse.Namespace):
    """The experiment the flags ask for: defaults, then ``--config``, then the flags; with
    ``--quick`` the quick version of whatever was not given."""
    from smca_experiments.paper_config import PaperExperiment, quick

    changes: dict[str, Any] = {
        "preset": args.preset,
        "scenario": args.scenario,
        "arms": None if args.arms is None else [a.strip() for a in args.arms.split(",")],
    }
    if getattr(args, "seed", 0) != 0:
        changes["root_seed"] = args.seed
    experiment = PaperExperiment.load(args.config, changes)
    if args.quick:
        experiment = quick(experiment, seeds_given=False)
    given: dict[str, Any] = {"seeds": args.seeds, "iterations": _iterations(args.iterations)}
    if args.slots is not None:
        table = dict(getattr(experiment, experiment.scenario))
        table["slots"] = args.slots
        given[experiment.scenario] = table
    return experiment.with_changes(**given)


def paper_settings(args: argparse.Namespace) -> tuple[int, int, list[int]]:
    """Seeds, slots per iteration and iterations of the experiment the flags ask for."""
    experiment = paper_experiment(args)
    return experiment.seeds, experiment.scenario_config().slots, experiment.iterations


def experiment_paper(args: argparse.Namespace, console: Console) -> int:
    from smca_experiments.lock import folder_lock
    from smca_experiments.paper import run_paper

    experiment = paper_experiment(args)
    out = check_output_folder(args.out or f"runs/paper/{experiment.scenario}", "results")
    options = sweep_options(args)
    options.pop("root_seed", None)
    with folder_lock(out):  # the sweep and the report after it
        summary = run_paper(out, experiment, quick=args.quick, **options)
    console.print(results_table(summary))
    if args.quick:
        console.print(
            "quick mode: too few seeds and iterations; these numbers make no claim about the paper"
        )
    meta = summary["meta"]
    console.print(
        f"wrote {out}/paper_report.md, paper_summary.json, paper_runs.jsonl and fig2-5 PNGs "
        f"in {meta['wall_seconds']:.0f} s wall, {meta['run_cpu_seconds']:.0f} s CPU in the runs"
    )
    return 0


def results_table(summary: dict[str, Any]) -> Table:
    """Every arm at the last reported iteration, and the paper's claims."""
    last = str(summary["iterations"][-1])
    n = summary["n"]
    table = Table(
        title=f"{summary['scenario']} scenario, preset {summary['preset']}: iteration {last}, "
        f"mean [95% interval] over n = {n} seeds (t; bootstrap for proportions)",
        header_style="bold",
    )
    table.add_column("arm")
    keys = ("radio_energy_efficiency", "energy_efficiency", "delivery_ratio", "memory_bytes")
    for key in keys:
        table.add_column(summary["metrics"][key]["label"], justify="right")
    for arm in summary["arms"]:
        cells = []
        for key in keys:
            v = summary["stats"][arm][key][last]
            interval = "" if not math.isfinite(v["low"]) else f" [{v['low']:.3g}, {v['high']:.3g}]"
            cells.append(f"{v['mean']:.3g}{interval}")
        table.add_row(summary["labels"][arm], *cells)
    for claim in summary.get("claims", {}).values():
        row = claim["at"][last]
        paper = row["paper_percent"]
        table.add_row(
            f"claim: {claim['label']}",
            f"ours {row['ours_percent']:+.1f}%",
            f"paper {'-' if paper is None else f'+{paper:.2f}%'}",
            f"p {row['p']:.3g}" if math.isfinite(row["p"]) else "p n/a",
            claim["overall"],
        )
    return table
