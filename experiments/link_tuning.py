"""The same tuning budget for every learner arm of the link: MADQRL, the compact table and
the table over mu each get :data:`TRIES` configurations, run on the same development seeds
(``spawn_seeds(ROOT, n)``, root 2: never the default run's root 0 nor the confirmation
root), with full power and the oracle on the same seeds for reference. The endpoint that
chooses is the paper's headline, radio bit/J, over the last :data:`WINDOW` iterations of
short runs (mean over the seeds); the best configuration of each arm is kept.

``python -m smca_experiments.link_tuning OUT [--seeds 3] [--iterations 30]`` runs (or
resumes) the sweep into ``OUT/tuning_runs.jsonl`` and writes ``OUT/tuning.json``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np
from smca_experiments.paper import RUN_FUNCTION
from smca_experiments.paper_summary import metric_value
from smca_experiments.report import write_json
from smca_experiments.runner import run_sweep
from smca_experiments.specs import make_specs, spawn_seeds

from fungus_world.link import LinkConfig

ROOT = 2
WINDOW = 10
ENDPOINT = "radio_energy_efficiency"


def _table(kind: str, **shared: Any) -> dict[str, Any]:
    return {kind: shared}


MADQRL_TRIES: dict[str, dict[str, Any]] = {
    "m1 preset": {},
    "m2 B discount 0.95": {"madqrl": {"receiver": {"gamma": 0.95}}},
    "m3 B step 0.003": {"madqrl": {"receiver": {"step": 0.003}}},
    "m4 A step 0.001, B units 10 dB": {
        "madqrl": {"transmitter": {"step": 0.001}, "receiver": {"reward_scale": 10.0}}
    },
}
"""MADQRL's tries, each a ``learning`` table over the paper preset (E unbounded)."""


def table_tries(kind: str) -> dict[str, dict[str, Any]]:
    """A table's tries: the IIT-Lab defaults, then the per-robot discounts MADQRL uses
    (A 0: its power changes only its own slot; B long: a move pays later) at three steps."""
    roles = {"transmitter": {"gamma": 0.0}, "receiver": {"gamma": 0.9}}
    return {
        "t1 IIT-Lab alpha 0.5, gamma 0.5": {},
        "t2 A gamma 0, B gamma 0.9, alpha 0.5": _table(kind, **roles),
        "t3 A gamma 0, B gamma 0.9, alpha 0.2": _table(kind, alpha=0.2, **roles),
        "t4 A gamma 0, B gamma 0.95, alpha 0.1": _table(
            kind, alpha=0.1, transmitter={"gamma": 0.0}, receiver={"gamma": 0.95}
        ),
    }


TRIES: dict[str, dict[str, dict[str, Any]]] = {
    "madqrl": MADQRL_TRIES,
    "qlearning-compact": table_tries("qlearning_compact"),
    "qlearning": table_tries("qlearning"),
}
REFERENCES = ("full-power", "oracle")


def tuning_specs(seeds: list[int], iterations: int) -> list:
    configs = []
    for arm, tries in TRIES.items():
        for name, table in tries.items():
            settings = LinkConfig.preset("paper", {"learning": table} if table else {})
            configs.append(
                {
                    "scenario": "link",
                    "arm": arm,
                    "try": name,
                    "iterations": iterations,
                    "settings": settings.model_dump(mode="json"),
                }
            )
    base = LinkConfig.preset("paper").model_dump(mode="json")
    for arm in REFERENCES:
        configs.append(
            {
                "scenario": "link",
                "arm": arm,
                "try": "reference",
                "iterations": iterations,
                "settings": base,
            }
        )
    return make_specs("link-tuning", configs, seeds)


def summarise(records: list[dict], iterations: int) -> dict[str, Any]:
    """Per arm and try: the endpoint per seed and its mean, the pick of each arm."""
    start = max(0, iterations - WINDOW)
    rows: dict[str, dict[str, Any]] = {}
    for record in records:
        config, seed = record["config"], record["seed"]
        value = metric_value(record["result"]["per_iteration"], ENDPOINT, start, iterations)
        row = rows.setdefault(config["arm"], {}).setdefault(config["try"], {"per_seed": {}})
        row["per_seed"][str(seed)] = value
    for tries in rows.values():
        for row in tries.values():
            row["mean"] = float(np.mean(list(row["per_seed"].values())))
    chosen = {arm: max(TRIES[arm], key=lambda name: rows[arm][name]["mean"]) for arm in TRIES}
    return {
        "endpoint": f"{ENDPOINT} over iterations {start + 1}-{iterations}, mean over seeds",
        "tries_per_learner_arm": {arm: len(t) for arm, t in TRIES.items()},
        "tables": {arm: {n: t for n, t in TRIES[arm].items()} for arm in TRIES},
        "results": rows,
        "chosen": chosen,
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--iterations", type=int, default=30)
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args(argv)
    seeds = spawn_seeds(ROOT, args.seeds)
    args.out.mkdir(parents=True, exist_ok=True)
    records = run_sweep(
        RUN_FUNCTION,
        tuning_specs(seeds, args.iterations),
        args.out / "tuning_runs.jsonl",
        workers=args.workers,
        progress=False,
    )
    summary = summarise(records, args.iterations)
    summary["seeds"] = {"root": ROOT, "n": args.seeds, "seeds": seeds}
    summary["iterations"] = args.iterations
    summary["cpu_seconds"] = float(sum(r["result"]["cpu_seconds"] for r in records))
    write_json(args.out / "tuning.json", summary)


if __name__ == "__main__":
    main()
