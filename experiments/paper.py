"""The paper's experiment: MADQRL-SMCA against Q-Learning-SMCA in the agriculture field.

For each learner and seed, field robots run SMCA minds whose learning layer controls
transmit power and link mobility; an iteration is an episode of T slots and the
learners persist across iterations. At each reported iteration k we measure, over the
first k iterations (sums over slots, never means of ratios):

- energy efficiency: delivered bits / (transmit + motion energy), bit/J;
- memory efficiency: learner memory in bytes at iteration k, from the real arrays and
  buffers (Q-tables; network parameters, optimiser state, replay);
- learning efficiency: successful transmissions / attempted transmissions.

Improvement (%) of MADQRL over Q-learning is (M - Q) / Q * 100 for energy and learning,
and (Q - M) / Q * 100 for memory (less memory is better), beside the paper's claims.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from experiments.report import atomic_write_text, write_json
from experiments.runner import run_sweep
from experiments.specs import RunSpec, make_specs, spawn_seeds
from experiments.stats import mean_ci

RUN_FUNCTION = "experiments.paper:run_one"
LEARNERS: tuple[str, ...] = ("madqrl", "qlearning")
LABELS = {"madqrl": "MADQRL-SMCA", "qlearning": "Q-Learning-SMCA"}
METRICS: tuple[tuple[str, str, str], ...] = (
    ("energy_efficiency", "energy efficiency (bit/J)", "higher"),
    ("memory_bytes", "learner memory (bytes)", "lower"),
    ("learning_efficiency", "learning efficiency (successful transmissions)", "higher"),
)
PAPER_CLAIMS: dict[str, dict[Any, float]] = {
    "energy_efficiency": {25: 40.03, 50: 41.25, 100: 42.3, "average": 41.19},
    "memory_bytes": {25: 55.88, 50: 52.5, 75: 55.93, 100: 59.21, "average": 55.88},
    "learning_efficiency": {25: 15.01, 50: 11.54, 75: 30.77, 100: 35.42, "average": 23.18},
}
"""The paper's claimed improvements of MADQRL over Q-learning (%), section III."""

DEFAULT_FIELD: dict[str, Any] = {
    "rows": 10,
    "cols": 10,
    "chargers": 2,
    "tasks": [
        {"name": "ploughing", "robots": 1, "base_slots": 6, "moisture_factor": -1.0},
        {"name": "levelling", "robots": 1, "base_slots": 4, "slope_factor": 5.0},
        {"name": "manuring", "robots": 1, "base_slots": 2},
        {"name": "sowing", "robots": 1, "base_slots": 3},
    ],
}
"""The field of the paper runs: 1000 m x 1000 m on 10 x 10 cells of 100 m, one robot
per task (ours: the paper gives no robot count or grid)."""


def run_one(spec: RunSpec) -> dict[str, Any]:
    """One learner and one seed in the field, measured at each reported iteration."""
    from fungus_world.field import FieldConfig, run_field

    config = spec.config
    report = sorted(int(k) for k in config["report"])
    field = FieldConfig.from_mapping(config.get("field", DEFAULT_FIELD))
    result = run_field(
        field,
        learner_kind=config["learner"],
        mind_level="learning",
        seed=spec.seed,
        iterations=report[-1],
        slots=config["slots"],
    )
    per = result.iterations
    bits = np.cumsum([m.delivered_bits for m in per])
    energy = np.cumsum([m.energy_j for m in per])
    attempted = np.cumsum([m.transmissions_attempted for m in per])
    succeeded = np.cumsum([m.transmissions_succeeded for m in per])
    at = {}
    for k in report:
        i = k - 1
        at[str(k)] = {
            "energy_efficiency": float(bits[i] / energy[i]) if energy[i] > 0 else 0.0,
            "memory_bytes": int(result.memory_bytes[i]),
            "learning_efficiency": float(succeeded[i] / attempted[i]) if attempted[i] else 0.0,
            "delivered_bits": float(bits[i]),
            "energy_j": float(energy[i]),
            "transmissions": int(attempted[i]),
        }
    return {
        "at": at,
        "pipeline_completion": float(np.mean([m.pipeline_completion for m in per])),
        "wall_seconds": float(result.wall_time_s),
    }


def paper_specs(
    seeds: int, iterations: Sequence[int], slots: int, root_seed: int, field: dict | None = None
) -> list[RunSpec]:
    configs = [
        {
            "learner": learner,
            "report": sorted(iterations),
            "slots": slots,
            "field": field or DEFAULT_FIELD,
        }
        for learner in LEARNERS
    ]
    return make_specs("paper", configs, spawn_seeds(root_seed, seeds))


def improvement(metric: str, ours: float, baseline: float) -> float:
    """MADQRL's improvement over Q-learning in %, oriented so that positive is better."""
    if baseline == 0:
        return float("nan")
    if metric == "memory_bytes":
        return (baseline - ours) / baseline * 100.0
    return (ours - baseline) / baseline * 100.0


def summarise_paper(records: Sequence[dict], iterations: Sequence[int]) -> dict[str, Any]:
    """Per learner, metric and iteration: mean and 95% interval; and the improvements."""
    stats: dict[str, dict[str, dict[str, dict[str, float]]]] = {}
    for learner in LEARNERS:
        runs = [r["result"] for r in records if r["config"]["learner"] == learner]
        stats[learner] = {}
        for metric, _, _ in METRICS:
            stats[learner][metric] = {}
            for k in iterations:
                interval = mean_ci(run["at"][str(k)][metric] for run in runs)
                stats[learner][metric][str(k)] = {
                    "mean": interval.mean,
                    "low": interval.low,
                    "high": interval.high,
                    "n": interval.n,
                }
    gains: dict[str, dict[str, float]] = {}
    for metric, _, _ in METRICS:
        gains[metric] = {
            str(k): improvement(
                metric,
                stats["madqrl"][metric][str(k)]["mean"],
                stats["qlearning"][metric][str(k)]["mean"],
            )
            for k in iterations
        }
        values = [v for v in gains[metric].values() if np.isfinite(v)]
        gains[metric]["average"] = float(np.mean(values)) if values else float("nan")
    return {"stats": stats, "improvement": gains}


def _fmt(value: float, digits: int = 2) -> str:
    return "n/a" if not np.isfinite(value) else f"{value:+.{digits}f}%"


def _number(value: float) -> str:
    return f"{value:,.0f}" if abs(value) >= 100 else f"{value:.3g}"


def markdown_report(summary: dict[str, Any], meta: dict[str, Any]) -> str:
    """The Markdown report: our measurements beside the paper's claims."""
    iterations = [str(k) for k in meta["iterations"]]
    lines = [
        "# MADQRL-SMCA vs Q-Learning-SMCA in the agriculture field",
        "",
        f"{meta['seeds']} seeds, {meta['slots']} slots per iteration, learners persist across "
        f"iterations; mean [95% interval] over seeds. Wall time {meta['wall_seconds']:.0f} s.",
        "",
    ]
    for metric, label, better in METRICS:
        lines += [f"## {label} ({better} is better)", ""]
        lines.append(
            "| iteration | "
            + " | ".join(LABELS[x] for x in LEARNERS)
            + " | our improvement | paper's claim |"
        )
        lines.append("|---|" + "---|" * (len(LEARNERS) + 2))
        for k in iterations:
            cells = []
            for learner in LEARNERS:
                v = summary["stats"][learner][metric][k]
                interval = (
                    ""
                    if not np.isfinite(v["low"])
                    else (f" [{_number(v['low'])}, {_number(v['high'])}]")
                )
                cells.append(f"{_number(v['mean'])}{interval}")
            claim = PAPER_CLAIMS[metric].get(int(k))
            claim_text = f"+{claim:.2f}%" if claim is not None else "not reported"
            lines.append(
                f"| {k} | "
                + " | ".join(cells)
                + f" | {_fmt(summary['improvement'][metric][k])} | {claim_text} |"
            )
        average = summary["improvement"][metric]["average"]
        lines.append(f"| average | | | {_fmt(average)} | +{PAPER_CLAIMS[metric]['average']:.2f}% |")
        lines.append("")
    if meta.get("memory_scaling"):
        lines += [
            "## Memory as the state gains variables",
            "",
            "The transmitter's learner (51 actions) with RSSI, SINR and one received power per "
            "interfering robot; real footprints, except tables too large to allocate "
            "(computed as states x actions x 4 bytes). Figure: `memory_scaling.png`.",
            "",
            *meta["memory_scaling"],
            "",
        ]
    lines += [
        "## Where ours differ from the paper, and why",
        "",
        *meta.get("discussion", []),
        "",
    ]
    return "\n".join(lines)


def discussion(summary: dict[str, Any]) -> list[str]:
    """Plain statements of where our measured improvements differ from the claims."""
    out = []
    for metric, label, _ in METRICS:
        ours = summary["improvement"][metric]["average"]
        claim = PAPER_CLAIMS[metric]["average"]
        if not np.isfinite(ours):
            out.append(f"- {label}: not measurable (the baseline is zero).")
            continue
        sign = "agrees in sign" if (ours > 0) == (claim > 0) else "has the opposite sign"
        out.append(
            f"- {label}: we measure {ours:+.1f}% on average against the paper's "
            f"+{claim:.2f}%; our result {sign}."
        )
    out += [
        "- Memory: our figure is the learners' real footprint. MADQRL's is dominated by its "
        "replay memory and the CNN's parameters and optimiser state; a tabular learner over "
        "the quantised (RSSI, SINR) state is small. The paper does not define its memory "
        "measure; see the memory scaling study for how the comparison turns once the state "
        "has more variables.",
        "- Energy: bits per joule counts motion energy, which in the field is mostly the "
        "robots' task driving; the learners change it only through link-mobility moves and "
        "retries.",
        "- The paper gives no seeds, no slot count, no field size in cells and no robot "
        "count; every such number here is ours and is in the config.",
    ]
    return out


def run_paper(
    out: Path,
    *,
    seeds: int = 10,
    iterations: Sequence[int] = (25, 50, 75, 100),
    slots: int = 50,
    root_seed: int = 0,
    field: dict | None = None,
    executor: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """Run (or resume) the paper sweep into ``out``; write the report, JSON and figures."""
    import time

    started = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    iterations = sorted(set(int(k) for k in iterations))
    specs = paper_specs(seeds, iterations, slots, root_seed, field)
    records = run_sweep(
        RUN_FUNCTION,
        specs,
        out / "paper_runs.jsonl",
        executor=executor,
        workers=workers,
        address=address,
        progress=progress,
    )
    summary = summarise_paper(records, iterations)
    meta = {
        "experiment": "paper",
        "seeds": seeds,
        "iterations": iterations,
        "slots": slots,
        "root_seed": root_seed,
        "wall_seconds": time.perf_counter() - started,
        "run_seconds": [r["result"]["wall_seconds"] for r in records],
    }
    meta["discussion"] = discussion(summary)
    from experiments.memory_scaling import memory_scaling, write_memory_scaling

    write_memory_scaling(out, memory_scaling())
    meta["memory_scaling"] = (out / "memory_scaling.md").read_text().splitlines()
    write_json(
        out / "paper_summary.json",
        {
            **meta,
            **summary,
            "paper_claims": {
                m: {str(k): v for k, v in claims.items()} for m, claims in PAPER_CLAIMS.items()
            },
        },
    )
    atomic_write_text(out / "paper_report.md", markdown_report(summary, meta))
    from experiments.plots import bars_by_iteration

    for number, (metric, label, _) in zip((2, 3, 4), METRICS, strict=True):
        series = {
            LABELS[x]: {int(k): v for k, v in summary["stats"][x][metric].items()} for x in LEARNERS
        }
        bars_by_iteration(
            out / f"fig{number}_{metric}.png", series, title=f"Fig. {number}: {label}", ylabel=label
        )
    return {**meta, **summary, "out": str(out)}
