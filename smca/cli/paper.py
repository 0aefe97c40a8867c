"""``smca experiment paper``: every arm on the same seeds, paired tests, the paper's claims."""

from __future__ import annotations

import argparse
from typing import Any

from rich.console import Console
from rich.table import Table
from smca_experiments.formatting import show
from smca_experiments.paper_defaults import DEFAULT_SEEDS, DEFAULT_SLOTS, QUICK_SEEDS

from smca.cli.link import PRESETS
from smca.cli.shell import InputError, positive_int
from smca.cli.sweep import (
    add_seed_batch_argument,
    add_sweep_arguments,
    check_inputs_apart,
    sweep_options,
)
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
        help=f"seeds per arm (default: {DEFAULT_SEEDS['link']} in the link, "
        f"{DEFAULT_SEEDS['field']} in the field; --quick {QUICK_SEEDS})",
    )
    paper.add_argument(
        "--iterations",
        help="iterations to report, comma separated (default: 25,50,75,100, --quick a tenth)",
    )
    paper.add_argument(
        "--arms",
        help="arms, comma separated (default: every arm of the scenario: madqrl, qlearning, "
        "qlearning-compact, full-power, random, oracle)",
    )
    paper.add_argument(
        "--slots",
        type=positive_int,
        help=f"slots per iteration (default: the scenario's, {DEFAULT_SLOTS['field']} in the "
        f"field, {DEFAULT_SLOTS['link']} in the link; --quick a fifth)",
    )
    paper.add_argument(
        "--out", metavar="DIR", help="results folder, resumable (default: runs/paper/<scenario>)"
    )
    paper.add_argument(
        "--quick",
        action="store_true",
        help=f"an under-a-minute version ({QUICK_SEEDS} seeds, a tenth of the iterations, a "
        "fifth of the slots, unless given) that makes no claim about the paper",
    )
    add_sweep_arguments(paper)
    add_seed_batch_argument(
        paper,
        "seeds of one arm run as one batch (the link's and the field's; 10: "
        "the link's cost per seed is lowest at 10-15, EXPERIMENTS.md)",
    )
    paper.add_argument(
        "--device",
        choices=("cpu", "cuda"),
        default="cpu",
        help="where the link's batched MADQRL networks run (default cpu, the tested path; "
        "cuda: a GPU torch sees, its runs kept apart from the CPU's)",
    )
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


def check_device(device: str, scenario: str) -> None:
    """Refuse, before anything is written, a device the run cannot use."""
    if device == "cpu":
        return
    if scenario != "link":
        raise InputError(f"--device {device}: the field's learners run on the CPU only")
    from smca.learning.stacked.device import resolve_device

    try:
        resolve_device(device)
    except ValueError as error:  # "device 'cuda': why"; the flag names the device
        raise InputError(f"--device {device}: {str(error).split(': ', 1)[-1]}") from None


def experiment_paper(args: argparse.Namespace, console: Console) -> int:
    from smca_experiments.formatting import QUICK_NOTE
    from smca_experiments.lock import folder_lock
    from smca_experiments.paper import run_paper

    experiment = paper_experiment(args)
    check_device(args.device, experiment.scenario)
    out = check_output_folder(args.out or f"runs/paper/{experiment.scenario}", "results")
    figures = ("fig2_energy.png", "fig3_memory.png", "fig4_learning.png", "fig5_curves.png")
    writes = ("paper_runs.jsonl", "paper_runs.jsonl.damaged", "paper_summary.json")
    check_inputs_apart(out, (*writes, "paper_report.md", *figures), {"--config": args.config})
    options = sweep_options(args)
    options.pop("root_seed", None)
    with folder_lock(out):  # the sweep and the report after it
        summary = run_paper(
            out,
            experiment,
            quick=args.quick,
            seed_batch=args.seed_batch,
            device=args.device,
            **options,
        )
    for table in results_tables(summary):
        show(console, table)
    if args.quick:
        console.print(f"{QUICK_NOTE} about the paper")
    meta = summary["meta"]
    console.print(
        f"wrote {out}/paper_report.md, paper_summary.json, paper_runs.jsonl and fig2-5 PNGs "
        f"in {meta['wall_seconds']:.0f} s wall, {meta['run_cpu_seconds']:.0f} s CPU in the runs"
    )
    return 0


KEYS = {
    "radio_energy_efficiency": "radio energy\nbit/J",
    "delivery_ratio": "delivery\nratio",
    "memory_bytes": "learner memory\nbytes",
}
"""The metrics of the paper's three claims, with their short headers (the terminal shows
these; the report has every metric, whole-robot bit/J and success rate too)."""


def results_tables(summary: dict[str, Any]) -> list[Table]:
    """Every arm at the last reported iteration; then the paper's claims, in a table of
    their own."""
    from smca_experiments.formatting import (
        interval,
        name_column,
        number,
        number_column,
        p_value,
        percent,
        stacked,
        table,
    )

    last = str(summary["iterations"][-1])
    n = summary["n"]
    quick = bool(summary.get("meta", {}).get("quick"))
    mark = "QUICK RUN, NO CLAIM: " if quick else ""
    arms = table(
        f"{mark}{summary['scenario']} scenario, preset {summary['preset']}, iteration {last}: "
        "mean and 95% interval",
        f"n = {n} seeds per arm, the same seeds and channels for every arm; 95% intervals: "
        "Student-t for bit/J and bytes, percentile bootstrap for proportions. radio energy: "
        "delivered bits per joule of transmit and learner-chosen motion energy; delivery "
        "ratio: delivered / created messages; arms as --arms names them (the report has every "
        "metric)",
    )
    name_column(arms, "arm")
    for header in KEYS.values():
        number_column(arms, header)
    for arm in summary["arms"]:
        cells = []
        for key in KEYS:
            v = summary["stats"][arm][key][last]
            cells.append(stacked(number(v["mean"]), interval(v["low"], v["high"])))
        arms.add_row(arm, *cells)  # the name --arms takes; the report gives the long labels
    tables = [arms]
    if summary.get("claims"):
        claims = table(
            f"{mark}the paper's claims, MADQRL over Q-learning at iteration {last}",
            f"ours: (MADQRL - Q-learning) / Q-learning, n/a where the baseline's interval "
            f"reaches 0; diff: paired mean difference, 95% t interval, the paired t-test's "
            f"p over n = {n} seeds and Holm's p over the family of every claim at every "
            "reported iteration (BH q in paper_summary.json); Holm's p < 0.05 decides a "
            "verdict, a quick run none",
        )
        claims.add_column("claim", overflow="fold", min_width=12)
        number_column(claims, "ours")
        number_column(claims, "paper")
        number_column(claims, "diff")
        claims.add_column("verdict", overflow="fold")
        for claim in summary["claims"].values():
            row = claim["at"][last]
            paper = row["paper_percent"]
            claims.add_row(
                claim["label"],
                percent(row["ours_percent"]),
                "-" if paper is None else percent(paper),
                stacked(
                    number(row["diff"], sign=True),
                    interval(row["low"], row["high"], sign=True),
                    f"p {p_value(row['p'])}",
                    f"Holm {p_value(row['p_holm'])}" if "p_holm" in row else "",
                ),
                claim["overall"],
            )
        tables.append(claims)
    return tables
