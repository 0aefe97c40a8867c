"""From the runs' records to ``paper_summary.json``: intervals, paired tests, verdicts.

At a reported iteration k a metric is *cumulative* (over iterations 1..k) or *windowed*
(over the iterations since the previous reported one); both are ratios of sums over the
slots they cover. Per arm: the mean over seeds with a 95% interval, Student-t for
bit/J and bytes, percentile bootstrap over seeds for proportions (so it stays in
[0, 1]). Between arms: for every ordered pair (a, b), the paired t-test over seeds of
a - b (every arm runs the same seeds on the same channels).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from smca_experiments.paper_config import PaperExperiment
from smca_experiments.stats import bootstrap_mean_interval, mean_ci, paired_t


@dataclass(frozen=True)
class Metric:
    key: str
    label: str
    unit: str
    better: str  # "higher" or "lower"
    proportion: bool = False

    @property
    def interval(self) -> str:
        if self.proportion:
            return "95% percentile bootstrap over seeds (10,000 resamples)"
        return "95% Student-t over seeds"


METRICS: tuple[Metric, ...] = (
    Metric("radio_energy_efficiency", "radio energy efficiency", "bit/J", "higher"),
    Metric("energy_efficiency", "whole-robot energy efficiency", "bit/J", "higher"),
    Metric("delivery_ratio", "delivery ratio", "delivered / created", "higher", True),
    Metric("success_rate", "success per attempt", "delivered / attempted", "higher", True),
    Metric("transmit_energy_j", "transmit energy", "J per iteration", "lower"),
    Metric("move_energy_j", "link-move energy", "J per iteration", "lower"),
    Metric("robot_energy_j", "whole-robot energy", "J per iteration", "lower"),
    Metric("memory_bytes", "learner memory", "bytes", "lower"),
)
METRIC = {m.key: m for m in METRICS}

PAPER_CLAIMS: dict[str, dict[str, Any]] = {
    "energy": {
        "metric": "radio_energy_efficiency",
        "label": "energy efficiency",
        "values": {25: 40.03, 50: 41.25, 100: 42.3},
        "average": 41.192,
        "conclusion": 49.192,
    },
    "memory": {
        "metric": "memory_bytes",
        "label": "memory efficiency",
        "values": {25: 55.88, 50: 52.5, 75: 55.93, 100: 59.21},
        "average": 55.88,
    },
    "learning": {
        "metric": "delivery_ratio",
        "label": "learning efficiency (successful transmissions)",
        "values": {25: 15.01, 50: 11.54, 75: 30.77, 100: 35.42},
        "average": 23.18,
    },
}
"""The paper's claimed improvements of MADQRL-SMCA over Q-Learning-SMCA (%), section III.
Its conclusion gives 49.192% for energy, where section III gives an average of 41.192%."""

LABELS = {
    "madqrl": "MADQRL-SMCA",
    "qlearning": "Q-Learning-SMCA (table over mu: the paper's 'MDP has many variables')",
    "qlearning-compact": "Q-learning, compact table (the headline baseline)",
    "full-power": "full power, no learner",
    "random": "random",
    "oracle": "oracle (true channel; not a learner)",
}


def _ratio(num: float, den: float) -> float:
    return num / den if den > 0 else 0.0


def metric_value(per: dict[str, list], key: str, start: int, stop: int) -> float:
    """A metric over iterations ``start`` to ``stop`` (0-based slice) of one run."""

    def total(name: str) -> float:
        return float(np.sum(per[name][start:stop]))

    if key == "radio_energy_efficiency":
        return _ratio(total("delivered_bits"), total("radio_energy_j"))
    if key == "energy_efficiency":
        return _ratio(total("delivered_bits"), total("robot_energy_j"))
    if key == "delivery_ratio":
        return _ratio(total("messages_delivered"), total("messages_created"))
    if key == "success_rate":
        done = total("successes") if "successes" in per else total("messages_delivered")
        return _ratio(done, total("attempts"))
    if key in ("transmit_energy_j", "move_energy_j", "robot_energy_j"):
        if key not in per:  # records made before the energies were kept apart
            return math.nan
        return total(key) / max(stop - start, 1)
    if key == "memory_bytes":
        return float(per["memory_bytes"][stop - 1])
    raise KeyError(key)


def interval(metric: Metric, values: Sequence[float]) -> dict[str, Any]:
    """Mean, 95% interval and n of one arm's per-seed values."""
    got = bootstrap_mean_interval(values) if metric.proportion else mean_ci(values)
    return {
        "mean": got.mean,
        "low": got.low,
        "high": got.high,
        "n": got.n,
        "interval": "bootstrap" if metric.proportion else "t",
    }


def _paired(a: Sequence[float], b: Sequence[float]) -> dict[str, float]:
    test = paired_t(a, b)
    return {
        "diff": test.diff,
        "low": test.low,
        "high": test.high,
        "p": test.p,
        "n": test.n,
        "sd": test.sd,
        "d_z": test.d_z,
        "method": test.method,
    }


def per_seed(records: Sequence[dict], arms: Sequence[str]) -> dict[str, list[dict]]:
    """arm -> run results in one seed order (the seeds every arm shares)."""
    by_arm: dict[str, dict[int, dict]] = {arm: {} for arm in arms}
    for record in records:
        by_arm[record["config"]["arm"]][record["seed"]] = record["result"]
    seeds = sorted(set.intersection(*(set(v) for v in by_arm.values())))
    return {arm: [by_arm[arm][s] for s in seeds] for arm in arms}


def curve_windows(last: int, windows: int = 10) -> list[tuple[int, int]]:
    """(start, stop) iteration ranges of a learning curve: ``windows`` equal windows."""
    size = max(1, math.ceil(last / windows))
    return [(start, min(start + size, last)) for start in range(0, last, size)]


def summarise_paper(records: Sequence[dict], experiment: PaperExperiment) -> dict[str, Any]:
    """The summary of a finished sweep (see the module docstring)."""
    arms = list(experiment.arms)
    runs = per_seed(records, arms)
    report = experiment.iterations
    starts = [0, *report[:-1]]
    n = len(runs[arms[0]])
    stats: dict = {arm: {} for arm in arms}
    window: dict = {arm: {} for arm in arms}
    values: dict = {arm: {} for arm in arms}
    window_values: dict = {arm: {} for arm in arms}
    for arm in arms:
        for metric in METRICS:
            stats[arm][metric.key], window[arm][metric.key] = {}, {}
            values[arm][metric.key], window_values[arm][metric.key] = {}, {}
            for start, k in zip(starts, report, strict=True):
                cum = [metric_value(r["per_iteration"], metric.key, 0, k) for r in runs[arm]]
                win = [metric_value(r["per_iteration"], metric.key, start, k) for r in runs[arm]]
                values[arm][metric.key][str(k)] = cum
                window_values[arm][metric.key][str(k)] = win
                stats[arm][metric.key][str(k)] = interval(metric, cum)
                window[arm][metric.key][str(k)] = interval(metric, win)
    paired: dict = {}
    paired_window: dict = {}
    for a in arms:
        paired[a], paired_window[a] = {}, {}
        for b in arms:
            if a == b:
                continue
            paired[a][b], paired_window[a][b] = {}, {}
            for metric in METRICS:
                paired[a][b][metric.key] = {
                    str(k): _paired(values[a][metric.key][str(k)], values[b][metric.key][str(k)])
                    for k in report
                }
                paired_window[a][b][metric.key] = {
                    str(k): _paired(
                        window_values[a][metric.key][str(k)],
                        window_values[b][metric.key][str(k)],
                    )
                    for k in report
                }
    curves = _curves(runs, arms, report[-1])
    summary: dict[str, Any] = {
        "scenario": experiment.scenario,
        "preset": experiment.preset,
        "arms": arms,
        "labels": {arm: LABELS[arm] for arm in arms},
        "n": n,
        "seeds": sorted({r["seed"] for r in records}),
        "iterations": report,
        "metrics": {
            m.key: {"label": m.label, "unit": m.unit, "better": m.better, "interval": m.interval}
            for m in METRICS
        },
        "stats": stats,
        "window_stats": window,
        "values": values,
        "paired": paired,
        "paired_window": paired_window,
        "paired_test": "paired Student t-test over seeds, two-sided; 95% t interval of the "
        "mean difference (one method for both; a difference the same on every seed is "
        "'deterministic', no t-test); p_holm and q_bh within the test's family",
        "curves": curves,
        "memory_breakdown": _memory(runs, arms),
        "decisions": _decisions(runs, arms, report, _schedules(records)),
        "diverged": {arm: sum(bool(r["diverged"]) for r in runs[arm]) for arm in arms},
        "paper_claims": {
            name: {**claim, "values": {str(k): v for k, v in claim["values"].items()}}
            for name, claim in PAPER_CLAIMS.items()
        },
    }
    from smca_experiments.paper_families import add_corrections

    claim_metrics = [claim["metric"] for claim in PAPER_CLAIMS.values()]
    summary["families"] = add_corrections(summary, claim_metrics)
    if "madqrl" in arms and "qlearning" in arms:
        summary["claims"] = verdicts(summary)
    if "oracle" in arms and "full-power" in arms:
        summary["headroom"] = headroom(summary)
    if "qlearning" in arms and "random" in arms:
        summary["mu_table_vs_random"] = against_random(summary)
    memory = memory_vs_capacity(runs, arms, report)
    if memory:
        summary["memory_vs_capacity"] = memory
    if "interferer_level" in runs[arms[0]][0]:
        summary["interferer_level"] = {
            arm: float(np.mean([np.mean(r["interferer_level"]) for r in runs[arm]])) for arm in arms
        }
    return summary


def _curves(runs: dict[str, list[dict]], arms: Sequence[str], last: int) -> dict[str, Any]:
    """Per-window learning curves: mean and interval of each metric per window."""
    windows = curve_windows(last)
    out: dict[str, Any] = {"windows": [[s + 1, e] for s, e in windows]}
    for arm in arms:
        out[arm] = {}
        for metric in METRICS:
            out[arm][metric.key] = [
                interval(
                    metric, [metric_value(r["per_iteration"], metric.key, s, e) for r in runs[arm]]
                )
                for s, e in windows
            ]
    return out


def _memory(runs: dict[str, list[dict]], arms: Sequence[str]) -> dict[str, Any]:
    """Per arm: mean bytes by part over the seeds (learners that acted), and the
    learners that never acted (flagged, left out of the totals)."""
    out: dict[str, Any] = {}
    for arm in arms:
        parts: dict[str, float] = {}
        never: dict[str, int] = {}
        for run in runs[arm]:
            for learner in run["learners"]:
                if not learner["acted"]:
                    name = f"{learner['task']} {learner['agent']}"
                    never[name] = never.get(name, 0) + 1
                    continue
                for part, size in learner["memory_breakdown"].items():
                    parts[part] = parts.get(part, 0.0) + size
        count = max(len(runs[arm]), 1)
        mean_parts = {part: size / count for part, size in sorted(parts.items())}
        total = sum(v for part, v in mean_parts.items() if part != "replay_filled")
        out[arm] = {
            "parts": mean_parts,
            "total_bytes": total,
            "never_acting": never,
            "note": "replay_filled is the part of the allocated replay in use (not added "
            "to the total)",
        }
    return out


def _schedules(records: Sequence[dict]) -> dict[str, Any]:
    """The epsilon schedules (by role) and MADQRL's random first slots of the settings."""
    for record in records:  # the first run that reads learning settings
        settings = record["config"].get("settings", {})
        learning = settings.get("learning") or settings.get("minds", {}).get("learning", {})
        if learning and "transmitter_epsilon" in learning:
            return {
                "transmitter": learning["transmitter_epsilon"],
                "receiver": learning["receiver_epsilon"],
                "window": learning.get("madqrl", {}).get("window", 0),
            }
    return {}


def _epsilon(schedules: dict[str, Any], role: str, arm: str, decisions: float) -> float:
    """Epsilon after ``decisions`` decisions (MADQRL's first W are random, epsilon 1)."""
    from smca.learning import EpsilonSchedule

    schedule = EpsilonSchedule(**schedules[role])
    if arm == "madqrl":
        if decisions < schedules["window"]:
            return 1.0
        decisions -= schedules["window"]
    return schedule.value(int(decisions))


def _decisions(
    runs: dict[str, list[dict]],
    arms: Sequence[str],
    report: Sequence[int],
    schedules: dict[str, Any],
) -> dict[str, Any]:
    """Per arm and learner: mean decisions made by each reported iteration, and the
    epsilon a learner with that many decisions explores with. The mean is over every
    learner of that name (a field task has several robots) in every run."""
    out: dict[str, Any] = {}
    for arm in arms:
        learners: dict[str, dict[str, Any]] = {}
        counts: dict[str, int] = {}
        for run in runs[arm]:
            for learner in run["learners"]:
                name = f"{learner['task']} {learner['agent']}"
                cumulative = np.cumsum(learner["decisions_per_iteration"])
                row = learners.setdefault(name, {str(k): 0.0 for k in report})
                row["role"] = "transmitter" if "power" in learner["agent"] else "receiver"
                counts[name] = counts.get(name, 0) + 1
                for k in report:
                    row[str(k)] += float(cumulative[k - 1])
        for name, row in learners.items():
            for k in report:
                row[str(k)] /= counts[name]
        if schedules and arm in ("madqrl", "qlearning", "qlearning-compact"):
            for row in learners.values():
                row["epsilon"] = {
                    str(k): _epsilon(schedules, row["role"], arm, row[str(k)]) for k in report
                }
        out[arm] = learners
    return out


def improvement(
    metric: Metric, ours: float, baseline: float, baseline_low: float | None = None
) -> float:
    """MADQRL's improvement over Q-learning in %, positive = better (less memory); NaN
    where a percentage says nothing: a baseline that is not positive, or whose interval
    (low end ``baseline_low``) reaches 0 (:func:`smca_experiments.formatting.percent_change`)."""
    from smca_experiments.formatting import percent_change

    change = percent_change(ours, baseline, baseline_low)
    if change is None:
        return math.nan
    return -change if metric.better == "lower" else change


def verdict(test: dict[str, float], metric: Metric, alpha: float = 0.05) -> str:
    """reproduced / reversed (significant either way after Holm's correction within the
    claims' family, where the test has it) or not reproduced. A deterministic difference
    (the same on every seed) has no test: its sign decides."""
    if test.get("method") == "deterministic":
        if test["diff"] == 0:
            return "not reproduced"
    elif not (test.get("p_holm", test["p"]) < alpha):
        return "not reproduced"
    better = test["diff"] > 0 if metric.better == "higher" else test["diff"] < 0
    return "reproduced" if better else "reversed"


def verdicts(summary: dict[str, Any]) -> dict[str, Any]:
    """Per paper claim: our improvement and the paired verdict at each iteration."""
    out: dict[str, Any] = {}
    report = summary["iterations"]
    for name, claim in PAPER_CLAIMS.items():
        metric = METRIC[claim["metric"]]
        rows = {}
        for k in report:
            test = summary["paired"]["madqrl"]["qlearning"][metric.key][str(k)]
            baseline = summary["stats"]["qlearning"][metric.key][str(k)]
            ours = improvement(
                metric,
                summary["stats"]["madqrl"][metric.key][str(k)]["mean"],
                baseline["mean"],
                baseline["low"],
            )
            rows[str(k)] = {
                "ours_percent": ours,
                "paper_percent": claim["values"].get(k),
                "verdict": verdict(test, metric),
                **test,
            }
        found = {row["verdict"] for row in rows.values()}
        overall = (
            found.pop()
            if len(found) == 1
            else "mixed: " + ", ".join(f"{k}: {rows[str(k)]['verdict']}" for k in report)
        )
        out[name] = {"metric": metric.key, "label": claim["label"], "at": rows, "overall": overall}
    return out


HEADROOM_METRIC = "radio_energy_efficiency"


def headroom(summary: dict[str, Any]) -> dict[str, Any]:
    """What any policy could win: ``oracle`` minus ``full-power`` on radio bit/J, paired,
    cumulative and over each window, with each learner's share of it (its own gain over
    full power / the oracle's); the percentage of full power only where full power's
    interval is above 0 (:func:`smca_experiments.formatting.percent_change`)."""
    from smca_experiments.formatting import percent_change

    key = HEADROOM_METRIC
    out: dict[str, Any] = {"metric": key, "cumulative": {}, "window": {}}
    learners = [a for a in ("madqrl", "qlearning-compact", "qlearning") if a in summary["arms"]]
    for kind, paired, stats in (
        ("cumulative", summary["paired"], summary["stats"]),
        ("window", summary["paired_window"], summary["window_stats"]),
    ):
        for k in map(str, summary["iterations"]):
            test = dict(paired["oracle"]["full-power"][key][k])
            base = stats["full-power"][key][k]
            change = percent_change(base["mean"] + test["diff"], base["mean"], base["low"])
            test["percent_of_full_power"] = math.nan if change is None else change
            test["share_won"] = {
                arm: (paired[arm]["full-power"][key][k]["diff"] / test["diff"])
                if test["diff"]
                else math.nan
                for arm in learners
            }
            out[kind][k] = test
    return out


def against_random(summary: dict[str, Any]) -> dict[str, Any]:
    """The table over mu against random choices, per reported iteration and metric: the
    paired difference and whether it is indistinguishable from random (p >= 0.05)."""
    out: dict[str, Any] = {}
    for key in ("radio_energy_efficiency", "delivery_ratio"):
        out[key] = {}
        for kind, paired in (
            ("cumulative", summary["paired"]),
            ("window", summary["paired_window"]),
        ):
            rows = {}
            for k in map(str, summary["iterations"]):
                test = dict(paired["qlearning"]["random"][key][k])
                test["indistinguishable"] = not (test["p"] < 0.05)
                rows[k] = test
            out[key][kind] = rows
    return out


MEMORY_CAPACITIES: tuple[int | None, ...] = (500, 2000, 10000, None)
"""The capacities of MADQRL's experience memory E that the memory verdict is given at
(None: unbounded, Algorithm 1)."""


def memory_vs_capacity(
    runs: dict[str, list[dict]], arms: Sequence[str], report: Sequence[int]
) -> dict[str, Any]:
    """Each learner arm's bytes at each reported iteration, MADQRL's at each capacity of E
    (a ring allocates its capacity, an unbounded E holds every transition it was given;
    the rest of its memory as measured), and the memory verdict (MADQRL against the
    table over mu) at each capacity and iteration. Memory is deterministic given the
    decisions, so the verdict is a comparison of the mean bytes."""
    if "madqrl" not in arms or not runs["madqrl"]:
        return {}
    transition = _transition_bytes(runs["madqrl"][0])
    if transition is None:
        return {}
    out: dict[str, Any] = {"capacities": [c for c in MEMORY_CAPACITIES], "bytes": {}}
    out["transition_bytes"] = transition
    mad: dict[str, dict[str, float]] = {}
    for capacity in MEMORY_CAPACITIES:
        name = "unbounded" if capacity is None else str(capacity)
        mad[name] = {
            str(k): float(
                np.mean([_madqrl_bytes(r, k, capacity, transition) for r in runs["madqrl"]])
            )
            for k in report
        }
    out["bytes"]["madqrl"] = mad
    for arm in ("qlearning", "qlearning-compact"):
        if arm in arms and runs[arm]:
            out["bytes"][arm] = {
                str(k): float(
                    np.mean([r["per_iteration"]["memory_bytes"][k - 1] for r in runs[arm]])
                )
                for k in report
            }
    if "qlearning" in out["bytes"]:
        verdicts_by: dict[str, dict[str, str]] = {}
        for name, by_k in mad.items():
            verdicts_by[name] = {
                k: (
                    "reproduced (MADQRL smaller)"
                    if v < out["bytes"]["qlearning"][k]
                    else "reversed (MADQRL larger)"
                    if v > out["bytes"]["qlearning"][k]
                    else "equal"
                )
                for k, v in by_k.items()
            }
        out["verdict"] = verdicts_by
    return out


def _transition_bytes(run: dict) -> int | None:
    for learner in run["learners"]:
        if "transition_bytes" in learner:
            return int(learner["transition_bytes"])
    return None


def _madqrl_bytes(run: dict, k: int, capacity: int | None, transition: int) -> float:
    """A MADQRL run's learner bytes at the end of iteration ``k`` had E held ``capacity``."""
    total = 0.0
    for learner in run["learners"]:
        if not learner["acted"]:
            continue
        parts = learner["memory_breakdown"]
        fixed = sum(v for p, v in parts.items() if p not in ("replay", "replay_filled"))
        stored = int(np.sum(learner["decisions_per_iteration"][:k]))
        held = stored if capacity is None else capacity
        total += fixed + held * transition
    return total
