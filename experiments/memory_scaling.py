"""How learner memory grows as the state gains variables: the paper's "MDP has many
variables" argument, measured.

The transmitter's learner (the paper's 50 power levels) sees the last slot's RSSI and SINR, plus
one variable per interfering robot (its received power). The Q-table has one row per
quantised state, so it grows as bins ** variables; MADQRL's input grows only linearly
(its state window is (d + 1) W + d numbers), so its parameters, optimiser state and
replay grow slowly. Each footprint is the real ``memory_bytes()`` of a learner built
with that state (MADQRL with the paper preset's settings: plain SGD, so no optimiser
state, and a replay of 2000), except Q-tables too large to allocate here, which are
computed as states x actions x 4 bytes and marked so.

``python -m smca_experiments.memory_scaling OUT`` writes the study to folder OUT.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from smca_experiments.report import atomic_write_text, write_json

from smca.files import atomic_write

N_ACTIONS = 50
RSSI_RANGE = (-100.0, -40.0)
SINR_RANGE = (-10.0, 30.0)
ALLOCATE_LIMIT = 256 * 2**20
"""Largest Q-table actually allocated; beyond it the size is computed."""


def tabular_bytes(interferers: int, bin_db: float) -> tuple[int, bool]:
    """Q-table bytes for the state, and whether they were measured (allocated)."""
    from smca.learning import StateQuantiser, TabularQConfig, TabularQLearner

    ranges = [RSSI_RANGE, SINR_RANGE] + [RSSI_RANGE] * interferers
    bins = [max(1, math.ceil((hi - lo) / bin_db)) for lo, hi in ranges]
    states = math.prod(bins)
    size = states * N_ACTIONS * 4
    if size > ALLOCATE_LIMIT:
        return size, False
    quantiser = StateQuantiser(
        low=[lo for lo, _ in ranges], high=[hi for _, hi in ranges], bins=bins
    )
    learner = TabularQLearner(
        TabularQConfig(n_actions=N_ACTIONS, quantiser=quantiser, dtype="float32")
    )
    return learner.memory_bytes(), True


def madqrl_bytes(interferers: int, replay: int = 2000, window: int = 11) -> int:
    """Real footprint of a MADQRL learner whose observation has 2 + interferers values,
    after one update (so the optimiser state exists) with a full replay preallocated."""
    from fungus_world.radio_learning import RADIO_LEARNING
    from smca.learning import EpsilonSchedule, MADQRLLearner

    d = 2 + interferers
    side = math.ceil(math.sqrt((d + 1) * window + d))
    settings = RADIO_LEARNING.madqrl.model_copy(
        update={"window": window, "replay_capacity": replay}
    )
    learner = MADQRLLearner(
        settings.learner_config(
            "transmitter",
            N_ACTIONS,
            0,
            EpsilonSchedule(),
            observation_size=d,
            obs_offset=[100.0, 0.0] + [100.0] * interferers,
            obs_scale=[50.0, 30.0] + [50.0] * interferers,
            grid_side=side,
            random_slots=0,
        )
    )
    rng = np.random.default_rng(0)
    obs = rng.normal(size=d)
    for _ in range(6):
        nxt = rng.normal(size=d)
        learner.observe(obs, learner.act(obs), 0.0, nxt)
        obs = nxt
    return learner.memory_bytes()


def memory_scaling(
    interferers: Sequence[int] = (0, 1, 2, 3, 4), bins_db: Sequence[float] = (4.0, 2.0, 1.0)
) -> list[dict[str, Any]]:
    rows = []
    for k in interferers:
        deep = madqrl_bytes(k)
        for width in bins_db:
            table, measured = tabular_bytes(k, width)
            rows.append(
                {
                    "variables": 2 + k,
                    "interferers": k,
                    "bin_db": width,
                    "qtable_bytes": table,
                    "qtable_measured": measured,
                    "madqrl_bytes": deep,
                    "madqrl_saving_percent": (table - deep) / table * 100.0,
                }
            )
    return rows


def _size(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024:
            return f"{n:.1f} {unit}"
        n /= 1024
    return f"{n:.1f} EiB"


def write_memory_scaling(out: Path, rows: list[dict[str, Any]]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "memory_scaling.json", rows)
    lines = [
        "| state variables | bin (dB) | Q-table | MADQRL | MADQRL saves |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        mark = "" if r["qtable_measured"] else " (computed)"
        lines.append(
            f"| {r['variables']} | {r['bin_db']:g} | {_size(r['qtable_bytes'])}{mark} | "
            f"{_size(r['madqrl_bytes'])} | {r['madqrl_saving_percent']:+.1f}% |"
        )
    atomic_write_text(out / "memory_scaling.md", "\n".join(lines) + "\n")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    variables = sorted({r["variables"] for r in rows})
    for width in sorted({r["bin_db"] for r in rows}, reverse=True):
        ys = [r["qtable_bytes"] for r in rows if r["bin_db"] == width]
        ax.plot(variables, ys, marker="o", label=f"Q-table, {width:g} dB bins")
    deep = [next(r["madqrl_bytes"] for r in rows if r["variables"] == v) for v in variables]
    ax.plot(variables, deep, marker="s", color="black", label="MADQRL (params, optimiser, replay)")
    ax.set_yscale("log")
    ax.set_xlabel("state variables (RSSI, SINR, + one per interferer)")
    ax.set_ylabel("learner memory (bytes)")
    ax.set_title("Learner memory as the state gains variables")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    atomic_write(out / "memory_scaling.png", lambda h: fig.savefig(h, format="png", dpi=120))
    plt.close(fig)


if __name__ == "__main__":
    import sys

    write_memory_scaling(Path(sys.argv[1] if len(sys.argv) > 1 else "."), memory_scaling())
