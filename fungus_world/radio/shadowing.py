"""Spatially correlated log-normal shadowing, as a fixed map over the field.

A map (rather than an AR(1) along one robot's path) makes "move to a better spot" a
learnable, position-dependent benefit (notes 2.3). The field has Gudmundson's exponential
autocorrelation R(r) = sigma^2 exp(-r / d_corr). It is drawn by spectral filtering: white
Gaussian noise on a grid padded against wrap-around is multiplied in the Fourier domain by
the square root of the power spectrum of the exponential ACF, so the result has exactly
that ACF (up to clipping of tiny negative eigenvalues) and unit variance before scaling.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from fungus_world.radio.grid import RegularGrid


class ShadowingMap:
    """Shadowing loss in dB over a ``width_m`` x ``height_m`` area, zero mean, std ``sigma_db``.

    Positive values are extra loss. ``value_db`` reads the map at any point by bilinear
    interpolation between grid nodes spaced ``resolution_m`` apart; between nodes this
    averages neighbours, so the std there is a little below sigma (about 0.88 sigma at a
    cell centre for 10 m cells and 30 m decorrelation).
    """

    def __init__(
        self,
        width_m: float,
        height_m: float,
        sigma_db: float,
        decorrelation_m: float,
        resolution_m: float,
        rng: np.random.Generator,
    ) -> None:
        if width_m <= 0 or height_m <= 0:
            raise ValueError("shadowing area must have positive width and height")
        self.width_m = float(width_m)
        self.height_m = float(height_m)
        self.sigma_db = float(sigma_db)
        self.decorrelation_m = float(decorrelation_m)
        self.resolution_m = float(resolution_m)
        nx = math.ceil(width_m / resolution_m) + 1
        ny = math.ceil(height_m / resolution_m) + 1
        if sigma_db == 0.0:
            values = np.zeros((ny, nx))
        else:
            values = sigma_db * _exponential_field(ny, nx, decorrelation_m / resolution_m, rng)
        self.grid = RegularGrid(values, x0=0.0, y0=0.0, dx=resolution_m, dy=resolution_m)

    @property
    def values_db(self) -> np.ndarray:
        """The map's node values, indexed ``[iy, ix]``."""
        return self.grid.values

    def value_db(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Shadowing loss (dB) at metre coordinates (x, y)."""
        return self.grid.sample(x, y)


def _exponential_field(
    ny: int, nx: int, decorrelation_cells: float, rng: np.random.Generator
) -> np.ndarray:
    """Unit-variance Gaussian field with ACF exp(-r / decorrelation_cells) on a (ny, nx) grid."""
    pad = math.ceil(6.0 * decorrelation_cells)
    my, mx = ny + pad, nx + pad
    ky = np.minimum(np.arange(my), my - np.arange(my))
    kx = np.minimum(np.arange(mx), mx - np.arange(mx))
    lag = np.hypot(ky[:, None], kx[None, :])
    acf = np.exp(-lag / decorrelation_cells)
    spectrum = np.clip(np.fft.rfft2(acf).real, 0.0, None)
    noise = rng.standard_normal((my, mx))
    field = np.fft.irfft2(np.fft.rfft2(noise) * np.sqrt(spectrum), s=(my, mx))
    return field[:ny, :nx]
