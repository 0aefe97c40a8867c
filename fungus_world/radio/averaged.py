"""Packet success averaged over small-scale fading, for slots far longer than a coherence time.

At 1 m/s and 2.4 GHz the Doppler is 8 Hz and the coherence time some 50 ms (notes 2.4), so
a 100 s slot's stream of packets meets thousands of independent fades: its delivered
share is the packet success probability averaged over the fading, not one fade's. With
``slot_fading="average"`` a slot's success is

    E[ psr( S h / (sum_j I_j g_j + N) ) ]

over the wanted signal's fading power h (Rician with the config's K, mean 1) and each
interferer's Rayleigh power g_j (exponential, mean 1), S and I_j being the mean received
powers. The expectation is a mean over :data:`SAMPLES` fixed quadrature points (each
distribution's quantiles, paired as a Latin hypercube), the same in every run; nothing
is drawn from the channel's random stream.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

from fungus_world.radio.config import RadioConfig
from fungus_world.radio.phy import ber, ebn0_from_sinr, packet_success_probability
from fungus_world.radio.units import db_to_linear, dbm_to_mw

SAMPLES = 64
"""Quadrature points of the fading in each expectation."""
_SEED = 20240611
"""Seed of the quadrature's own generator (fixed: the points are part of the model)."""


def _quantiles() -> np.ndarray:
    """(SAMPLES,) mid-point probabilities (i + 1/2) / SAMPLES: a stratified quadrature."""
    return (np.arange(SAMPLES) + 0.5) / SAMPLES


@lru_cache(maxsize=64)
def signal_fading(model: str, k_factor_db: float) -> np.ndarray:
    """(SAMPLES,) fading powers of the wanted signal at the quantiles of its
    distribution (Rician with K, from 2**16 draws of its own generator), mean 1."""
    if model == "none":
        h = np.ones(SAMPLES)
    else:
        rng = np.random.default_rng(_SEED)
        n = 2**16
        g = (rng.standard_normal(n) + 1j * rng.standard_normal(n)) * np.sqrt(0.5)
        k = float(db_to_linear(k_factor_db)) if model == "rician" else 0.0
        draws = np.abs(np.sqrt(k / (k + 1.0)) + np.sqrt(1.0 / (k + 1.0)) * g) ** 2
        h = np.quantile(draws, _quantiles())
        h = h / h.mean()
    h.setflags(write=False)
    return h


@lru_cache(maxsize=64)
def interferer_fading(model: str, m: int) -> np.ndarray:
    """(SAMPLES, m) Rayleigh fading powers of m interferers: each column the exponential
    distribution's quantiles, in its own fixed order (the points pair up as a Latin
    hypercube with the signal's), mean 1."""
    if model == "none":
        g = np.ones((SAMPLES, m))
    else:
        rng = np.random.default_rng(_SEED + 1)
        base = -np.log1p(-_quantiles())
        base = base / base.mean()
        g = np.stack([base[rng.permutation(SAMPLES)] for _ in range(m)], axis=1)
        g = g.reshape(SAMPLES, m)
    g.setflags(write=False)
    return g


def averaged_success(
    config: RadioConfig,
    signal_dbm: ArrayLike,
    interference_dbm: ArrayLike,
    noise_dbm: float,
) -> np.ndarray:
    """Mean packet success of links whose mean signal is ``signal_dbm`` (..., k) and whose
    mean interferer powers are ``interference_dbm`` (k, m) (-inf: none), averaged over
    the fading of both. Where no link hears more than one interferer the mean is read
    from a table over (SNR, INR) built once from the same quadrature (bilinear, 0.25 dB
    steps); otherwise it is taken over the quadrature points directly."""
    signal = np.asarray(signal_dbm, dtype=float)
    interference = np.asarray(interference_dbm, dtype=float)
    k, m = interference.shape
    heard = np.isfinite(interference)
    if m == 0 or heard.sum(axis=1).max() <= 1:
        noise = float(noise_dbm)
        inr = _loudest_inr_db(heard, interference, noise)  # (k,): broadcast in the read
        return _table_success(config, signal - noise, inr)
    return _quadrature_success(config, signal, interference, noise_dbm)


def _quadrature_success(
    config: RadioConfig, signal_dbm: np.ndarray, interference_dbm: np.ndarray, noise_dbm: float
) -> np.ndarray:
    signal = dbm_to_mw(signal_dbm)
    interference = dbm_to_mw(interference_dbm)
    k, m = interference.shape
    h = signal_fading(config.fading_model, config.rician_k_db)
    g = interferer_fading(config.fading_model, m)
    floor = g @ interference.T + float(dbm_to_mw(noise_dbm))  # (samples, k)
    sinr = signal[..., None, :] * h[:, None] / floor  # (..., samples, k)
    ebn0 = ebn0_from_sinr(sinr, config.bandwidth_hz, config.bit_rate_bps)
    success = packet_success_probability(ber(config.modulation, ebn0), config.packet_bits)
    return success.mean(axis=-2)


_SNR_GRID = np.arange(-40.0, 70.25, 0.25)
_INR_GRID = np.arange(-40.0, 70.25, 0.25)


@lru_cache(maxsize=16)
def _success_table(
    model: str,
    k_factor_db: float,
    bandwidth_hz: float,
    bit_rate_bps: float,
    modulation: str,
    packet_bits: int,
) -> np.ndarray:
    """(SNR, INR) grid of the mean success with one interferer, from the quadrature."""
    h = signal_fading(model, k_factor_db)
    g = interferer_fading(model, 1)[:, 0]
    snr = db_to_linear(_SNR_GRID)
    inr = db_to_linear(_INR_GRID)
    table = np.empty((len(snr), len(inr)))
    for j, i_lin in enumerate(inr):  # one INR column at a time keeps the memory small
        sinr = snr[:, None] * h[None, :] / (i_lin * g[None, :] + 1.0)
        ebn0 = ebn0_from_sinr(sinr, bandwidth_hz, bit_rate_bps)
        table[:, j] = packet_success_probability(ber(modulation, ebn0), packet_bits).mean(axis=1)
    table.setflags(write=False)
    return table


def _table_of(config: RadioConfig) -> np.ndarray:
    return _success_table(
        config.fading_model,
        config.rician_k_db,
        config.bandwidth_hz,
        config.bit_rate_bps,
        config.modulation,
        config.packet_bits,
    )


def _grid_place(values: np.ndarray, grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(cell index, fraction into the cell) of ``values`` on a 0.25 dB grid, clipped to
    its ends (as max then min: np.clip's values, without its wrappers)."""
    f = np.minimum(np.maximum((values - grid[0]) / 0.25, 0.0), len(grid) - 1.0)
    i = np.minimum(f.astype(int), len(grid) - 2)
    return i, f - i


def _inr_place(inr_db: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_grid_place` of INRs: -inf and +inf land on the grid's ends (as
    np.nan_to_num's -1e9 and float max did), NaN on 0 dB."""
    inr = np.asarray(inr_db, dtype=float)
    return _grid_place(np.where(np.isnan(inr), 0.0, inr), _INR_GRID)


def _bilinear(table: np.ndarray, ix, tx, iy, ty) -> np.ndarray:
    """The table read between its four corners (flat takes: the same entries as
    ``table[ix, iy]`` etc.); the arguments broadcast."""
    return _bilinear_rows(table.reshape(-1), ix * len(_INR_GRID), 1 - tx, tx, iy, ty)


def _bilinear_rows(flat: np.ndarray, row_start, stay_x, tx, iy, ty) -> np.ndarray:
    """:func:`_bilinear` with the SNR side's flat row starts ``ix * columns`` and
    weights ``1 - tx`` given (a sweep computes them once)."""
    columns = len(_INR_GRID)
    corner = row_start + iy
    below = corner + columns
    stay = 1 - ty
    top = flat.take(corner) * stay + flat.take(corner + 1) * ty
    bottom = flat.take(below) * stay + flat.take(below + 1) * ty
    return top * stay_x + bottom * tx


def _table_success(config: RadioConfig, snr_db: np.ndarray, inr_db: np.ndarray) -> np.ndarray:
    """The table read at SNRs ``snr_db`` and INRs ``inr_db`` that broadcast to its shape
    (each INR placed once, on its own shape)."""
    ix, tx = _grid_place(snr_db, _SNR_GRID)
    iy, ty = _inr_place(inr_db)
    return _bilinear(_table_of(config), ix, tx, iy, ty)


def _loudest_inr_db(heard: np.ndarray, interference: np.ndarray, noise: float) -> np.ndarray:
    """(k,) the loudest heard interferer's power over the noise (-inf: none)."""
    k, m = interference.shape
    if not m:
        return np.full(k, -np.inf) - noise
    # a row that hears none is all -inf here, so its maximum is the -inf it gets
    return np.maximum.reduce(np.where(heard, interference, -np.inf), axis=1) - noise


class AveragedSweep:
    """:func:`averaged_success` of one signal (..., k) against interference that changes
    from call to call (a power-control iteration's rounds): the signal's place on the
    table is found once, each call places only the k links' INRs (the same values the
    full computation gives each element)."""

    def __init__(self, config: RadioConfig, signal_dbm: ArrayLike, noise_dbm: float) -> None:
        self.config = config
        self.signal = np.asarray(signal_dbm, dtype=float)
        self.noise_dbm = noise_dbm
        self._flat = _table_of(config).reshape(-1)
        ix, self._tx = _grid_place(self.signal - float(noise_dbm), _SNR_GRID)
        self._row_start, self._stay_x = ix * len(_INR_GRID), 1 - self._tx

    def __call__(self, interference_dbm: ArrayLike) -> np.ndarray:
        interference = np.asarray(interference_dbm, dtype=float)
        heard = np.isfinite(interference)
        if interference.shape[1] and heard.sum(axis=1).max() > 1:
            return _quadrature_success(self.config, self.signal, interference, self.noise_dbm)
        iy, ty = _inr_place(_loudest_inr_db(heard, interference, float(self.noise_dbm)))
        return _bilinear_rows(self._flat, self._row_start, self._stay_x, self._tx, iy, ty)

    def against_each(self, interference_dbm: ArrayLike) -> np.ndarray | None:
        """(..., n, k): what this sweep gives for each of the n interference matrices
        ``interference_dbm`` (n, k, m), read off the table in one pass, when every link
        hears at most one interferer and the same ones in all n (each element the number
        the call on its matrix gives it); None otherwise."""
        interference = np.asarray(interference_dbm, dtype=float)
        heard = np.isfinite(interference)
        if not interference.shape[2] or (heard != heard[0]).any():
            return None
        if heard[0].sum(axis=1).max() > 1:
            return None
        # a row's one heard interferer is its maximum, as in _loudest_inr_db
        loudest = np.maximum.reduce(np.where(heard, interference, -np.inf), axis=2)
        iy, ty = _inr_place(loudest - float(self.noise_dbm))
        ahead = (..., None, slice(None))  # the signal's rows against each matrix's INRs
        return _bilinear_rows(
            self._flat, self._row_start[ahead], self._stay_x[ahead], self._tx[ahead], iy, ty
        )


def mean_success(config: RadioConfig, snr_db: ArrayLike, inr_db: ArrayLike | None = None):
    """Packet success at mean SNR ``snr_db`` against one interferer of mean INR ``inr_db``
    (None or -inf: none), noise-normalised: averaged over the fading with
    ``slot_fading="average"``, at the mean SINR otherwise."""
    snr = np.asarray(snr_db, dtype=float)
    if inr_db is None:
        inr = np.full(snr.shape, -np.inf)
    else:
        inr = np.asarray(inr_db, dtype=float)
        if inr.shape != snr.shape:
            np.broadcast_to(inr, snr.shape)  # refuses INRs that do not fit the SNRs
    if config.slot_fading == "average":
        return _table_success(config, snr, inr)
    sinr = snr - 10.0 * np.log10(1.0 + db_to_linear(inr))
    ebn0 = ebn0_from_sinr(db_to_linear(sinr), config.bandwidth_hz, config.bit_rate_bps)
    return packet_success_probability(ber(config.modulation, ebn0), config.packet_bits)
