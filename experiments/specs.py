"""What one run is: an experiment name, a JSON config and a seed, with a stable key.

The key is what makes a sweep resumable: a finished run is recognised by it, whatever
order the runs were listed or finished in, and whichever machine ran them.
"""

from __future__ import annotations

import hashlib
import json
import operator
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

SEED_BATCH = 10
"""Seeds of one config that a sweep runs as one batch by default (``--seed-batch``).
Chosen for the classic world's sweeps (``ladder``, ``ladder-map``) from the CPU per
world-run of the ladder map's runs at 1, 5, 10, 20 and 30 seeds a batch
(``python -m benchmarks.seed_batch --parts sizes``; benchmarks/results/seed_batch.json,
``seed_batch_sizes``): 10, 20 and 30 cost 0.83, 0.79 and 0.84 of one seed at a time
(medians of 3 rounds, within each other's spread), 5 costs as much as 1. 10 is the
smallest on that level; it leaves the ladder's 6 minds x 30 seeds 18 tasks for the
workers to share (30 would leave 6) and an interrupted batch loses at most 10 runs. For
the link's paper sweep and the confirmation runs, from ``--parts link-sizes``
(``link_batch_sizes``; EXPERIMENTS.md, "The link's seed batch size"): MADQRL's cost per
seed-slot is lowest at 10-15 seeds, and 20 seeds still make 2 batches for 2 workers."""


def canonical_json(value: Any) -> str:
    """One spelling per value: sorted keys, no spaces, strict JSON (no NaN)."""
    return json.dumps(
        value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False
    )


@dataclass(frozen=True, eq=False)
class RunSpec:
    """One (config, seed) of an experiment; the run seeds all its randomness from `seed`.

    `config` is stored as its JSON round trip, so a run sees exactly what a resumed sweep
    reads back from disk (tuples become lists) and later edits of the caller's dict do not
    leak in. Treat it as read-only.
    """

    experiment: str
    config: dict[str, Any]
    seed: int
    key: str = field(init=False)

    def __post_init__(self) -> None:
        if not isinstance(self.experiment, str) or not self.experiment:
            raise ValueError(f"experiment must be a non-empty string, got {self.experiment!r}")
        if not isinstance(self.config, Mapping):
            raise TypeError(f"config must be a mapping, got {type(self.config).__name__}")
        if isinstance(self.seed, bool):
            raise TypeError("seed must be an int, got a bool")
        seed = operator.index(self.seed)
        if seed < 0:
            raise ValueError(f"seed must be non-negative, got {seed}")
        try:
            config_json = canonical_json(dict(self.config))
        except (TypeError, ValueError) as error:
            raise TypeError(f"config must hold only JSON values: {error}") from error
        identity = canonical_json(
            {"experiment": self.experiment, "config": json.loads(config_json), "seed": seed}
        )
        object.__setattr__(self, "config", json.loads(config_json))
        object.__setattr__(self, "seed", seed)
        object.__setattr__(self, "key", hashlib.sha1(identity.encode("utf-8")).hexdigest())

    def __eq__(self, other: object) -> bool:
        return isinstance(other, RunSpec) and other.key == self.key

    def __hash__(self) -> int:
        return hash(self.key)


def spawn_seeds(root_seed: int, n: int) -> list[int]:
    """`n` distinct seeds split from one root, the same list for the same root.

    Child `i` comes from `SeedSequence(root_seed).spawn(...)[i]`, so asking for more seeds
    keeps the first ones: `spawn_seeds(r, 10)[:5] == spawn_seeds(r, 5)`. Seeds are 32-bit so
    every library accepts them; the rare repeat is skipped to keep runs distinct.
    """
    if n < 0:
        raise ValueError(f"n must be non-negative, got {n}")
    root = np.random.SeedSequence(root_seed)
    seeds: list[int] = []
    seen: set[int] = set()
    while len(seeds) < n:
        for child in root.spawn(n - len(seeds)):
            seed = int(child.generate_state(1, dtype=np.uint32)[0])
            if seed not in seen:
                seen.add(seed)
                seeds.append(seed)
    return seeds


def make_specs(
    experiment: str, configs: Iterable[Mapping[str, Any]], seeds: Sequence[int]
) -> list[RunSpec]:
    """Every config with every seed, config-major: all seeds of the first config come first."""
    specs = [RunSpec(experiment, dict(config), seed) for config in configs for seed in seeds]
    check_unique(specs)
    return specs


def check_unique(specs: Sequence[RunSpec]) -> None:
    """Two equal specs would share one result line; say which one repeats."""
    seen: set[str] = set()
    for spec in specs:
        if spec.key in seen:
            raise ValueError(
                f"run listed twice: experiment={spec.experiment!r} "
                f"config={spec.config!r} seed={spec.seed}"
            )
        seen.add(spec.key)
