"""Each fix of the learning mind undone, one at a time, on the default ladder's seeds.

The learning mind of the default ladder (30 seeds, up to 500 cycles, 10 training lives)
is run again with one of its settings put back as it was before the fixes: a choice held
3 cycles instead of 8 (``hold3``), the controller seeing the best resource in view
instead of the BDI layer's desire (``sight``), and the learner exploring in the measured
life (``explore``). Each arm is paired, seed by seed, with the committed default ladder's
learning and deliberative minds (``experiments/results/ladder/ladder_runs.jsonl``), which
ran the same seeds.

    python -m smca_experiments.ladder_ablations [OUT]   # default experiments/results/ladder
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from smca_experiments.ladder import CHECK_RESULT, RUN_FUNCTION, ladder_specs
from smca_experiments.paired import paired_difference
from smca_experiments.report import write_json
from smca_experiments.runner import run_sweep

ARMS: dict[str, dict[str, Any]] = {
    "hold3": {"controller": {"hold": 3}},
    "sight": {"controller": {"view": "sight"}},
    "explore": {"explore_when_measured": True},
}
"""Each arm: the run config that undoes one fix."""


def run_ablations(out: Path, ladder: Path) -> dict[str, Any]:
    """Run (or resume) the arms into ``out`` and pair them with the ladder's records."""
    base = [json.loads(line) for line in (ladder / "ladder_runs.jsonl").read_text().splitlines()]
    meta = base[0]["config"]
    by_mind = {m: {r["seed"]: r["result"] for r in base if r["config"]["mind"] == m} for m in
               ("learning", "deliberative")}  # fmt: skip
    seeds = len(by_mind["learning"])
    specs = [
        spec
        for arm, extra in ARMS.items()
        for spec in ladder_specs(
            ["learning"],
            seeds,
            meta["cycles"],
            0,
            meta["train_episodes"],
            extra={"arm": arm, **extra},
            experiment="ladder_ablation",
        )  # fmt: skip
    ]
    records = run_sweep(
        RUN_FUNCTION,
        specs,
        out / "ablations_runs.jsonl",
        progress=False,
        check_result=CHECK_RESULT,
    )
    arms: dict[str, Any] = {}
    for arm, extra in ARMS.items():
        undone = {r["seed"]: r["result"] for r in records if r["config"]["arm"] == arm}
        order = sorted(undone)
        if set(order) != set(by_mind["learning"]):
            raise ValueError(f"{ladder} holds other seeds than the ablation ran")

        def column(results: dict[int, Any], key: str) -> list[float]:
            return [float(results[s][key]) for s in order]  # noqa: B023

        fixed, delib = by_mind["learning"], by_mind["deliberative"]
        arms[arm] = {
            "config": extra,
            "life_undone_mean": sum(column(undone, "life_expectancy")) / len(order),
            "life_fixed_mean": sum(column(fixed, "life_expectancy")) / len(order),
            "fixed_minus_undone": {
                "life_expectancy": paired_difference(
                    column(fixed, "life_expectancy"), column(undone, "life_expectancy"), "t"
                ).as_dict(),
                "efficiency": paired_difference(
                    column(fixed, "efficiency"), column(undone, "efficiency"), "t"
                ).as_dict(),
            },
            "undone_minus_deliberative": {
                "life_expectancy": paired_difference(
                    column(undone, "life_expectancy"), column(delib, "life_expectancy"), "t"
                ).as_dict(),
            },
        }
    summary = {
        "experiment": "ladder_ablation",
        "mind": "learning",
        "seeds": seeds,
        "cycles": meta["cycles"],
        "train_episodes": meta["train_episodes"],
        "paired_with": str(ladder / "ladder_runs.jsonl"),
        "intervals": "paired over seeds: 95% Student-t interval and two-sided paired t-test",
        "arms": arms,
    }
    write_json(out / "ablations.json", summary)
    return summary


if __name__ == "__main__":
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("experiments/results/ladder")
    result = run_ablations(folder, Path("experiments/results/ladder"))
    from smca_experiments.formatting import estimate, p_value

    for name, arm in result["arms"].items():
        life = arm["fixed_minus_undone"]["life_expectancy"]
        shown = estimate(life, key="diff", sign=True)
        print(f"{name}: fixed - undone life {shown}, p {p_value(life['p'])}")
