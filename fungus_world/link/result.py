"""What a link run measured: per-slot arrays and per-iteration summaries.

Efficiencies are ratios of sums over the slots they cover (bits per joule = sum of
delivered bits / sum of energy), never means of per-slot ratios (notes 3.1):

- ``radio_energy_efficiency``: delivered bits / (A's transmit energy + the energy of B's
  moves), bit/J: everything the two decision makers spend;
- ``energy_efficiency``: delivered bits / (that + both robots' idle power over the
  slots), the whole robots' bit/J;
- ``delivery_ratio``: messages delivered / messages created, one message a slot (the
  fate of the slot's first packet): a silent slot delivers nothing;
- ``success_rate``: messages delivered / messages sent (slots at a level above 0).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

SLOT_ARRAYS: tuple[str, ...] = (
    "utility_a",
    "utility_b",
    "sinr_db",
    "rssi_dbm",
    "delivered",
    "delivered_bits",
    "transmit_energy_j",
    "motion_energy_j",
    "power_level",
    "move",
    "distance_m",
)
"""Per-slot arrays of a :class:`LinkResult`, each of shape (iterations, slots)."""


def window_summary(
    arrays: dict[str, np.ndarray], idle_energy_per_slot_j: float | None = None
) -> dict[str, float]:
    """Plain-number summary of any selection of slots (arrays of one shape). With
    ``idle_energy_per_slot_j`` (both robots' idle energy in one slot) it adds the
    whole-robot energy and ``energy_efficiency``."""
    bits = float(arrays["delivered_bits"].sum())
    tx = float(arrays["transmit_energy_j"].sum())
    motion = float(arrays["motion_energy_j"].sum())
    energy = tx + motion
    delivered = arrays["delivered"]
    n = int(delivered.size)
    sent = arrays["power_level"] > 0
    attempts = int(sent.sum())
    deliveries = int(delivered.sum())
    mean_a = float(arrays["utility_a"].mean()) if n else 0.0
    mean_b = float(arrays["utility_b"].mean()) if n else 0.0
    out = {
        "slots": n,
        "delivered_bits": bits,
        "transmit_energy_j": tx,
        "motion_energy_j": motion,
        "energy_j": energy,
        "radio_energy_efficiency": bits / energy if energy > 0 else 0.0,
        "messages_created": n,
        "attempts": attempts,
        "messages_delivered": deliveries,
        "delivery_ratio": deliveries / n if n else 0.0,
        "success_rate": deliveries / attempts if attempts else 0.0,
        "moves": int((arrays["move"] != 0).sum()),
        "mean_utility_a": mean_a,
        "mean_utility_b": mean_b,
        "mean_utility": (mean_a + mean_b) / 2.0,
        "mean_sinr_db": float(arrays["sinr_db"].mean()) if n else 0.0,
        "mean_power_level": float(arrays["power_level"].mean()) if n else 0.0,
        "move_rate": float((arrays["move"] != 0).mean()) if n else 0.0,
    }
    if idle_energy_per_slot_j is not None:
        whole = energy + idle_energy_per_slot_j * n
        out["robot_energy_j"] = whole
        out["energy_efficiency"] = bits / whole if whole > 0 else 0.0
    return out


@dataclass(frozen=True)
class LinkResult:
    """One run of the link scenario.

    Attributes:
        learner_kind: "madqrl", "qlearning" or "qlearning-compact" (both robots' learners).
        policy: "learn" (the learners act and learn), "random" (uniform actions) or
            "full-power" (A at level L, B stays).
        seed: the run's seed.
        utility_a ... distance_m: (iterations, slots) per-slot arrays (:data:`SLOT_ARRAYS`):
            utilities of A and B, reported SINR (dB) and RSSI (dBm), delivered or not,
            delivered bits, A's transmit energy (J), B's motion energy (J), A's power level,
            B's move (0 = stay), and the A-B distance (m) after the move.
        memory_bytes_a, memory_bytes_b: (iterations,) learner memory at each iteration's
            end, from ``learner.memory_bytes()`` (0 for the random policy).
        wall_time_s: seconds the run took.
    """

    learner_kind: str
    policy: str
    seed: int
    utility_a: np.ndarray
    utility_b: np.ndarray
    sinr_db: np.ndarray
    rssi_dbm: np.ndarray
    delivered: np.ndarray
    delivered_bits: np.ndarray
    transmit_energy_j: np.ndarray
    motion_energy_j: np.ndarray
    power_level: np.ndarray
    move: np.ndarray
    distance_m: np.ndarray
    memory_bytes_a: np.ndarray
    memory_bytes_b: np.ndarray
    wall_time_s: float = 0.0
    idle_energy_per_slot_j: float | None = None
    """Both robots' idle energy in one slot (for the whole-robot efficiency)."""
    interferer_levels: np.ndarray | None = None
    """(iterations, slots, K) levels the adaptive interferers chose (None: random ones)."""
    extra: dict[str, Any] = field(default_factory=dict)
    learners: tuple[Any, Any] = field(default=(None, None), repr=False, compare=False)
    """A's and B's learners as they ended the run (None for the random policy)."""

    @property
    def arrays(self) -> dict[str, np.ndarray]:
        """The per-slot arrays by name."""
        return {name: getattr(self, name) for name in SLOT_ARRAYS}

    @property
    def arm(self) -> str:
        """The arm: the learner kind for learners, else the policy."""
        return self.learner_kind if self.policy == "learn" else self.policy

    @property
    def iterations(self) -> int:
        return int(self.delivered.shape[0])

    @property
    def slots(self) -> int:
        """T, slots per iteration."""
        return int(self.delivered.shape[1])

    def window(self, start: int = 0, stop: int | None = None) -> dict[str, float]:
        """Summary over iterations ``start`` to ``stop`` (Python slice, 0-based)."""
        picked = {name: a[start:stop] for name, a in self.arrays.items()}
        out = window_summary(picked, self.idle_energy_per_slot_j)
        if self.interferer_levels is not None:
            out["mean_interferer_level"] = float(self.interferer_levels[start:stop].mean())
        last = (self.iterations if stop is None else stop) - 1
        last = min(max(last, 0), self.iterations - 1)
        out["learner_memory_bytes"] = int(self.memory_bytes_a[last] + self.memory_bytes_b[last])
        return out

    def iteration(self, index: int) -> dict[str, float]:
        """Summary of one iteration (0-based), with the learners' memory at its end."""
        out = self.window(index, index + 1 if index != -1 else None)
        out["iteration"] = index % self.iterations + 1
        out["learner_memory_bytes_a"] = int(self.memory_bytes_a[index])
        out["learner_memory_bytes_b"] = int(self.memory_bytes_b[index])
        return out

    def iteration_summaries(self) -> list[dict[str, float]]:
        """One summary per iteration, in order."""
        return [self.iteration(i) for i in range(self.iterations)]

    def cumulative(self, iterations: int) -> dict[str, float]:
        """Summary over the first ``iterations`` iterations (e.g. 25, 50, 75, 100)."""
        return self.window(0, iterations)

    def summary(self) -> dict[str, Any]:
        """The whole run in plain numbers, for tables and JSON."""
        out: dict[str, Any] = {
            "scenario": "link",
            "arm": self.arm,
            "learner": self.learner_kind if self.policy == "learn" else None,  # none runs
            "policy": self.policy,
            "seed": self.seed,
            "iterations": self.iterations,
            "slots_per_iteration": self.slots,
        }
        out.update(self.window())
        out["learner_memory_bytes_a"] = int(self.memory_bytes_a[-1])
        out["learner_memory_bytes_b"] = int(self.memory_bytes_b[-1])
        out["wall_time_s"] = float(self.wall_time_s)
        out.update(self.extra)
        return out
