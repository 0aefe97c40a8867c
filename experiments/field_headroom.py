"""What a policy could win in the field, before any learner: full power against the oracle.

The oracle (:mod:`fungus_world.field.oracle`) and three of its variants, to see what each
part of the headroom is worth: ``power`` (no repositioning), ``mean`` (power levels from
the mean channel only, no foresight of this slot's fading: what a learner could come to
know) and ``mean-power`` (both). Each runs the experiment's field (``PAPER_FIELD`` of the
paper preset, with any changes given) on development seeds; the records hold per
iteration the sums the ratios are made of, and the summary the paired headroom over
every iteration (cumulative) and over the last quarter.

    python -m smca_experiments.field_headroom OUT [--root 2] [--seeds 5] [--iterations 20]
        [--set KEY=VALUE ...]  (field table entries as TOML values, e.g. radio.rician_k_db=10)
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
import tomllib
from smca_experiments.report import atomic_write_text, write_json
from smca_experiments.specs import spawn_seeds
from smca_experiments.stats import paired_t

VARIANTS: dict[str, dict[str, Any]] = {
    "full-power": {},
    "oracle": {},
    "oracle-power": {"repositions": False},
    "oracle-lowest": {"rule": "lowest"},
    "fixed-25": {"level": 25},
    "fixed-8": {"level": 8},
}
"""Arm name -> the oracle settings it runs with (full power has none); ``fixed-y``: full
power's minds, every transmission at level y (no learner: what one fixed power buys)."""


def field_config(changes: dict[str, Any]):
    """The paper experiment's field with ``changes`` laid over it."""
    from smca_experiments.paper_config import PaperExperiment

    return PaperExperiment(scenario="field", field=changes).scenario_config()


def run_variant(config, variant: str, seed: int, iterations: int) -> dict[str, Any]:
    from fungus_world.field import run_field

    oracle = dict(VARIANTS[variant])
    level = oracle.pop("level", None)
    arm = "oracle" if variant.startswith("oracle") else "full-power"
    if level is not None:
        config = config.updated(default_power_level=level)
    if oracle:
        config = config.model_validate({**config.model_dump(), "oracle": oracle})
    started = time.process_time()
    result = run_field(config, arm, seed=seed, iterations=iterations)
    its = result.iterations
    return {
        "variant": variant,
        "seed": seed,
        "delivered_bits": [m.delivered_bits for m in its],
        "radio_energy_j": [m.radio_energy_j for m in its],
        "transmit_energy_j": [m.transmit_energy_j for m in its],
        "move_energy_j": [m.move_energy_j for m in its],
        "attempts": [m.transmissions_attempted for m in its],
        "successes": [m.transmissions_succeeded for m in its],
        "repositions": [m.repositions for m in its],
        "cpu_seconds": time.process_time() - started,
    }


def summarise(records: list[dict[str, Any]], iterations: int) -> dict[str, Any]:
    """Per variant: radio bit/J per seed (cumulative and last quarter) and the paired
    difference to full power (two-sided paired t, 95% t interval)."""
    start = iterations - max(1, iterations // 4)
    spans = {"cumulative": (0, iterations), "last_quarter": (start, iterations)}

    def ee(r: dict[str, Any], a: int, b: int) -> float:
        return float(np.sum(r["delivered_bits"][a:b]) / np.sum(r["radio_energy_j"][a:b]))

    by = {
        v: sorted((r for r in records if r["variant"] == v), key=lambda r: r["seed"])
        for v in VARIANTS
    }
    out: dict[str, Any] = {"n": len(by["full-power"]), "test": "paired t, two-sided, 95% t"}
    for variant, runs in by.items():
        row: dict[str, Any] = {}
        for span, (a, b) in spans.items():
            values = [ee(r, a, b) for r in runs]
            row[span] = {"mean": float(np.mean(values)), "per_seed": values}
            if variant != "full-power":
                full = [ee(r, a, b) for r in by["full-power"]]
                t = paired_t(values, full)
                row[span]["minus_full_power"] = {
                    "diff": t.diff,
                    "low": t.low,
                    "high": t.high,
                    "p": t.p,
                    "n": t.n,
                    "percent": 100.0 * t.diff / float(np.mean(full)),
                }
        row["repositions_per_iteration"] = float(np.mean([np.mean(r["repositions"]) for r in runs]))
        row["cpu_seconds"] = float(sum(r["cpu_seconds"] for r in runs))
        out[variant] = row
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--root", type=int, default=2, help="development root (2-99)")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--iterations", type=int, default=20)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args(argv)
    if args.root == 20261223:
        parser.error("root 20261223 is kept for confirmation")
    changes: dict[str, Any] = {}
    for item in args.set:
        key, _, value = item.partition("=")
        node = changes
        *path, last = key.split(".")
        for part in path:
            node = node.setdefault(part, {})
        node[last] = tomllib.loads(f"v = {value}")["v"]
    config = field_config(changes)
    args.out.mkdir(parents=True, exist_ok=True)
    records = []
    lines = []
    for seed in spawn_seeds(args.root, args.seeds):
        for variant in VARIANTS:
            record = run_variant(config, variant, seed, args.iterations)
            records.append(record)
            lines.append(json.dumps(record))
    atomic_write_text(args.out / "headroom_runs.jsonl", "\n".join(lines) + "\n")
    summary = {
        "root": args.root,
        "seeds": args.seeds,
        "iterations": args.iterations,
        "changes": changes,
        "variants": VARIANTS,
        "summary": summarise(records, args.iterations),
    }
    write_json(args.out / "headroom_summary.json", summary)
    for variant in VARIANTS:
        row = summary["summary"][variant]
        diff = row["last_quarter"].get("minus_full_power")
        extra = f", {diff['percent']:+.1f}% (p = {diff['p']:.3g})" if diff else ""
        print(f"{variant:18s} last quarter {row['last_quarter']['mean'] / 1e6:.3f} Mbit/J{extra}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
