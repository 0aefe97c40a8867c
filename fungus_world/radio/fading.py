"""Small-scale fading power |h|^2 per link, correlated from slot to slot by Doppler.

h = sqrt(K / (K + 1)) e^{j phi} + sqrt(1 / (K + 1)) g, with a fixed line-of-sight phase phi per
link and a unit complex Gaussian scatter g. Between slots g follows an AR(1),
g' = rho g + sqrt(1 - rho^2) w, with rho = J0(2 pi f_D dt) and f_D = v f_c / c (Clarke/Jakes,
notes 2.4), so E|h|^2 = 1 at every slot and the process is stationary. K = 0 (or the
"rayleigh" model) gives Rayleigh fading; the "none" model holds |h|^2 = 1.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from fungus_world.radio.special import bessel_j0
from fungus_world.radio.units import SPEED_OF_LIGHT_M_S, db_to_linear


def doppler_hz(speed_mps: ArrayLike, carrier_frequency_hz: float) -> np.ndarray:
    """Maximum Doppler shift v f_c / c (8 Hz at 1 m/s and 2.4 GHz)."""
    return np.asarray(speed_mps, dtype=float) * carrier_frequency_hz / SPEED_OF_LIGHT_M_S


def slot_correlation(
    speed_mps: ArrayLike, carrier_frequency_hz: float, dt_s: ArrayLike
) -> np.ndarray:
    """Clarke correlation J0(2 pi f_D dt) of the scatter component after ``dt_s`` seconds."""
    f_d = doppler_hz(speed_mps, carrier_frequency_hz)
    return bessel_j0(2.0 * np.pi * f_d * np.asarray(dt_s, dtype=float))


def _complex_normal(rng: np.random.Generator, n: int) -> np.ndarray:
    """n draws of CN(0, 1): unit mean power, circular."""
    z = rng.standard_normal((n, 2)) * np.sqrt(0.5)
    return z[:, 0] + 1j * z[:, 1]


class FadingProcess:
    """Fading states of a growing set of links, indexed 0..n_links-1, advanced per slot."""

    def __init__(
        self,
        model: str,
        k_factor_db: float,
        rng: np.random.Generator,
        n_links: int = 0,
    ) -> None:
        if model not in ("rician", "rayleigh", "none"):
            raise ValueError(f"unknown fading model {model!r}; use 'rician', 'rayleigh' or 'none'")
        self.model = model
        self.rng = rng
        k = float(db_to_linear(k_factor_db)) if model == "rician" else 0.0
        self._los_amplitude = np.sqrt(k / (k + 1.0))
        self._scatter_amplitude = np.sqrt(1.0 / (k + 1.0))
        self._scatter = np.zeros(0, dtype=complex)
        self._los = np.zeros(0, dtype=complex)
        self._gains: tuple | None = None  # see _step_gains
        self.add_links(n_links)

    @property
    def n_links(self) -> int:
        """Number of links whose state is kept."""
        return self._scatter.size

    def add_links(self, n: int) -> None:
        """Start ``n`` new links in the stationary distribution."""
        n = max(int(n), 0)
        if self.model == "none" or n == 0:
            scatter = np.zeros(n, dtype=complex)
            los = np.ones(n, dtype=complex)
        else:
            scatter = _complex_normal(self.rng, n)
            los = np.exp(1j * self.rng.uniform(0.0, 2.0 * np.pi, n))
        self._scatter = np.concatenate([self._scatter, scatter])
        self._los = np.concatenate([self._los, los])

    def advance(self, rho: ArrayLike, links: ArrayLike | None = None) -> None:
        """Move the scatter of ``links`` (default all) one step with correlation ``rho``."""
        if self.model == "none":
            return
        idx = np.arange(self.n_links) if links is None else np.asarray(links, dtype=int)
        r, gain = self._step_gains(rho, idx.shape)
        innovation = _complex_normal(self.rng, idx.size)
        self._scatter[idx] = r * self._scatter[idx] + gain * innovation

    def _step_gains(self, rho: ArrayLike, shape: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
        """rho clipped to [-1, 1] over ``shape`` and sqrt(1 - rho^2): kept for the last
        read-only rho seen (a channel asks with the same one every slot)."""
        kept = self._gains
        if kept is not None and kept[0] is rho and kept[1] == shape:
            return kept[2], kept[3]
        r = np.clip(np.broadcast_to(np.asarray(rho, dtype=float), shape), -1.0, 1.0)
        gain = np.sqrt(1.0 - r * r)
        if isinstance(rho, np.ndarray) and not rho.flags.writeable:
            self._gains = (rho, shape, r, gain)
        return r, gain

    def power(self, links: ArrayLike | None = None) -> np.ndarray:
        """Current |h|^2 of ``links`` (default all); mean 1."""
        idx = np.arange(self.n_links) if links is None else np.asarray(links, dtype=int)
        if self.model == "none":
            return np.ones(idx.shape)
        h = self._los_amplitude * self._los[idx] + self._scatter_amplitude * self._scatter[idx]
        return np.abs(h) ** 2


def rayleigh_power(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    """Independent Rayleigh fading powers |h|^2 ~ Exp(1), for links without memory."""
    return rng.exponential(1.0, size=shape)
