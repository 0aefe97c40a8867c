"""CPU seconds of one seed of the paper experiment's field, per arm.

The field's family in ``smca experiment confirm`` is 20 seeds x 6 arms of 100 iterations
of 30 slots: what one seed of each arm costs decides whether the default confirmation
run fits its budget. Each arm runs ``--iterations`` iterations on one seed in this
process (CPU time, ``time.process_time``, after a one-iteration warm-up that builds the
cached tables), scaled to the experiment's 100 iterations; the 1-minute load average is
recorded beside each arm, since on a shared machine it sets the figures as much as the
code does. There is no baseline in this run: the figures of the code before a change
are the ones recorded in ``benchmarks/results/field_arms*.json``.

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
                                    [--seed-batches 1,5,10] [--batch-seeds 10]
                                    [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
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

    torch.set_num_threads(1)
    config = PaperExperiment.from_mapping({"scenario": "field"}).scenario_config()
    run_field(config, "full-power", seed=seed + 1, iterations=1)  # warm-up: cached tables
    out: dict[str, dict[str, float]] = {}
    for arm in arms:
        started = time.process_time()
        run_field(config, arm, seed=seed, iterations=iterations)
        cpu = time.process_time() - started
        out[arm] = {
            "cpu_s": cpu,
            "cpu_s_per_seed": cpu * EXPERIMENT_ITERATIONS / iterations,
            "load_1min": os.getloadavg()[0],
        }
    return out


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
    args = parser.parse_args(argv)
    if args.seed_batches is not None and args.arms == ",".join(FIELD_ARMS):
        args.arms = "madqrl"
    arms = [a for a in args.arms.split(",") if a]
    unknown = [a for a in arms if a not in FIELD_ARMS]
    if unknown or args.iterations < 1:
        what = f"unknown arm {unknown[0]!r}" if unknown else "--iterations must be >= 1"
        parser.error(what)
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
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=2) + "\n")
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
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=2) + "\n")
    return result


if __name__ == "__main__":
    main()
