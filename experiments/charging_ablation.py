"""The charging rule's ablation: the ladder's upper minds with bypassed layers charged
(the default) and with only consulted layers charged, paired on the ladder's seeds.

A mind whose higher layer selects an agent below a layer it skips (metacognition's K-lines
hand control straight to a BDI agent, past metacontrol and learning) pays for the skipped
layers under the default rule (``Mind.charge_bypassed_layers``) and not under the other.
The consulted-only arm runs here; the default arm is the committed ladder's records
(``experiments/results/ladder/ladder_runs.jsonl``), the same seeds and settings. Paired
over the seeds: each mind under the default rule minus the same mind under the other, and
each mind minus the one below under each rule.

    python -m smca_experiments.charging_ablation [OUT]   # default experiments/results/ladder
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from smca_experiments.ladder import RUN_FUNCTION, by_mind_and_seed, ladder_specs
from smca_experiments.paired import DESCRIPTIONS, paired_difference
from smca_experiments.records import load_records
from smca_experiments.report import write_json
from smca_experiments.runner import run_sweep

MINDS: tuple[str, ...] = ("deliberative", "learning", "metacontrol", "metacognition")
"""The deliberative mind has nothing above it to bypass it: it is the floor both rules share."""
METRICS: tuple[str, ...] = ("life_expectancy", "efficiency", "decision_cost")


def run_charging_ablation(out: Path, ladder: Path) -> dict[str, Any]:
    """Run (or resume) the consulted-only arm into ``out`` and pair it with the ladder."""
    base = list(load_records(ladder / "ladder_runs.jsonl").values())
    charged = by_mind_and_seed([r for r in base if r["config"]["charge_bypassed_layers"]])
    meta = base[0]["config"]
    seeds = len(charged["learning"])
    specs = ladder_specs(
        list(MINDS[1:]),
        seeds,
        meta["cycles"],
        0,
        meta["train_episodes"],
        experiment="ladder_charging",
        charge_bypassed_layers=False,
    )
    records = run_sweep(RUN_FUNCTION, specs, out / "charging_runs.jsonl", progress=False)
    consulted = by_mind_and_seed(records)
    consulted["deliberative"] = charged["deliberative"]
    order = sorted(charged["learning"])
    if sorted(consulted["learning"]) != order:
        raise ValueError(f"{ladder} holds other seeds than the ablation ran")

    def column(by_mind: dict, mind: str, metric: str) -> list[float]:
        return [float(by_mind[mind][s][metric]) for s in order]

    rule_effect = {
        mind: {
            metric: paired_difference(
                column(charged, mind, metric), column(consulted, mind, metric)
            ).as_dict()
            for metric in METRICS
        }
        for mind in MINDS[1:]
    }
    ladders = {
        rule: {
            f"{upper} - {lower}": {
                metric: paired_difference(
                    column(by_mind, upper, metric), column(by_mind, lower, metric)
                ).as_dict()
                for metric in METRICS
            }
            for lower, upper in zip(MINDS[:-1], MINDS[1:], strict=True)
        }
        for rule, by_mind in (("bypassed charged", charged), ("consulted only", consulted))
    }
    means = {
        rule: {
            mind: {metric: sum(column(by_mind, mind, metric)) / seeds for metric in METRICS}
            for mind in MINDS
        }
        for rule, by_mind in (("bypassed charged", charged), ("consulted only", consulted))
    }
    summary = {
        "experiment": "ladder_charging",
        "seeds": seeds,
        "root_seed": 0,
        "cycles": meta["cycles"],
        "train_episodes": meta["train_episodes"],
        "paired_with": "ladder_runs.jsonl (the default rule, bypassed layers charged)",
        "method": DESCRIPTIONS["t"],
        "means": means,
        "default_minus_consulted_only": rule_effect,
        "each_mind_minus_the_one_below": ladders,
    }
    write_json(out / "charging.json", summary)
    return summary


def _row(test: dict[str, Any], digits: int) -> str:
    if test["method"] == "deterministic":
        return f"{test['diff']:+.{digits}f} on every seed"
    return (
        f"{test['diff']:+.{digits}f} [{test['low']:+.{digits}f}, {test['high']:+.{digits}f}], "
        f"p = {test['p']:.2g}"
    )


if __name__ == "__main__":
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("experiments/results/ladder")
    result = run_charging_ablation(folder, Path("experiments/results/ladder"))
    for mind, metrics in result["default_minus_consulted_only"].items():
        cells = ", ".join(f"{m} {_row(t, 3)}" for m, t in metrics.items())
        print(f"{mind}, default rule - consulted only: {cells}")
    for rule, pairs in result["each_mind_minus_the_one_below"].items():
        for pair, metrics in pairs.items():
            print(f"{rule}: {pair}: life {_row(metrics['life_expectancy'], 1)}")
