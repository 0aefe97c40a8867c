"""Energy a robot spends per slot: radiating a packet and driving (notes 2.8).

Transmit: E_tx = P_tx * t_tx / eta_PA (+ P_circuit * T_slot). Motion: the linear motor model
P_m(v) = kappa1 v + kappa2 for v > 0, so a move lasting t_move costs (kappa1 v + kappa2) t_move
and staying costs nothing. Together they are the denominator of bits-per-joule efficiency.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from fungus_world.radio.config import RadioConfig
from fungus_world.radio.units import dbm_to_w


def transmit_energy_j(
    tx_power_dbm: ArrayLike,
    airtime_s: float,
    pa_efficiency: float,
    circuit_power_w: float = 0.0,
    slot_s: float = 0.0,
) -> np.ndarray:
    """Energy drawn to radiate ``tx_power_dbm`` for ``airtime_s``, plus circuit power."""
    radiated = dbm_to_w(tx_power_dbm) * airtime_s / pa_efficiency
    return radiated + circuit_power_w * slot_s


def motion_energy_j(
    moving: ArrayLike, speed_mps: float, move_time_s: ArrayLike, kappa1: float, kappa2: float
) -> np.ndarray:
    """Energy (kappa1 v + kappa2) t_move where ``moving`` is true, 0 where the robot stays."""
    power_w = kappa1 * speed_mps + kappa2
    return np.where(np.asarray(moving, dtype=bool), power_w * np.asarray(move_time_s), 0.0)


def slot_transmit_energy_j(config: RadioConfig, tx_power_dbm: ArrayLike) -> np.ndarray:
    """Transmit energy of one slot: one packet at the link's rate, plus the circuit's slot."""
    return transmit_energy_j(
        tx_power_dbm,
        config.packet_airtime_s,
        config.pa_efficiency,
        config.circuit_power_w,
        config.slot_duration_s,
    )


def move_energy_j(config: RadioConfig, distance_m: ArrayLike) -> np.ndarray:
    """Motion energy of driving ``distance_m`` at the configured speed (0 for no move)."""
    d = np.asarray(distance_m, dtype=float)
    if config.robot_speed_mps == 0.0:
        return np.zeros(d.shape)
    move_time = d / config.robot_speed_mps
    return motion_energy_j(
        d > 0.0, config.robot_speed_mps, move_time, config.motion_kappa1, config.motion_kappa2
    )
