"""CPU seconds of one seed of the paper experiment's field, per arm.

The field's family in ``smca experiment confirm`` is 20 seeds x 6 arms of 100 iterations
of 30 slots: what one seed of each arm costs decides whether the default confirmation
run fits its budget. Each arm runs ``--iterations`` iterations on one seed in this
process (CPU time, ``time.process_time``, after a one-iteration warm-up that builds the
cached tables), scaled to the experiment's 100 iterations; the 1-minute load average is
recorded beside each arm, since on a shared machine it sets the figures as much as the
code does. There is no baseline in this run: the figures of the code before a change
are the ones recorded in ``benchmarks/results/field_arms*.json``.

    python -m benchmarks.field_arms [--iterations 100] [--seed 5] [--arms madqrl,...]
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


def main(argv: Sequence[str] | None = None) -> dict:
    from fungus_world.field.runner import FIELD_ARMS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=EXPERIMENT_ITERATIONS)
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("--arms", default=",".join(FIELD_ARMS))
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    arms = [a for a in args.arms.split(",") if a]
    unknown = [a for a in arms if a not in FIELD_ARMS]
    if unknown or args.iterations < 1:
        what = f"unknown arm {unknown[0]!r}" if unknown else "--iterations must be >= 1"
        parser.error(what)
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


if __name__ == "__main__":
    main()
