"""The link's channel for S seeds at once, slot by slot along a seed axis.

Each seed keeps its own :class:`~fungus_world.radio.RadioChannel` (its shadowing map, its
generator) and its own traffic generator; :class:`SeedChannel` steps all of them as one
set of arrays. Per slot every seed's generators are drawn in the order and sizes of
:meth:`LinkScenario.slot_measurement` (traffic: activity, levels; channel: the link's
fading innovation, the interferers' fading, the delivery uniform), so the draws do not
depend on the powers and a slot is drawn before its level is chosen (the oracle reads
it, as its rehearsal did). Every value is then the element-wise expression the single
channel evaluates, with a seed axis in front, so each seed's reading is bit for bit its
own run's (``tests/fungus_world/test_link_seeds.py``).

The large-scale loss is :meth:`RadioChannel.large_scale_loss_db` itself, run on
positions with a seed axis in front and a shadowing map per seed
(:class:`SeedShadowing`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fungus_world.radio import RadioChannel
from fungus_world.radio.fading import slot_correlation
from fungus_world.radio.phy import (
    ber,
    ebn0_from_sinr,
    packet_success_probability,
    rssi_dbm,
    sinr_db,
)
from fungus_world.radio.units import db_to_linear, dbm_to_mw, linear_to_db, mw_to_dbm


class SeedShadowing:
    """S shadowing maps of one shape, read per seed by the bilinear rule of
    :meth:`~fungus_world.radio.grid.RegularGrid.sample` (axis 0 of the positions: the
    seed)."""

    def __init__(self, channels: Sequence[RadioChannel]) -> None:
        grids = [channel.shadowing.grid for channel in channels]
        first = grids[0]
        for grid in grids[1:]:
            same = (grid.x0, grid.y0, grid.dx, grid.dy) == (first.x0, first.y0, first.dx, first.dy)
            if not same or grid.values.shape != first.values.shape:
                raise ValueError("the seeds' shadowing maps differ in their grids")
        self.values = np.stack([grid.values for grid in grids])
        self.grid = first

    def value_db(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Shadowing loss (dB) at (x, y), both of shape (S, ...): seed s reads its map."""
        _, ny, nx = self.values.shape
        ix, iy, ix1, iy1, tx, ty = self.grid.cells(x, y, nx, ny)
        seed = np.arange(len(self.values)).reshape((-1,) + (1,) * (ix.ndim - 1))
        v = self.values
        top = v[seed, iy, ix] * (1.0 - tx) + v[seed, iy, ix1] * tx
        bottom = v[seed, iy1, ix] * (1.0 - tx) + v[seed, iy1, ix1] * tx
        return top * (1.0 - ty) + bottom * ty


class _SeedAxisLoss(RadioChannel):
    """:meth:`RadioChannel.large_scale_loss_db` over positions with a leading seed axis:
    the channel's own expression, the shadowing read from each seed's map. Only the
    large-scale loss is used; nothing here draws."""

    def __init__(self, channel: RadioChannel, shadowing: SeedShadowing) -> None:  # noqa: D107
        self.config = channel.config
        self.width_m, self.height_m = channel.width_m, channel.height_m
        self._terrain = channel._terrain
        self._foliage_depth = channel._foliage_depth
        self.shadowing = shadowing  # type: ignore[assignment]

    def _shadowing_db(self, tx: np.ndarray, rx: np.ndarray) -> np.ndarray:
        if self.config.shadowing_ends == "receiver":
            return self.shadowing.value_db(rx[..., 0], rx[..., 1])
        at_tx = self.shadowing.value_db(tx[..., 0], tx[..., 1])
        at_rx = self.shadowing.value_db(rx[..., 0], rx[..., 1])
        return (at_tx + at_rx) / np.sqrt(2.0)


@dataclass
class SlotDraws:
    """One slot's random numbers of every seed: the interferers' activity and levels
    (traffic), the link's fading after its step, the interferers' fading powers and the
    delivery uniforms (channel)."""

    active: np.ndarray  # (S, K) bool
    levels: np.ndarray  # (S, K) int
    fading_db: np.ndarray  # (S,)
    interferer_fading: np.ndarray  # (S, K) |h|^2
    uniforms: np.ndarray  # (S,)


@dataclass
class SlotReading:
    """What each seed's receiver B measured in the slot, as the single channel's
    :class:`~fungus_world.radio.channel.LinkMeasurement` of its one link."""

    rssi_dbm: np.ndarray
    sinr_db: np.ndarray
    success_probability: np.ndarray
    delivered: np.ndarray
    large_scale_loss_db: np.ndarray
    fading_db: np.ndarray
    interference_dbm: np.ndarray  # total, dBm
    noise_dbm: float


class SeedChannel:
    """The channels and traffic of S seeds of one link config (see the module)."""

    def __init__(
        self,
        channels: Sequence[RadioChannel],
        traffic: Sequence[np.random.Generator],
        *,
        interferers: int,
        activity: float,
        power_levels: int,
        slot_s: float,
    ) -> None:
        self.channels = list(channels)
        self.traffic = list(traffic)
        self.n_seeds = len(self.channels)
        self.radio = self.channels[0].config
        self.k = int(interferers)
        self.activity = activity
        self.power_levels = int(power_levels)
        self._loss = _SeedAxisLoss(self.channels[0], SeedShadowing(self.channels))
        self.power_dbm = np.asarray(
            self.radio.tx_power_dbm(np.arange(self.power_levels + 1)), dtype=float
        )  # the dBm of every level, as tx_power_dbm computes each
        radio = self.radio
        rho = slot_correlation(radio.robot_speed_mps, radio.carrier_frequency_hz, slot_s)
        self._rho = np.clip(np.broadcast_to(np.asarray(rho, dtype=float), (1,)), -1.0, 1.0)
        self._innovation_gain = np.sqrt(1.0 - self._rho * self._rho)
        self._scatter = np.zeros(self.n_seeds, dtype=complex)
        self._los = np.ones(self.n_seeds, dtype=complex)
        self._model = radio.fading_model
        self._los_amplitude = 1.0
        self._scatter_amplitude = 0.0

    def take_fading(self) -> None:
        """Take each seed's link fading state from its channel (after the iteration's
        probe made the link): from here on the slots step it here."""
        for s, channel in enumerate(self.channels):
            fading = channel.fading
            index = channel._link_index["ab"]
            self._scatter[s] = fading._scatter[index]
            self._los[s] = fading._los[index]
        first = self.channels[0].fading
        self._los_amplitude = first._los_amplitude
        self._scatter_amplitude = first._scatter_amplitude

    def draw(self) -> SlotDraws:
        """Every seed's draws for the slot, and its link's fading stepped one slot."""
        s, k = self.n_seeds, self.k
        active = np.empty((s, k), bool)
        levels = np.empty((s, k), np.int64)
        normals = np.zeros((s, 2))
        exponentials = np.zeros((s, k))
        uniforms = np.empty(s)
        faded = self._model != "none"
        upper = self.power_levels + 1
        for i in range(s):
            traffic = self.traffic[i]
            active[i] = traffic.random(k) < self.activity
            levels[i] = traffic.integers(1, upper, k)
            rng = self.channels[i].rng
            if faded:
                normals[i] = rng.standard_normal((1, 2))[0]
                if k:
                    exponentials[i] = rng.exponential(1.0, size=(1, k))[0]
            uniforms[i] = rng.random(1)[0]
        if faded:
            z = normals * np.sqrt(0.5)
            innovation = z[:, 0] + 1j * z[:, 1]
            self._scatter = self._rho * self._scatter + self._innovation_gain * innovation
            h = self._los_amplitude * self._los + self._scatter_amplitude * self._scatter
            fading_db = linear_to_db(np.abs(h) ** 2)
        else:
            fading_db = linear_to_db(np.ones(s))
        return SlotDraws(active, levels, fading_db, exponentials, uniforms)

    def large_scale_loss_db(self, tx: np.ndarray, rx: np.ndarray) -> np.ndarray:
        """Path loss + foliage + shadowing of each seed's positions, (S, ..., 2)."""
        return self._loss.large_scale_loss_db(tx, rx)

    def measure(
        self,
        draws: SlotDraws,
        a: np.ndarray,
        b: np.ndarray,
        interferers: np.ndarray,
        level: np.ndarray,
        jam: np.ndarray | None = None,
    ) -> SlotReading:
        """The slot's reading of each seed at A's ``level`` (S,), with A at ``a`` (S, 2),
        B at ``b`` (S, 2) and the interferers at (S, K, 2); ``jam`` (S, K) replaces the
        traffic's levels (adaptive interferers)."""
        radio = self.radio
        s, k = self.n_seeds, self.k
        gains = 2.0 * radio.antenna_gain_dbi
        large_scale = self.large_scale_loss_db(a, b)
        signal = self.power_dbm[level] + gains - large_scale + draws.fading_db
        if k:
            active, levels = draws.active, draws.levels
            if jam is not None:
                active, levels = jam > 0, jam
            power = np.where(active, self.power_dbm[levels], -np.inf)
            loss = self.large_scale_loss_db(interferers[:, None, :, :], b[:, None, None, :])
            if self._model == "none":
                fading = np.zeros((s, 1, k))
            else:
                fading = linear_to_db(draws.interferer_fading[:, None, :])
            interference = power[:, None, :] + gains - loss + fading
        else:
            interference = np.full((s, 1, 0), -np.inf)
        interference = interference[:, 0, :]
        noise = np.full(s, radio.noise_floor_dbm)
        sinr = sinr_db(signal, interference, noise)
        ebn0 = ebn0_from_sinr(db_to_linear(sinr), radio.bandwidth_hz, radio.bit_rate_bps)
        success = packet_success_probability(ber(radio.modulation, ebn0), radio.packet_bits)
        return SlotReading(
            rssi_dbm=rssi_dbm(signal, interference, noise),
            sinr_db=sinr,
            success_probability=success,
            delivered=draws.uniforms < success,
            large_scale_loss_db=large_scale,
            fading_db=draws.fading_db,
            interference_dbm=mw_to_dbm(np.sum(dbm_to_mw(interference), axis=-1)),
            noise_dbm=radio.noise_floor_dbm,
        )
