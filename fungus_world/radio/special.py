"""The two special functions the channel needs, in plain numpy (no scipy dependency).

``erfc`` turns SINR into bit error rate; ``bessel_j0`` turns Doppler into the slot-to-slot
correlation of Clarke/Jakes fading. Both are vectorised and accurate to about 1e-7.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

# Numerical Recipes (2nd ed., section 6.2) Chebyshev fit to erfc; fractional error
# below 1.2e-7 for every real argument, which keeps tiny BERs accurate in relative terms.
_ERFC_COEFFS = (
    -1.26551223,
    1.00002368,
    0.37409196,
    0.09678418,
    -0.18628806,
    0.27886807,
    -1.13520398,
    1.48851587,
    -0.82215223,
    0.17087277,
)

_ERFC_HORNER = tuple(reversed(_ERFC_COEFFS[1:]))


def erfc(x: ArrayLike) -> np.ndarray:
    """Complementary error function, elementwise."""
    x = np.asarray(x, dtype=float)
    if x.size == 1 and x.ndim:  # one value (a link's slot)
        value = _erfc_one(float(x.reshape(-1)[0]))
        if value is not None:
            return np.full(x.shape, value)
    z = np.abs(x)
    t = 1.0 / (1.0 + 0.5 * z)
    poly = np.zeros_like(t)
    for c in _ERFC_HORNER:
        poly = (poly + c) * t
    with np.errstate(under="ignore"):
        ans = t * np.exp(-z * z + _ERFC_COEFFS[0] + poly)
    return np.where(x >= 0.0, ans, 2.0 - ans)


def _erfc_one(x: float) -> float | None:
    """:func:`erfc` of one finite value: the same float64 steps on Python floats (numpy's
    exp on the one value), without an array per step; None for a value not finite."""
    if not math.isfinite(x):
        return None
    z = abs(x)
    t = 1.0 / (1.0 + 0.5 * z)
    poly = 0.0
    for c in _ERFC_HORNER:
        poly = (poly + c) * t
    with np.errstate(under="ignore"):
        ans = t * float(np.exp(np.float64(-z * z + _ERFC_COEFFS[0] + poly)))
    return ans if x >= 0.0 else 2.0 - ans


# Abramowitz & Stegun 9.4.1 (|x| <= 3, error < 5e-8) and 9.4.3 (x >= 3, modulus and
# phase, errors < 1.6e-8 and 7e-8).
_J0_SMALL = (1.0, -2.2499997, 1.2656208, -0.3163866, 0.0444479, -0.0039444, 0.0002100)
_J0_F0 = (0.79788456, -0.00000077, -0.00552740, -0.00009512, 0.00137237, -0.00072805, 0.00014476)
_J0_THETA0 = (
    -0.78539816,
    -0.04166397,
    -0.00003954,
    0.00262573,
    -0.00054125,
    -0.00029333,
    0.00013558,
)


def _poly(coeffs: tuple[float, ...], u: np.ndarray) -> np.ndarray:
    out = np.zeros_like(u)
    for c in reversed(coeffs):
        out = out * u + c
    return out


def bessel_j0(x: ArrayLike) -> np.ndarray:
    """Bessel function of the first kind, order zero, elementwise."""
    ax = np.abs(np.asarray(x, dtype=float))
    small = ax <= 3.0
    u_small = (np.where(small, ax, 0.0) / 3.0) ** 2
    j_small = _poly(_J0_SMALL, u_small)
    big = np.where(small, 3.0, ax)
    u_big = 3.0 / big
    f0 = _poly(_J0_F0, u_big)
    theta0 = big + _poly(_J0_THETA0, u_big)
    j_big = f0 * np.cos(theta0) / np.sqrt(big)
    return np.where(small, j_small, j_big)
