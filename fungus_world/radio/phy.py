"""Link-budget quantities a receiver reports: noise floor, SINR, RSSI, BER, packet success.

Formulas follow ``reference/radio_dqn_notes.md`` sections 2.5-2.7. Interference is treated
as Gaussian noise; the BER is the AWGN formula at the instantaneous SINR (fading is already
in the received power).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from fungus_world.radio.special import erfc
from fungus_world.radio.units import dbm_to_mw, linear_to_db, mw_to_dbm

THERMAL_NOISE_DBM_HZ = -174.0
"""Thermal noise density kT at 290 K (dBm/Hz), rounded as in most link budgets."""

BITS_PER_SYMBOL: dict[str, int] = {"bpsk": 1, "qpsk": 2, "16qam": 4}
"""Coded bits carried by one subcarrier symbol of each modulation."""


def noise_floor_dbm(
    bandwidth_hz: ArrayLike,
    noise_figure_db: ArrayLike,
    density_dbm_hz: float = THERMAL_NOISE_DBM_HZ,
) -> np.ndarray:
    """Receiver noise power: kT + 10 log10(B) + NF (-97 dBm at 10 MHz and NF 7 dB)."""
    return density_dbm_hz + 10.0 * np.log10(np.asarray(bandwidth_hz, dtype=float)) + noise_figure_db


def _total_interference_mw(interference_dbm: ArrayLike) -> np.ndarray:
    """Sum over the last axis of interferer powers; an empty last axis gives 0 mW."""
    return np.sum(dbm_to_mw(interference_dbm), axis=-1)


def sinr_db(signal_dbm: ArrayLike, interference_dbm: ArrayLike, noise_dbm: ArrayLike) -> np.ndarray:
    """Signal over interference plus noise (dB); interferers lie along the last axis."""
    return sinr_db_of_mw(
        dbm_to_mw(signal_dbm), _total_interference_mw(interference_dbm), dbm_to_mw(noise_dbm)
    )


def rssi_dbm(
    signal_dbm: ArrayLike, interference_dbm: ArrayLike, noise_dbm: ArrayLike
) -> np.ndarray:
    """Total in-band power the radio reports: signal + interference + noise (dBm)."""
    return rssi_dbm_of_mw(
        dbm_to_mw(signal_dbm), _total_interference_mw(interference_dbm), dbm_to_mw(noise_dbm)
    )


def sinr_db_of_mw(
    signal_mw: np.ndarray, interference_mw: np.ndarray, noise_mw: np.ndarray
) -> np.ndarray:
    """:func:`sinr_db` from the powers in mW (the interference summed over interferers)."""
    return linear_to_db(signal_mw / (interference_mw + noise_mw))


def rssi_dbm_of_mw(
    signal_mw: np.ndarray, interference_mw: np.ndarray, noise_mw: np.ndarray
) -> np.ndarray:
    """:func:`rssi_dbm` from the powers in mW (the interference summed over interferers)."""
    return mw_to_dbm(signal_mw + interference_mw + noise_mw)


def ebn0_from_sinr(sinr_linear: ArrayLike, bandwidth_hz: float, bit_rate_bps: float) -> np.ndarray:
    """Eb/N0 = SINR * B / R_b (first-order OFDM mapping, notes 2.7)."""
    return np.asarray(sinr_linear, dtype=float) * (bandwidth_hz / bit_rate_bps)


def ber(modulation: str, ebn0_linear: ArrayLike) -> np.ndarray:
    """Uncoded AWGN bit error rate with Gray mapping.

    BPSK and QPSK: 0.5 erfc(sqrt(Eb/N0)); 16-QAM: 3/8 erfc(sqrt(0.4 Eb/N0)). The result is
    capped at 0.5, the BER of a receiver that hears nothing.
    """
    g = np.maximum(np.asarray(ebn0_linear, dtype=float), 0.0)
    if modulation in ("bpsk", "qpsk"):
        p = 0.5 * erfc(np.sqrt(g))
    elif modulation == "16qam":
        p = 0.375 * erfc(np.sqrt(0.4 * g))
    else:
        raise ValueError(f"unknown modulation {modulation!r}; use 'bpsk', 'qpsk' or '16qam'")
    return np.minimum(p, 0.5)


def packet_success_probability(bit_error_rate: ArrayLike, bits: int) -> np.ndarray:
    """(1 - BER)^bits, computed through log1p so tiny BERs keep their precision."""
    p = np.clip(np.asarray(bit_error_rate, dtype=float), 0.0, 1.0)
    with np.errstate(divide="ignore"):
        return np.exp(bits * np.log1p(-p))


def ofdm_rate_bps(
    subcarriers: int, bits_per_symbol: int, coding_rate: float, symbol_time_s: float
) -> float:
    """Information rate N_DBPS / T_sym; 48 x 1 x 1/2 / 8 us = 3 Mb/s for 802.11p BPSK 1/2."""
    return subcarriers * bits_per_symbol * coding_rate / symbol_time_s
