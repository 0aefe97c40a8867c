"""Where can MADQRL gain on full power in the link, and does a setting of its learners
take it? Three measurements on pilot seeds (``spawn_seeds(1, n)``, not the default run's
``spawn_seeds(0, 7)``), each MADQRL-free arm on the same channel as the others:

- ``fixed``: A at one fixed level, B never moving, for every level in ``LEVELS``: does
  any fixed power beat full power on radio energy efficiency?
- ``oracle``: A at full power, B walking at the start of each iteration straight to the
  spot of highest mean SNR (path loss and shadowing, from the channel's own map) within
  ``ORACLE_MOVES`` moves of its roam disc, then staying: how much do moves buy?
- ``pilot``: MADQRL and full power paired per seed, per window of 10 iterations and over
  the last window (76-100), for a named ``learning`` table over the paper preset
  (``SETTINGS``).

``python -m smca_experiments.link_diagnosis OUT [--seeds 3] [--iterations 100]`` writes
``diagnosis.json`` to folder OUT (serially: one process).
"""

from __future__ import annotations

import argparse
import resource
from pathlib import Path
from typing import Any

import numpy as np
from smca_experiments.report import write_json
from smca_experiments.specs import spawn_seeds

from fungus_world.link import LinkConfig, LinkScenario, window_summary
from fungus_world.link.config import SHARED_LINK_LEARNING

LEVELS = (50, 45, 40, 35, 30, 25, 20, 15, 10, 5, 1)
ORACLE_MOVES = 4
SETTINGS: dict[str, dict[str, Any]] = {
    "shared (before)": {"learning": SHARED_LINK_LEARNING},
    "paper preset": {},
}
"""Pilot settings over the paper preset: the earlier shared one and today's per-robot."""


class FixedPolicy(LinkScenario):
    """A at ``level``; B moves along ``plan`` (empty: never), then stays."""

    def __init__(self, config: LinkConfig, seed: int, level: int, oracle: bool = False):
        super().__init__(config, "full-power", seed=seed)
        self.level, self.walk = level, oracle
        self.plan: list[int] = []

    def _place(self):
        a, b, interferers = super()._place()
        if self.walk:
            self.plan = self._best_walk(a, b)
        return a, b, interferers

    def _best_walk(self, a: np.ndarray, b: np.ndarray) -> list[int]:
        """The moves to the spot of highest mean SNR within ORACLE_MOVES of ``b``."""
        cfg = self.config
        power = float(cfg.radio.tx_power_dbm(cfg.power_levels))
        best = (float(self.channel.mean_received_power_dbm(a, b, power)), [])
        frontier, seen = [([], b)], {tuple(np.round(b, 1))}
        for _ in range(ORACLE_MOVES):
            grown = []
            for path, spot in frontier:
                for move in range(1, cfg.moves + 1):
                    nxt = spot + self._steps[move]
                    key = tuple(np.round(nxt, 1))
                    inside = np.all((nxt >= 0) & (nxt <= cfg.field_size_m))
                    near = cfg.roam_radius_m is None or np.hypot(*(nxt - b)) <= cfg.roam_radius_m
                    if key in seen or not (inside and near):
                        continue
                    seen.add(key)
                    grown.append((path + [move], nxt))
                    snr = float(self.channel.mean_received_power_dbm(a, nxt, power))
                    if snr > best[0]:
                        best = (snr, path + [move])
            frontier = grown
        return best[1]

    def _decide(self, percepts) -> tuple[int, int]:
        move = self.plan.pop(0) if self.plan else 0
        return self.level, move


def _total(records: list[dict[str, np.ndarray]]) -> dict[str, float]:
    return window_summary({k: np.concatenate([r[k] for r in records]) for k in records[0]})


def _summary(records: list[dict[str, np.ndarray]]) -> dict[str, float]:
    s = _total(records)
    keys = ("radio_energy_efficiency", "delivery_ratio", "moves", "mean_power_level")
    return {k: s[k] for k in keys} | {"moves_per_iteration": s["moves"] / len(records)}


def fixed_and_oracle(
    seeds: list[int], iterations: int, config: LinkConfig | None = None
) -> dict[str, Any]:
    """Radio efficiency of each fixed level (B still) and of the oracle walk, per seed."""
    cfg = config if config is not None else LinkConfig()
    out: dict[str, Any] = {"fixed": {}, "oracle": []}
    for level in LEVELS:
        rows = []
        for seed in seeds:
            run = FixedPolicy(cfg, seed, level)
            for _ in range(iterations):
                run.run_iteration()
            rows.append(_summary(run._records))
        out["fixed"][str(level)] = rows
    for seed in seeds:
        run = FixedPolicy(cfg, seed, cfg.power_levels, oracle=True)
        for _ in range(iterations):
            run.run_iteration()
        out["oracle"].append(_summary(run._records))
    return out


def pilot(settings: dict[str, Any], seeds: list[int], iterations: int) -> list[dict[str, Any]]:
    """MADQRL and full power per seed and window for one table over the paper preset."""
    cfg = LinkConfig.preset("paper", settings)
    windows = [(lo, min(lo + 10, iterations)) for lo in range(0, iterations, 10)]
    windows.append((max(0, iterations - 25), iterations))
    rows = []
    for seed in seeds:
        learner = LinkScenario(cfg, "madqrl", seed=seed)
        full = LinkScenario(cfg, "full-power", seed=seed)
        for _ in range(iterations):
            learner.run_iteration()
            full.run_iteration()
        finite = [learner.learner_a.finite(), learner.learner_b.finite()]
        row: dict[str, Any] = {"seed": seed, "finite": finite}
        for lo, hi in windows:
            m, f = _summary(learner._records[lo:hi]), _summary(full._records[lo:hi])
            row[f"{lo + 1}-{hi}"] = {"madqrl": m, "full_power": f}
        rows.append(row)
    return rows


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--iterations", type=int, default=100)
    args = parser.parse_args(argv)
    seeds = spawn_seeds(1, args.seeds)
    result: dict[str, Any] = {"seeds": seeds, "iterations": args.iterations}
    result |= fixed_and_oracle(seeds, min(args.iterations, 20))
    result["pilots"] = {
        name: pilot(table, seeds, args.iterations) for name, table in SETTINGS.items()
    }
    usage = resource.getrusage(resource.RUSAGE_SELF)
    result["cpu_seconds"] = usage.ru_utime + usage.ru_stime
    args.out.mkdir(parents=True, exist_ok=True)
    write_json(args.out / "diagnosis.json", result)


if __name__ == "__main__":
    main()
