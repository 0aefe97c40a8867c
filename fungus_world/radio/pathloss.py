"""Large-scale path loss: free space, log-distance and two-ray ground reflection.

All functions take distances in metres and are vectorised over numpy arrays. Callers clamp
distances to a positive minimum (``RadioConfig.min_distance_m``).

Two-ray choice: the Gamma = -1 sum of a direct and a ground-reflected ray,
P_r/P_t = (lambda / 4 pi d)^2 * 4 sin^2(2 pi h_t h_r / (lambda d)) (Linnartz; notes 2.2).
Beyond the breakpoint d_c = 4 h_t h_r / lambda it is monotone and tends to
40 log10 d - 20 log10 h_t - 20 log10 h_r (40 dB per decade), so raising an antenna or standing
on higher ground buys 20 log10(h_new / h_old) dB. Inside the breakpoint the rays interfere
and the model has nulls; there the gain over free space is floored so a null is at most
``null_floor_db`` deeper than free space. The model is continuous everywhere.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

from fungus_world.radio.units import wavelength_m


def free_space_loss_db(distance_m: ArrayLike, frequency_hz: float) -> np.ndarray:
    """Friis free-space loss 20 log10(4 pi d f / c) (40.05 dB at 1 m and 2.4 GHz)."""
    d = np.asarray(distance_m, dtype=float)
    return 20.0 * np.log10(4.0 * np.pi * d / wavelength_m(frequency_hz))


def log_distance_loss_db(
    distance_m: ArrayLike,
    frequency_hz: float,
    exponent: float,
    reference_distance_m: float = 1.0,
) -> np.ndarray:
    """Rappaport log-distance loss FSPL(d0) + 10 n log10(d / d0), without shadowing."""
    d = np.asarray(distance_m, dtype=float)
    if isinstance(reference_distance_m, float | int) and isinstance(frequency_hz, float | int):
        fspl_d0 = _reference_loss_db(reference_distance_m, frequency_hz)
    else:
        fspl_d0 = free_space_loss_db(reference_distance_m, frequency_hz)
    return fspl_d0 + 10.0 * exponent * np.log10(d / reference_distance_m)


@lru_cache(maxsize=64)
def _reference_loss_db(reference_distance_m: float, frequency_hz: float) -> np.float64:
    """:func:`free_space_loss_db` at one reference distance, kept (a channel asks for the
    same one every slot)."""
    return free_space_loss_db(reference_distance_m, frequency_hz)


def two_ray_breakpoint_m(
    tx_height_m: ArrayLike, rx_height_m: ArrayLike, frequency_hz: float
) -> np.ndarray:
    """Distance 4 h_t h_r / lambda beyond which the two-ray loss grows 40 dB per decade."""
    h_t = np.asarray(tx_height_m, dtype=float)
    h_r = np.asarray(rx_height_m, dtype=float)
    return 4.0 * h_t * h_r / wavelength_m(frequency_hz)


def two_ray_loss_db(
    distance_m: ArrayLike,
    frequency_hz: float,
    tx_height_m: ArrayLike,
    rx_height_m: ArrayLike,
    null_floor_db: float = 20.0,
) -> np.ndarray:
    """Two-ray (Gamma = -1) loss over flat ground; ``distance_m`` is the ground distance.

    Heights are effective antenna heights above the reflecting plane (antenna + terrain).
    """
    d = np.asarray(distance_m, dtype=float)
    h_t = np.asarray(tx_height_m, dtype=float)
    h_r = np.asarray(rx_height_m, dtype=float)
    phase = 2.0 * np.pi * h_t * h_r / (wavelength_m(frequency_hz) * d)
    gain = 4.0 * np.sin(phase) ** 2
    inside = phase > np.pi / 2.0
    floor = 10.0 ** (-null_floor_db / 10.0)
    gain = np.where(inside, np.maximum(gain, floor), gain)
    with np.errstate(divide="ignore"):
        return free_space_loss_db(d, frequency_hz) - 10.0 * np.log10(gain)
