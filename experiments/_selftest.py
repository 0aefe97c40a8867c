"""A tiny experiment that ships with the package so the sweep runner can be tested end to end.

It is a test fixture, not science: worker processes and Ray nodes import smca_experiments by
path, so the runner's own tests need one that lives in the installed package. Its result
is a deterministic numpy computation from the seed, which makes any difference between
executors, worker counts or resumed sweeps visible.

Config keys (all optional): `n` draws (default 64), `scale` of the draws (1.0), `sleep`
seconds before returning (0), `fail` to raise instead of returning (False).
"""

from __future__ import annotations

import os
import time
from collections import Counter
from typing import Any

import numpy as np
from smca_experiments.specs import RunSpec

calls: Counter[str] = Counter()
"""Runs of `run_one` in this process, by spec key."""
batches: list[tuple[str, ...]] = []
"""The spec keys of each `run_seeds` call in this process."""


def run_one(spec: RunSpec) -> dict[str, Any]:
    """Draw from the spec's seed and summarise: the same spec always gives the same dict."""
    calls[spec.key] += 1
    config = spec.config
    if config.get("fail", False):
        raise RuntimeError(f"selftest run told to fail (seed {spec.seed})")
    rng = np.random.default_rng(spec.seed)
    draws = rng.normal(0.0, float(config.get("scale", 1.0)), size=int(config.get("n", 64)))
    time.sleep(float(config.get("sleep", 0.0)))
    return {
        "mean": float(draws.mean()),
        "max": draws.max(),
        "first": draws[:3],
        "pick": int(rng.integers(0, 1_000_000)),
    }


def run_seeds(specs: list[RunSpec]) -> list[dict[str, Any]]:
    """`run_one` for several seeds of one config, as a sweep's batch; a config with
    `short` returns one result too few."""
    batches.append(tuple(spec.key for spec in specs))
    results = [run_one(spec) for spec in specs]
    return results[:-1] if specs[0].config.get("short", False) else results


def thread_limits(spec: RunSpec) -> dict[str, Any]:
    """What a worker's thread caps look like from inside a run (torch imported on purpose)."""
    import torch

    return {
        "torch_threads": torch.get_num_threads(),
        "omp": os.environ.get("OMP_NUM_THREADS"),
        "pid": os.getpid(),
    }
