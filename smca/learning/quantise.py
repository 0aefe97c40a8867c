"""Turning a continuous observation into the row of a Q-table."""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cached_property

import numpy as np
from pydantic import ConfigDict, Field, model_validator

from smca.finite import FiniteModel


class StateQuantiser(FiniteModel):
    """A regular grid over a box of observations: each dimension is clipped to
    ``[low, high]`` and cut into ``bins`` equal intervals; the state is the row-major
    flat index of the cell (the last dimension varies fastest).

    Discrete integer features are one bin per value: ``StateQuantiser.discrete([3, 4])``
    maps ``[2, 1]`` to ``2 * 4 + 1``.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    low: list[float] = Field(description="Lower edge per dimension; lower values are clipped.")
    high: list[float] = Field(description="Upper edge per dimension; higher values are clipped.")
    bins: list[int] = Field(description="Number of equal-width bins per dimension (>= 1).")

    @model_validator(mode="after")
    def _check(self) -> StateQuantiser:
        if not (len(self.low) == len(self.high) == len(self.bins)) or not self.bins:
            raise ValueError("low, high and bins need one entry per dimension, at least one")
        for dim, (lo, hi, n) in enumerate(zip(self.low, self.high, self.bins, strict=True)):
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"dimension {dim}: need finite low < high, got {lo}, {hi}")
            if n < 1:
                raise ValueError(f"dimension {dim}: bins must be >= 1, got {n}")
        return self

    @cached_property
    def _plan(self) -> tuple[tuple[float, float, float, int, int], ...]:
        """(low, high, bins per unit, bins, stride) per dimension, as plain Python
        numbers: for the few dimensions of a state a Python loop beats numpy's per-call
        overhead about 5x."""
        strides = [math.prod(self.bins[dim + 1 :]) for dim in range(len(self.bins))]
        return tuple(
            (lo, hi, n / (hi - lo), n, stride)
            for lo, hi, n, stride in zip(self.low, self.high, self.bins, strides, strict=True)
        )

    @classmethod
    def discrete(cls, sizes: Sequence[int]) -> StateQuantiser:
        """One bin per integer value ``0..size-1`` in each dimension."""
        return cls(low=[-0.5] * len(sizes), high=[n - 0.5 for n in sizes], bins=list(sizes))

    @property
    def n_dims(self) -> int:
        return len(self.bins)

    @property
    def n_states(self) -> int:
        """Number of cells, i.e. rows of a dense Q-table."""
        return math.prod(self.bins)

    def index(self, observation: np.ndarray | Sequence[float]) -> int:
        """The flat cell index of one observation of shape ``(n_dims,)``."""
        values = observation.tolist() if isinstance(observation, np.ndarray) else observation
        if len(values) != len(self.bins):
            raise ValueError(f"observation has {len(values)} values, quantiser {len(self.bins)}")
        flat = 0
        for x, (lo, hi, per_unit, n, stride) in zip(values, self._plan, strict=True):
            if lo < x < hi:  # the usual case first; a conditional is cheaper than min()
                cell = int((x - lo) * per_unit)
                flat += (cell if cell < n else n - 1) * stride
            elif x >= hi:
                flat += (n - 1) * stride
            elif not x <= lo:  # x <= lo is bin 0
                raise ValueError(f"observation {list(values)} contains NaN")
        return flat

    def indices(self, observations: np.ndarray) -> np.ndarray:
        """Flat cell indices of a batch of observations, shape ``(batch, n_dims)``."""
        obs = np.asarray(observations, dtype=np.float64)
        if obs.ndim != 2 or obs.shape[1] != len(self.bins):
            raise ValueError(f"expected shape (batch, {len(self.bins)}), got {obs.shape}")
        if np.isnan(obs).any():
            raise ValueError("observations contain NaN")
        low, high, per_unit, bins, strides = (
            np.asarray(column) for column in zip(*self._plan, strict=True)
        )
        scaled = (np.clip(obs, low, high) - low) * per_unit
        cells = np.minimum(np.floor(scaled).astype(np.int64), bins - 1)
        return cells @ strides.astype(np.int64)
