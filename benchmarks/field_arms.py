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

Seed batches (``--seed-batches 1,5,10``): CPU seconds per seed of one arm (``--arms``,
one; default madqrl) on ``--batch-seeds`` seeds (default 10, from ``--seed`` on) run
one at a time with :func:`~fungus_world.field.run_field` against the same seeds in
batches of S with :func:`~fungus_world.field.run_field_seeds` (S = 1: the first seed
alone; S = 5: the first five; S = 10: all ten), in this process, back to back, the
loop's seeds split in two halves around the batches so that a drift of the machine's
load falls on both sides. Each batched seed's summary is checked equal to its run alone
(the work is the same); ``ratio`` is the loop's CPU seconds per seed over the batch's,
on the same seeds. No warm-up is scaled away: each side pays its building of minds and
learners, as a sweep does.

    python -m benchmarks.field_arms [--iterations 100] [--seed 5] [--arms madqrl,...]
                                    [--baseline DIR [--rounds 3]] [--seed-batches 1,5,10]
                                    [--batch-seeds 10] [--json FILE]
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

from benchmarks.output import json_target, write_json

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


def _untimed(result) -> dict:
    summary = result.summary()
    del summary["wall_time_s"]
    return summary


def measure_batches(arm: str, iterations: int, first: int, seeds: int, sizes: Sequence[int]):
    """CPU seconds per seed of ``arm`` on ``seeds`` seeds from ``first``: one at a time
    against batches of each size (the first ``size`` seeds), back to back."""
    import torch
    from smca_experiments.paper_config import PaperExperiment

    from fungus_world.field import run_field, run_field_seeds

    torch.set_num_threads(1)
    config = PaperExperiment.from_mapping({"scenario": "field"}).scenario_config()
    run_field(config, "full-power", seed=first + seeds, iterations=1)  # cached tables
    all_seeds = list(range(first, first + seeds))
    alone_cpu: dict[int, float] = {}
    alone_summary: dict[int, dict] = {}
    loads = {"before": list(os.getloadavg())}

    def alone(part: Sequence[int]) -> None:
        for seed in part:
            started = time.process_time()
            result = run_field(config, arm, seed=seed, iterations=iterations)
            alone_cpu[seed] = time.process_time() - started
            alone_summary[seed] = _untimed(result)

    half = len(all_seeds) // 2
    alone(all_seeds[:half])
    batches: dict[str, dict] = {}
    for size in sorted(sizes):
        part = all_seeds[:size]
        started = time.process_time()
        results = run_field_seeds(config, arm, part, iterations)
        cpu = time.process_time() - started
        batches[str(size)] = {"seeds": part, "cpu_s": cpu, "load_1min": os.getloadavg()[0]}
        batches[str(size)]["_results"] = results
        if size == max(sizes):
            alone(all_seeds[half:])
    loads["after"] = list(os.getloadavg())
    for size, figures in batches.items():
        results = figures.pop("_results")
        part = figures["seeds"]
        for seed, result in zip(part, results, strict=True):
            if seed not in alone_summary:
                alone([seed])
            if _untimed(result) != alone_summary[seed]:
                raise AssertionError(f"seed {seed}: the batch of {size} differs from its run alone")
        loop = sum(alone_cpu[s] for s in part) / len(part)
        figures["cpu_s_per_seed"] = figures["cpu_s"] / len(part)
        figures["loop_cpu_s_per_seed"] = loop
        figures["ratio"] = loop / figures["cpu_s_per_seed"]
        figures["equal_to_alone"] = True
    return {
        "arm": arm,
        "iterations": iterations,
        "alone_cpu_s": {str(s): c for s, c in alone_cpu.items()},
        "batches": batches,
        "load": loads,
    }


def main(argv: Sequence[str] | None = None) -> dict:
    from fungus_world.field.runner import FIELD_ARMS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=EXPERIMENT_ITERATIONS)
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("--arms", default=",".join(FIELD_ARMS))
    parser.add_argument("--seed-batches", default=None, metavar="S,...")
    parser.add_argument("--batch-seeds", type=int, default=10)
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--baseline", type=Path, default=None)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args(argv)
    args.json = json_target(parser, args.json)
    if args.seed_batches is not None and args.arms == ",".join(FIELD_ARMS):
        args.arms = "madqrl"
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
    if args.seed_batches is not None:
        return _seed_batches(args, arms, parser)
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
    write_json(args.json, result)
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
    write_json(args.json, result)
    return result


def _seed_batches(args: argparse.Namespace, arms: list[str], parser) -> dict:
    try:
        sizes = sorted({int(x) for x in args.seed_batches.split(",") if x})
    except ValueError:
        parser.error(f"--seed-batches takes sizes like 1,5,10, got {args.seed_batches!r}")
    if len(arms) != 1 or not sizes or sizes[0] < 1 or sizes[-1] > args.batch_seeds:
        parser.error("--seed-batches needs one arm and sizes from 1 to --batch-seeds")
    result = measure_batches(arms[0], args.iterations, args.seed, args.batch_seeds, sizes)
    result.update({"cpus": os.cpu_count(), "machine": platform.machine(), "first_seed": args.seed})
    table = Table(title=f"field {arms[0]}: CPU s per seed of {args.iterations} iterations")
    for column in ("seeds batched", "batch", "one at a time", "ratio", "load (1 min)"):
        table.add_column(column, justify="right")
    for size, figures in result["batches"].items():
        table.add_row(
            size,
            f"{figures['cpu_s_per_seed']:.1f}",
            f"{figures['loop_cpu_s_per_seed']:.1f}",
            f"{figures['ratio']:.2f}",
            f"{figures['load_1min']:.2f}",
        )
    Console().print(table)
    write_json(args.json, result)
    return result


if __name__ == "__main__":
    main()
