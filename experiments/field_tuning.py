"""The same tuning budget for every learner arm of the field: MADQRL, the compact table and
the table over mu each get four configurations (:data:`TRIES`, the link's tries, in the
field's settings), run on the same development seeds (``spawn_seeds(ROOT, n)``, root 2:
never the default run's root 0 nor the confirmation root), with full power and the oracle
on the same seeds for reference. The endpoint that chooses is the paper's headline, radio
bit/J, over the last :data:`WINDOW` iterations of short runs (mean over the seeds); the
best configuration of each arm is kept.

Every try changes only learner settings over the paper preset's field of the experiment
(``PAPER_FIELD``): the utilities (D_S, D_U' by formula) and the epsilon schedules are the
same for every arm.

``python -m smca_experiments.field_tuning OUT [--seeds 3] [--iterations 30]`` runs (or
resumes) the sweep into ``OUT/tuning_runs.jsonl`` and writes ``OUT/tuning.json``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np
from smca_experiments.paper import RUN_FUNCTION
from smca_experiments.paper_config import PaperExperiment
from smca_experiments.paper_summary import metric_value
from smca_experiments.report import write_json
from smca_experiments.runner import run_sweep
from smca_experiments.specs import make_specs, spawn_seeds

ROOT = 2
WINDOW = 10
ENDPOINT = "radio_energy_efficiency"

MADQRL_TRIES: dict[str, dict[str, Any]] = {
    "m1 preset": {},
    "m2 B units 60 dB": {"learning": {"madqrl": {"receiver": {"reward_scale": 60.0}}}},
    "m3 B units 60 dB, B step 0.0003": {
        "learning": {"madqrl": {"receiver": {"reward_scale": 60.0, "step": 3e-4}}}
    },
    "m4 B units 60 dB, A step 0.01": {
        "learning": {"madqrl": {"receiver": {"reward_scale": 60.0}, "transmitter": {"step": 0.01}}}
    },
}
"""MADQRL's tries, each a table of ``minds`` over the field's paper preset: the preset
(the link's per-robot discount, step and reward unit, with B's step 0.001), then B's
utility in units of 60 dB (the field's SINR spread at full power is about three times the
link's: 10-90% from -17 to +18 dB, floor -30, up to 45; at the link's 20 dB one receiver's
weights diverged in two of the first three runs with one fade a slot), alone, with a
smaller step for B, or with a larger step for A (whose discount 0 regresses a bounded
reward without bootstrapping; at 0.003 its mean level was still falling at iteration 100
of the first pilots). The committed records (pilot t02) were made with the settings
model before the shared one; their tries are these."""


def table_tries(kind: str) -> dict[str, dict[str, Any]]:
    """A table's tries: the IIT-Lab settings, then the per-robot discounts MADQRL uses
    (A 0: its power changes only its own slot; B long: a move pays later) at three steps.
    Each names its values (the field's defaults are the picks of these tries)."""
    key = kind.replace("-", "_")

    def roles(alpha: float, power_gamma: float, mobility_gamma: float) -> dict[str, Any]:
        table = {
            "alpha": alpha,
            "transmitter": {"gamma": power_gamma, "step": None},
            "receiver": {"gamma": mobility_gamma, "step": None},
        }
        return {"learning": {key: table}}

    return {
        "t1 IIT-Lab alpha 0.5, gamma 0.5": roles(0.5, 0.5, 0.5),
        "t2 A gamma 0, B gamma 0.9, alpha 0.5": roles(0.5, 0.0, 0.9),
        "t3 A gamma 0, B gamma 0.9, alpha 0.2": roles(0.2, 0.0, 0.9),
        "t4 A gamma 0, B gamma 0.95, alpha 0.1": roles(0.1, 0.0, 0.95),
    }


TRIES: dict[str, dict[str, dict[str, Any]]] = {
    "madqrl": MADQRL_TRIES,
    "qlearning-compact": table_tries("qlearning-compact"),
    "qlearning": table_tries("qlearning"),
}
REFERENCES = ("full-power", "oracle")


def _settings(minds: dict[str, Any]) -> dict[str, Any]:
    experiment = PaperExperiment(scenario="field", field={"minds": minds} if minds else {})
    return experiment.scenario_config().model_dump(mode="json")


def tuning_specs(seeds: list[int], iterations: int) -> list:
    configs = []
    for arm, tries in TRIES.items():
        for name, minds in tries.items():
            configs.append(
                {
                    "scenario": "field",
                    "arm": arm,
                    "try": name,
                    "iterations": iterations,
                    "settings": _settings(minds),
                }
            )
    for arm in REFERENCES:
        configs.append(
            {
                "scenario": "field",
                "arm": arm,
                "try": "reference",
                "iterations": iterations,
                "settings": _settings({}),
            }
        )
    return make_specs("field-tuning", configs, seeds)


def summarise(records: list[dict], iterations: int) -> dict[str, Any]:
    """Per arm and try: the endpoint per seed and its mean, the pick of each arm."""
    start = max(0, iterations - WINDOW)
    rows: dict[str, dict[str, Any]] = {}
    for record in records:
        config, seed = record["config"], record["seed"]
        value = metric_value(record["result"]["per_iteration"], ENDPOINT, start, iterations)
        row = rows.setdefault(config["arm"], {}).setdefault(config["try"], {"per_seed": {}})
        row["per_seed"][str(seed)] = value
        row.setdefault("cpu_seconds", 0.0)
        row["cpu_seconds"] += float(record["result"]["cpu_seconds"])
        row["diverged"] = row.get("diverged", 0) + int(bool(record["result"]["diverged"]))
    for tries in rows.values():
        for row in tries.values():
            row["mean"] = float(np.mean(list(row["per_seed"].values())))
    chosen = {
        arm: max(TRIES[arm], key=lambda name: rows[arm][name]["mean"])
        for arm in TRIES
        if arm in rows and all(name in rows[arm] for name in TRIES[arm])
    }
    return {
        "endpoint": f"{ENDPOINT} over iterations {start + 1}-{iterations}, mean over seeds",
        "tries_per_learner_arm": {arm: len(t) for arm, t in TRIES.items()},
        "tables": TRIES,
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
    for arm, name in summary["chosen"].items():
        print(f"{arm}: {name} ({summary['results'][arm][name]['mean'] / 1e6:.3f} Mbit/J)")


if __name__ == "__main__":
    main()
