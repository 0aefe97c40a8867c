"""CPU seconds of one seed of the paper experiment's field, per arm.

The field's family in ``smca experiment confirm`` is 20 seeds x 6 arms of 100 iterations
of 30 slots: what one seed of each arm costs decides whether the default confirmation
run fits its budget. Each arm runs ``--iterations`` iterations on one seed in this
process (CPU time, ``time.process_time``, after a one-iteration warm-up that builds the
cached tables), scaled to the experiment's 100 iterations; the 1-minute load average is
recorded beside each arm, since on a shared machine it sets the figures as much as the
code does. The oracle arm also reports its planning (the CPU time inside the oracle's
``levels`` and ``repositions``).

With ``--baseline DIR`` (a checkout of other code, e.g. ``git worktree add DIR main``)
the same measurement runs in fresh processes, ``--rounds`` times, taking turns between
DIR's ``fungus_world`` and ``smca`` and this tree's, with ``uptime`` recorded before each
round: the medians and their ratios are what a change bought, on the same load.

    python -m benchmarks.field_arms [--iterations 100] [--seed 5] [--arms madqrl,...]
                                    [--baseline DIR [--rounds 3]] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

from rich.console import Console
from rich.table import Table

EXPERIMENT_ITERATIONS = 100
"""Iterations of one seed of the paper experiment (its last reported iteration)."""


def measure(arms: Sequence[str], iterations: int, seed: int) -> dict:
    """CPU seconds of each arm's ``iterations`` iterations on ``seed``, and the load."""
    import torch
    from smca_experiments.paper_config import PaperExperiment

    from fungus_world.field import run_field
    from fungus_world.field.oracle import FieldOracle

    torch.set_num_threads(1)
    config = PaperExperiment.from_mapping({"scenario": "field"}).scenario_config()
    run_field(config, "full-power", seed=seed + 1, iterations=1)  # warm-up: cached tables
    planning = [0.0]

    def timed(method):
        def call(*args, **kwargs):
            started = time.process_time()
            try:
                return method(*args, **kwargs)
            finally:
                planning[0] += time.process_time() - started

        return call

    out: dict[str, dict[str, float]] = {}
    scale = EXPERIMENT_ITERATIONS / iterations
    for arm in arms:
        planning[0] = 0.0
        methods = {name: getattr(FieldOracle, name) for name in ("levels", "repositions")}
        for name, method in methods.items():
            setattr(FieldOracle, name, timed(method))
        try:
            started = time.process_time()
            run_field(config, arm, seed=seed, iterations=iterations)
            cpu = time.process_time() - started
        finally:
            for name, method in methods.items():
                setattr(FieldOracle, name, method)
        out[arm] = {
            "cpu_s": cpu,
            "cpu_s_per_seed": cpu * scale,
            "load_1min": os.getloadavg()[0],
        }
        if arm == "oracle":
            out[arm]["planning_cpu_s_per_seed"] = planning[0] * scale
    return out


def compare(baseline: Path, arms: Sequence[str], iterations: int, seed: int, rounds: int) -> dict:
    """Medians over ``rounds`` fresh-process runs of this measurement, taking turns
    between the code at ``baseline`` and this tree's, and their ratios (this / baseline)."""
    here = Path(__file__).resolve().parents[1]
    script = Path(__file__).resolve()
    runs: dict[str, list[dict]] = {"baseline": [], "this": []}
    uptimes = []
    with tempfile.TemporaryDirectory() as scratch:
        for r in range(rounds):
            uptimes.append(_uptime())
            for who, root in (("baseline", baseline.resolve()), ("this", here)):
                out = Path(scratch) / f"{who}_{r}.json"
                command = [sys.executable, str(script), "--arms", ",".join(arms)]
                command += ["--iterations", str(iterations), "--seed", str(seed)]
                command += ["--json", str(out)]
                env = {**os.environ, "PYTHONPATH": str(root)}
                subprocess.run(command, cwd=root, env=env, check=True, capture_output=True)
                runs[who].append(json.loads(out.read_text())["arms"])
    keys = ("cpu_s_per_seed", "planning_cpu_s_per_seed")
    medians: dict[str, dict[str, dict[str, float]]] = {}
    for who, results in runs.items():
        medians[who] = {
            arm: {
                key: statistics.median(result[arm][key] for result in results)
                for key in keys
                if key in results[0][arm]
            }
            for arm in arms
        }
    ratios = {
        arm: {
            key: medians["this"][arm][key] / medians["baseline"][arm][key]
            for key in medians["this"][arm]
        }
        for arm in arms
    }
    return {"rounds": runs, "uptime": uptimes, "median": medians, "ratio": ratios}


def _uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:  # no uptime here: the load averages alone
        return "load average: " + ", ".join(f"{v:.2f}" for v in os.getloadavg())


def main(argv: Sequence[str] | None = None) -> dict:
    from fungus_world.field.runner import FIELD_ARMS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=EXPERIMENT_ITERATIONS)
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("--arms", default=",".join(FIELD_ARMS))
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--baseline", type=Path, default=None)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args(argv)
    arms = [a for a in args.arms.split(",") if a]
    unknown = [a for a in arms if a not in FIELD_ARMS]
    if unknown or args.iterations < 1:
        what = f"unknown arm {unknown[0]!r}" if unknown else "--iterations must be >= 1"
        parser.error(what)
    if args.baseline is not None:
        if not (args.baseline / "fungus_world").is_dir() or args.rounds < 1:
            what = "--rounds must be >= 1" if args.rounds < 1 else "has no fungus_world"
            parser.error(f"--baseline {args.baseline}: {what}")
        return _report_comparison(args, arms)
    arm_figures = measure(arms, args.iterations, args.seed)
    result = {
        "iterations": args.iterations,
        "seed": args.seed,
        "cpus": os.cpu_count(),
        "machine": platform.machine(),
        "arms": arm_figures,
        "cpu_s_per_seed_all_arms": sum(a["cpu_s_per_seed"] for a in arm_figures.values()),
    }
    table = Table(title=f"field: CPU s per seed of {EXPERIMENT_ITERATIONS} iterations, per arm")
    for column in ("arm", "CPU s per seed", "load (1 min)"):
        table.add_column(column, justify="left" if column == "arm" else "right")
    for arm, figures in arm_figures.items():
        table.add_row(arm, f"{figures['cpu_s_per_seed']:.1f}", f"{figures['load_1min']:.2f}")
    table.add_row("all arms", f"{result['cpu_s_per_seed_all_arms']:.1f}", "")
    Console().print(table)
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=2) + "\n")
    return result


def _report_comparison(args: argparse.Namespace, arms: list[str]) -> dict:
    result = {
        "iterations": args.iterations,
        "seed": args.seed,
        "cpus": os.cpu_count(),
        "machine": platform.machine(),
        "baseline": str(args.baseline),
        **compare(args.baseline, arms, args.iterations, args.seed, args.rounds),
    }
    table = Table(
        title=f"field: CPU s per seed of {EXPERIMENT_ITERATIONS} iterations, median of "
        f"{args.rounds} rounds"
    )
    for column in ("arm", "baseline", "this", "this / baseline"):
        table.add_column(column, justify="left" if column == "arm" else "right")
    for arm in arms:
        for key, label in (("cpu_s_per_seed", arm), ("planning_cpu_s_per_seed", "  planning")):
            if key in result["median"]["this"][arm]:
                table.add_row(
                    label,
                    f"{result['median']['baseline'][arm][key]:.2f}",
                    f"{result['median']['this'][arm][key]:.2f}",
                    f"{result['ratio'][arm][key]:.3f}",
                )
    Console().print(table)
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=2) + "\n")
    return result


if __name__ == "__main__":
    main()
