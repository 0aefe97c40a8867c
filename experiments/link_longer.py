"""Does MADQRL pull ahead of full power if the link runs longer than the paper's 100
iterations? MADQRL and full power (the paper preset with one discount 0.6 and step 0.001
for both robots, ``SHARED_LINK_LEARNING``, the settings its records were made with) on
the default seeds, each run's
per-iteration sums recorded, and MADQRL - full power paired over seeds per window.

``python -m smca_experiments.link_longer OUT [--iterations 160] [--seeds 7]`` writes
``runs.json`` (one entry per run: arm, seed, per-iteration delivered bits, radio energy,
delivery ratio, moves and mean power level, whether its weights stayed finite, CPU
seconds) and ``windows.json`` (the paired windows) to folder OUT, on a two-process pool.
"""

from __future__ import annotations

import argparse
import time
from multiprocessing import Pool
from pathlib import Path
from typing import Any

import numpy as np
from smca_experiments.report import write_json
from smca_experiments.specs import spawn_seeds
from smca_experiments.stats import paired_t

ARMS = ("madqrl", "full-power")


def run(job: tuple[str, int, int]) -> dict[str, Any]:
    """One arm on one seed for ``iterations`` iterations of the paper preset's link."""
    from fungus_world.link import LinkConfig, run_link
    from fungus_world.link.config import SHARED_LINK_LEARNING

    arm, seed, iterations = job
    started = time.process_time()
    config = LinkConfig.preset("paper", {"learning": SHARED_LINK_LEARNING})
    result = run_link(config, arm, seed, iterations)
    finite = all(learner.finite() for learner in result.learners if learner is not None)
    return {
        "arm": arm,
        "seed": seed,
        "bits": result.delivered_bits.sum(1).tolist(),
        "energy": (result.transmit_energy_j + result.motion_energy_j).sum(1).tolist(),
        "delivered": result.delivered.mean(1).tolist(),
        "moves": (result.move != 0).sum(1).tolist(),
        "level": result.power_level.mean(1).tolist(),
        "finite": finite,
        "cpu": time.process_time() - started,
    }


def windows(runs: list[dict[str, Any]], bounds: list[tuple[int, int]]) -> list[dict]:
    """MADQRL - full power on radio energy efficiency (bit/J) per window of iterations
    (1-based, inclusive), paired over seeds: the mean difference, 95% t interval, p."""
    by = {(r["arm"], r["seed"]): r for r in runs}
    seeds = sorted({r["seed"] for r in runs if r["arm"] == "madqrl"})

    def efficiency(run: dict, lo: int, hi: int) -> float:
        return float(np.sum(run["bits"][lo - 1 : hi]) / np.sum(run["energy"][lo - 1 : hi]))

    out = []
    for lo, hi in bounds:
        ours = [efficiency(by["madqrl", s], lo, hi) for s in seeds]
        full = [efficiency(by["full-power", s], lo, hi) for s in seeds]
        test = paired_t(ours, full)
        out.append(
            {
                "iterations": [lo, hi],
                "madqrl": float(np.mean(ours)),
                "full_power": float(np.mean(full)),
                "diff": test.diff,
                "low": test.low,
                "high": test.high,
                "p": test.p,
                "n": test.n,
                "interval": "95% Student-t of the paired difference; two-sided paired t-test",
            }
        )
    return out


def write_windows(out: Path, runs: list[dict[str, Any]], iterations: int) -> None:
    """``windows.json``: windows of 25 iterations and, past 100, iterations 101 to the end."""
    step = 25
    bounds = [(lo, min(lo + step - 1, iterations)) for lo in range(1, iterations + 1, step)]
    if iterations > 101:
        bounds.append((101, iterations))
    write_json(out / "windows.json", windows(runs, bounds))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--iterations", type=int, default=160)
    parser.add_argument("--seeds", type=int, default=7)
    args = parser.parse_args(argv)
    jobs = [(arm, s, args.iterations) for arm in ARMS for s in spawn_seeds(0, args.seeds)]
    with Pool(2) as pool:
        runs = pool.map(run, jobs, chunksize=1)
    args.out.mkdir(parents=True, exist_ok=True)
    write_json(args.out / "runs.json", runs)
    write_windows(args.out, runs, args.iterations)


if __name__ == "__main__":
    main()
