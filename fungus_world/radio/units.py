"""Unit conversions shared by the radio modules: decibels, dBm and milliwatts.

Zero power is a legal value (power level 0 means "not transmitting"), so the conversions
map 0 mW to -inf dBm and back without warnings.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

SPEED_OF_LIGHT_M_S = 299_792_458.0
"""Speed of light in vacuum (m/s)."""


def db_to_linear(db: ArrayLike) -> np.ndarray:
    """Power ratio for a value in dB."""
    return np.power(10.0, np.asarray(db, dtype=float) / 10.0)


def linear_to_db(ratio: ArrayLike) -> np.ndarray:
    """Value in dB for a power ratio; a zero ratio gives -inf."""
    r = np.asarray(ratio, dtype=float)
    if np.count_nonzero(r) == r.size:  # no zero, no division by zero to silence
        return 10.0 * np.log10(r)
    with np.errstate(divide="ignore"):
        return 10.0 * np.log10(r)


def dbm_to_mw(dbm: ArrayLike) -> np.ndarray:
    """Milliwatts for a power in dBm; -inf dBm gives 0 mW."""
    return db_to_linear(dbm)


def mw_to_dbm(mw: ArrayLike) -> np.ndarray:
    """dBm for a power in milliwatts; 0 mW gives -inf dBm."""
    return linear_to_db(mw)


def dbm_to_w(dbm: ArrayLike) -> np.ndarray:
    """Watts for a power in dBm."""
    return dbm_to_mw(dbm) / 1000.0


def wavelength_m(frequency_hz: ArrayLike) -> np.ndarray:
    """Free-space wavelength for a carrier frequency."""
    return SPEED_OF_LIGHT_M_S / np.asarray(frequency_hz, dtype=float)
