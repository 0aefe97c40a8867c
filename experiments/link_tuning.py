"""The same tuning protocol for every learner arm of the link: MADQRL, the compact table
and the table over mu each get the same number of configurations, run on the same
development seeds for the same number of iterations, scored on the same endpoint and
chosen by a rule written down before the runs; full power and the oracle run on the same
seeds for reference.

Two protocols are declared here, each with its grids:

- :data:`ENDPOINT`, the one the paper preset's learner settings come from: runs as long
  as the registered endpoint (100 iterations), scored on it (radio bit/J over iterations
  76-100, the window of ``link-vs-full-power`` in ``experiments/claims.toml``), six
  configurations per learner arm on ``spawn_seeds(3, 4)`` (a root no earlier link run
  used);
- :data:`SHORT`, the earlier one (30-iteration runs scored on iterations 21-30, four
  configurations per arm on ``spawn_seeds(2, 3)``), kept so that its committed records
  reproduce: it chose a B step that is worse at iteration 100.

Every configuration names each robot's discount, step and reward unit outright (a try
does not read the preset's current values), so a protocol's runs stay the same runs when
the preset takes a pick. The rule: the highest mean over the seeds; tries whose mean is
within ``tie`` (a fraction) of the best count as tied, and the first of them in the
grid's order is chosen. Each grid lists its tries from the simplest (shared settings
before per-robot ones, fewer changes before more).

``python -m smca_experiments.link_tuning OUT [--protocol endpoint|short]`` runs (or
resumes) the sweep into ``OUT/tuning_runs.jsonl`` and writes ``OUT/tuning.json``.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from smca_experiments.paper import RUN_FUNCTION, arm_settings
from smca_experiments.paper_summary import metric_value
from smca_experiments.report import write_json
from smca_experiments.runner import run_sweep
from smca_experiments.specs import RunSpec, make_specs, spawn_seeds

from fungus_world.link import LinkConfig

METRIC = "radio_energy_efficiency"
LEARNER_ARMS: tuple[str, ...] = ("madqrl", "qlearning-compact", "qlearning")
REFERENCES: tuple[str, ...] = ("full-power", "oracle")
SETTINGS_KEY = {
    "madqrl": "madqrl",
    "qlearning-compact": "qlearning_compact",
    "qlearning": "qlearning",
}
"""Where each learner arm's settings sit in the ``learning`` table."""


@dataclass(frozen=True)
class Protocol:
    """How every learner arm is tuned: seeds, length, endpoint, grids and rule."""

    name: str
    root: int
    """Development root of the seeds (``spawn_seeds(root, seeds)``)."""
    seeds: int
    iterations: int
    window_start: int
    """First iteration (1-based) of the scored window; the window ends at ``iterations``."""
    grids: Mapping[str, Mapping[str, dict[str, Any]]]
    """Per learner arm, its tries in the grid's order: name -> ``learning`` table."""
    base: dict[str, Any] = field(default_factory=dict)
    """A ``learning`` table laid over the paper preset under every try."""
    tie: float = 0.01
    """Tries within this fraction of the best mean tie; the first listed of them wins."""
    arm_settings_only: bool = True
    """A run's config holds only the settings its arm reads (as ``smca experiment paper``)."""

    def seed_list(self) -> list[int]:
        return spawn_seeds(self.root, self.seeds)

    def endpoint(self) -> str:
        return f"{METRIC} over iterations {self.window_start}-{self.iterations}, mean over seeds"

    def settings(self, table: Mapping[str, Any]) -> LinkConfig:
        """The paper preset with the protocol's base and then ``table`` laid over it."""
        from fungus_world.link.presets import deep_merge

        learning = deep_merge(dict(self.base), dict(table))
        return LinkConfig.preset("paper", {"learning": learning} if learning else {})


def _madqrl(
    a_step: float = 0.003,
    b_step: float = 0.003,
    b_gamma: float = 0.9,
    b_unit: float = 20.0,
) -> dict[str, Any]:
    """A MADQRL try: each robot's discount, step and reward unit, all named (A's
    discount 0 and its utility in Mb/s as it comes in every try)."""
    return {
        "madqrl": {
            "transmitter": {"gamma": 0.0, "step": a_step, "reward_scale": None},
            "receiver": {"gamma": b_gamma, "step": b_step, "reward_scale": b_unit},
        }
    }


def _table(
    kind: str, alpha: float, gamma: float = 0.5, a_gamma: float | None = None, b_gamma=None
) -> dict[str, Any]:
    """A table try: alpha for both robots, one shared discount or one per robot."""
    return {
        kind: {
            "alpha": alpha,
            "gamma": gamma,
            "transmitter": {"gamma": a_gamma, "step": None},
            "receiver": {"gamma": b_gamma, "step": None},
        }
    }


def endpoint_table_grid(kind: str) -> dict[str, dict[str, Any]]:
    """The tables' six tries (the same for both tables): the IIT-Lab values, then A's
    discount 0 and B's long discount (as MADQRL's) at four steps and three horizons."""
    return {
        "t1 IIT-Lab alpha 0.5, gamma 0.5": _table(kind, 0.5),
        "t2 A gamma 0, B gamma 0.95, alpha 0.1": _table(kind, 0.1, a_gamma=0.0, b_gamma=0.95),
        "t3 A gamma 0, B gamma 0.95, alpha 0.2": _table(kind, 0.2, a_gamma=0.0, b_gamma=0.95),
        "t4 A gamma 0, B gamma 0.95, alpha 0.05": _table(kind, 0.05, a_gamma=0.0, b_gamma=0.95),
        "t5 A gamma 0, B gamma 0.9, alpha 0.1": _table(kind, 0.1, a_gamma=0.0, b_gamma=0.9),
        "t6 A gamma 0, B gamma 0.8, alpha 0.1": _table(kind, 0.1, a_gamma=0.0, b_gamma=0.8),
    }


ENDPOINT_MADQRL_GRID: dict[str, dict[str, Any]] = {
    "m1 B step 0.003 (the preset before)": _madqrl(),
    "m2 B step 0.001": _madqrl(b_step=0.001),
    "m3 B step 0.0003": _madqrl(b_step=0.0003),
    "m4 B step 0.001, B discount 0.8": _madqrl(b_step=0.001, b_gamma=0.8),
    "m5 B step 0.001, B unit 40 dB": _madqrl(b_step=0.001, b_unit=40.0),
    "m6 B step 0.001, A step 0.001": _madqrl(a_step=0.001, b_step=0.001),
}
"""MADQRL's six tries. A's discount 0 and B's discount 0.9 with its utility / 20 dB
are the diagnosis's (EXPERIMENTS.md); what is open at 100 iterations is B's step (0.003
chosen on 30-iteration runs, 0.001 before), B's horizon, B's reward unit and A's step."""

ENDPOINT = Protocol(
    name="endpoint",
    root=3,
    seeds=4,
    iterations=100,
    window_start=76,
    grids={
        "madqrl": ENDPOINT_MADQRL_GRID,
        "qlearning-compact": endpoint_table_grid("qlearning_compact"),
        "qlearning": endpoint_table_grid("qlearning"),
    },
    tie=0.01,
)
"""The protocol the paper preset's picks come from (declared before its runs)."""


def _short_table_grid(kind: str) -> dict[str, dict[str, Any]]:
    roles = {"transmitter": {"gamma": 0.0}, "receiver": {"gamma": 0.9}}
    return {
        "t1 IIT-Lab alpha 0.5, gamma 0.5": {},
        "t2 A gamma 0, B gamma 0.9, alpha 0.5": {kind: roles},
        "t3 A gamma 0, B gamma 0.9, alpha 0.2": {kind: {"alpha": 0.2, **roles}},
        "t4 A gamma 0, B gamma 0.95, alpha 0.1": {
            kind: {"alpha": 0.1, "transmitter": {"gamma": 0.0}, "receiver": {"gamma": 0.95}}
        },
    }


SHORT = Protocol(
    name="short",
    root=2,
    seeds=3,
    iterations=30,
    window_start=21,
    grids={
        "madqrl": {
            "m1 preset": {},
            "m2 B discount 0.95": {"madqrl": {"receiver": {"gamma": 0.95}}},
            "m3 B step 0.003": {"madqrl": {"receiver": {"step": 0.003}}},
            "m4 A step 0.001, B units 10 dB": {
                "madqrl": {"transmitter": {"step": 0.001}, "receiver": {"reward_scale": 10.0}}
            },
        },
        "qlearning-compact": _short_table_grid("qlearning_compact"),
        "qlearning": _short_table_grid("qlearning"),
    },
    base={
        "madqrl": {"receiver": {"step": 0.001}},
        "qlearning_compact": _table("qlearning_compact", 0.5)["qlearning_compact"],
    },
    tie=0.0,
    arm_settings_only=False,
)
"""The earlier protocol, as it ran: its tries over the preset of the time (B's step
0.001, the compact table at the IIT-Lab values: ``base``), plain best mean, each run's
config holding every setting."""

PROTOCOLS: dict[str, Protocol] = {p.name: p for p in (ENDPOINT, SHORT)}


def tuning_specs(protocol: Protocol) -> list[RunSpec]:
    """Every try of every learner arm and the references, on the protocol's seeds."""
    configs = []

    def add(arm: str, name: str, settings: LinkConfig) -> None:
        dumped = settings.model_dump(mode="json")
        if protocol.arm_settings_only:
            dumped = arm_settings("link", arm, dumped)
        configs.append(
            {
                "scenario": "link",
                "arm": arm,
                "try": name,
                "iterations": protocol.iterations,
                "settings": dumped,
            }
        )

    for arm in LEARNER_ARMS:
        for name, table in protocol.grids[arm].items():
            add(arm, name, protocol.settings(table))
    for arm in REFERENCES:
        add(arm, "reference", protocol.settings({}))
    return make_specs("link-tuning", configs, protocol.seed_list())


def _window_mean(per: Mapping[str, list], key: str, start: int, stop: int) -> float:
    return float(np.mean(per[key][start:stop])) if key in per else float("nan")


def summarise(protocol: Protocol, records: list[dict]) -> dict[str, Any]:
    """Per arm and try: the endpoint per seed, its mean and sd, the paired difference
    to full power, B's moves and A's level in the window, divergences; then the picks."""
    start, stop = protocol.window_start - 1, protocol.iterations
    rows: dict[str, dict[str, Any]] = {}
    for record in records:
        config, result = record["config"], record["result"]
        per = result["per_iteration"]
        row = rows.setdefault(config["arm"], {}).setdefault(
            config["try"], {"per_seed": {}, "moves": {}, "level": {}, "diverged": []}
        )
        seed = str(record["seed"])
        row["per_seed"][seed] = metric_value(per, METRIC, start, stop)
        row["moves"][seed] = _window_mean(per, "link_moves", start, stop)
        row["level"][seed] = _window_mean(per, "mean_power_level", start, stop)
        if result.get("diverged"):
            row["diverged"].append(seed)
    reference = rows["full-power"]["reference"]["per_seed"]
    for tries in rows.values():
        for row in tries.values():
            values = np.array(list(row["per_seed"].values()))
            gaps = np.array([v - reference[s] for s, v in row["per_seed"].items()])
            row["mean"] = float(values.mean())
            row["sd"] = float(values.std(ddof=1)) if len(values) > 1 else float("nan")
            row["minus_full_power"] = {
                "mean": float(gaps.mean()),
                "sd": float(gaps.std(ddof=1)) if len(gaps) > 1 else float("nan"),
                "positive_seeds": int((gaps > 0).sum()),
            }
            row["moves_per_iteration"] = float(np.mean(list(row.pop("moves").values())))
            row["mean_power_level"] = float(np.mean(list(row.pop("level").values())))
    chosen = {
        arm: choose(protocol, {n: r["mean"] for n, r in rows[arm].items()}, arm)
        for arm in LEARNER_ARMS
    }
    return {
        "protocol": protocol.name,
        "endpoint": protocol.endpoint(),
        "rule": (
            "the highest mean; tries within "
            f"{protocol.tie:.0%} of the best mean tie, the first listed of them chosen"
        ),
        "tries_per_learner_arm": {arm: len(protocol.grids[arm]) for arm in LEARNER_ARMS},
        "tables": {arm: dict(protocol.grids[arm]) for arm in LEARNER_ARMS},
        "base": protocol.base,
        "results": rows,
        "chosen": chosen,
        "picks": {arm: protocol.grids[arm][chosen[arm]] for arm in LEARNER_ARMS},
    }


def choose(protocol: Protocol, means: Mapping[str, float], arm: str) -> str:
    """The protocol's rule over one arm's try means (in its grid's order)."""
    order = [name for name in protocol.grids[arm] if name in means]
    best = max(means[name] for name in order)
    return next(name for name in order if means[name] >= best - protocol.tie * abs(best))


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--protocol", choices=sorted(PROTOCOLS), default="endpoint")
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args(argv)
    protocol = PROTOCOLS[args.protocol]
    args.out.mkdir(parents=True, exist_ok=True)
    records = run_sweep(
        RUN_FUNCTION,
        tuning_specs(protocol),
        args.out / "tuning_runs.jsonl",
        workers=args.workers,
        progress=False,
    )
    summary = summarise(protocol, records)
    summary["seeds"] = {"root": protocol.root, "n": protocol.seeds, "seeds": protocol.seed_list()}
    summary["iterations"] = protocol.iterations
    summary["cpu_seconds"] = float(sum(r["result"]["cpu_seconds"] for r in records))
    write_json(args.out / "tuning.json", summary)
    return summary


if __name__ == "__main__":
    main()
