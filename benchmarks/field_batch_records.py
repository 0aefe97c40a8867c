"""Committed field records recomputed as one seed batch: equal but for their seconds.

A sweep's records are the same whatever ``--seed-batch`` it ran under; this checks it on
the committed ones. It takes the first ``--seeds`` field records of ``--arm`` from a
runs file (``experiments/results/confirm/confirm_runs.jsonl`` or a paper experiment's
``paper_runs.jsonl``), runs their specs as one batch through the experiment's own batch
function (:func:`smca_experiments.confirm.run_seeds` or
:func:`smca_experiments.paper.run_seeds`, hence
:func:`~fungus_world.field.run_field_seeds`), and compares every value of each result
but ``cpu_seconds`` and ``wall_seconds`` with the committed one. It only recomputes
records that are committed (no new seed of any root is run).

    python -m benchmarks.field_batch_records [--runs FILE] [--arm madqrl] [--seeds 3]
                                             [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from collections.abc import Sequence
from pathlib import Path

from benchmarks.output import json_target, write_json

TIMING = ("cpu_seconds", "wall_seconds")
CONFIRM_RUNS = Path("experiments/results/confirm/confirm_runs.jsonl")


def check(runs: Path, arm: str, seeds: int) -> dict:
    import torch
    from smca_experiments.specs import RunSpec

    torch.set_num_threads(1)
    rows = [json.loads(line) for line in runs.read_text().splitlines() if line.strip()]
    rows = [
        r for r in rows if r["config"].get("scenario") == "field" and r["config"].get("arm") == arm
    ][:seeds]
    if not rows:
        raise SystemExit(f"no field records of arm {arm!r} in {runs}")
    specs = [RunSpec(experiment=r["experiment"], config=r["config"], seed=r["seed"]) for r in rows]
    if rows[0]["experiment"] == "paper":
        from smca_experiments.paper import run_seeds
    else:  # a confirmation's records ("paper-field")
        from smca_experiments.confirm import run_seeds
    load_before = list(os.getloadavg())
    cpu, wall = time.process_time(), time.perf_counter()
    results = run_seeds(specs)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    checked = []
    for row, result in zip(rows, results, strict=True):
        committed = {k: v for k, v in row["result"].items() if k not in TIMING}
        now = json.loads(json.dumps({k: v for k, v in result.items() if k not in TIMING}))
        checked.append(
            {
                "seed": row["seed"],
                "equal_but_seconds": committed == now,
                "differing": sorted(k for k in committed if committed[k] != now.get(k)),
                "committed_cpu_s": row["result"]["cpu_seconds"],
                "batch_cpu_s_share": result["cpu_seconds"],
            }
        )
    return {
        "runs": str(runs),
        "arm": arm,
        "iterations": int(rows[0]["config"]["iterations"]),
        "seeds": [r["seed"] for r in rows],
        "batch_cpu_s": cpu,
        "batch_wall_s": wall,
        "load_before": load_before,
        "load_after": list(os.getloadavg()),
        "records": checked,
        "all_equal": all(x["equal_but_seconds"] for x in checked),
    }


def main(argv: Sequence[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=Path, default=CONFIRM_RUNS)
    parser.add_argument("--arm", default="madqrl")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    args.json = json_target(parser, args.json)
    if args.seeds < 1:
        parser.error("--seeds must be >= 1")
    result = check(args.runs, args.arm, args.seeds)
    for record in result["records"]:
        verdict = "equal but seconds" if record["equal_but_seconds"] else "DIFFERENT"
        print(f"seed {record['seed']}: {verdict} {' '.join(record['differing'])}")
    print(f"{len(result['records'])} records, batch {result['batch_cpu_s']:.1f} CPU s")
    write_json(args.json, result)
    return result


if __name__ == "__main__":
    main()
