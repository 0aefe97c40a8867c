"""The radio channel scenarios talk through: positions and powers in, what receivers hear out.

Received power (notes 2.5): P_r = P_tx + G_t + G_r - PL(d) - L_foliage - X_shadow + 10 log10|h|^2.
The path loss is log-distance over the 3-D distance between effective antennas, or two-ray
over the ground distance with effective heights (antenna + terrain). Shadowing is read from
one :class:`ShadowingMap` drawn at construction, so a spot stays good or bad. Fading of each
wanted link is a :class:`FadingProcess` state kept per link id, so it is correlated across
calls (one call = one slot). Interferers get independent Rayleigh fading each slot (no
memory): they are other robots' transmissions of varying timing and position, and their
exact fading history does not matter to the receiver. Every random draw comes from the one
generator given at construction, in a fixed order, so a seed fixes every measurement.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

from fungus_world.radio.averaged import AveragedSweep, averaged_success
from fungus_world.radio.config import RadioConfig
from fungus_world.radio.fading import FadingProcess, rayleigh_power, slot_correlation
from fungus_world.radio.foliage import weissberger_loss_db
from fungus_world.radio.grid import RegularGrid
from fungus_world.radio.pathloss import log_distance_loss_db, two_ray_loss_db
from fungus_world.radio.phy import (
    ber,
    ebn0_from_sinr,
    packet_success_probability,
    rssi_dbm_of_mw,
    sinr_db,
    sinr_db_of_mw,
)
from fungus_world.radio.shadowing import ShadowingMap
from fungus_world.radio.units import db_to_linear, dbm_to_mw, linear_to_db, mw_to_dbm

TerrainHeight = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""Terrain height (m) at metre coordinates (x, y), arrays of one shape."""

FoliageDepth = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""Canopy depth (m) crossed by each path, from tx positions (n, 2) to rx positions (n, 2)."""

_SQRT2 = np.sqrt(2.0)
_KNOWN_ID_SETS = 4096
"""Most link-id tuples a channel keeps the fading indices of (a world has a few)."""
_KEPT_POINTS = 1 << 16
"""Most points a channel keeps the heights and shadowing of (a 10 x 10 field's robots
stand on 8100)."""


@dataclass(frozen=True)
class LinkMeasurement:
    """What each of k receivers measured in one slot; every field has shape (k,)."""

    signal_dbm: np.ndarray
    interference_dbm: np.ndarray
    noise_dbm: np.ndarray
    rssi_dbm: np.ndarray
    sinr_db: np.ndarray
    ber: np.ndarray
    success_probability: np.ndarray
    delivered: np.ndarray
    delivered_bits: np.ndarray
    distance_m: np.ndarray
    large_scale_loss_db: np.ndarray
    fading_db: np.ndarray

    def __len__(self) -> int:
        return int(self.signal_dbm.shape[0])


@dataclass(frozen=True)
class SlotChannel:
    """One slot's channel on k links, drawn before the powers are chosen.

    ``gain_db[i]`` is link i's gain from its transmitter's power to its receiver's
    received power (antennas, large-scale loss, this slot's fading), and
    ``interferer_gain_db[i, j]`` interferer j's to receiver i (-inf where it does not
    reach). ``uniforms`` decide delivery: a packet is delivered when its uniform lies
    below its success probability.
    """

    config: RadioConfig
    large_scale_loss_db: np.ndarray
    fading_db: np.ndarray
    interferer_loss_db: np.ndarray
    """(k, m) large-scale loss from each interferer to each receiver (dB)."""
    interferer_fading_db: np.ndarray
    interferer_reach: np.ndarray | None
    """(k, m) True where interferer j reaches receiver i; None: all."""
    uniforms: np.ndarray
    distance_m: np.ndarray

    @property
    def noise_dbm(self) -> float:
        return self.config.noise_floor_dbm

    @property
    def gain_db(self) -> np.ndarray:
        """(k,) gain from each transmitter's power to its received power (dB)."""
        return 2.0 * self.config.antenna_gain_dbi - self.large_scale_loss_db + self.fading_db

    @property
    def interferer_gain_db(self) -> np.ndarray:
        """(k, m) gain from each interferer's power to each receiver (dB; -inf: no reach)."""
        return self._interference_dbm(np.zeros(self.interferer_loss_db.shape[1]))

    @property
    def averaged(self) -> bool:
        """Whether the slot's packets meet the fading distribution (``slot_fading``)."""
        return self.config.slot_fading == "average"

    def _signal_dbm(self, tx_power_dbm: ArrayLike, faded: bool = True) -> np.ndarray:
        p = np.asarray(tx_power_dbm, dtype=float)
        if not faded:
            return p + 2.0 * self.config.antenna_gain_dbi - self.large_scale_loss_db
        return p + 2.0 * self.config.antenna_gain_dbi - self.large_scale_loss_db + self.fading_db

    def sinr_db(self, tx_power_dbm: ArrayLike, interferer_power_dbm: ArrayLike | None = None):
        """SINR (dB) of each link at these powers (the slot's mean powers when averaged);
        ``tx_power_dbm`` may carry leading axes (e.g. one row per candidate power level)
        that broadcast against (k,)."""
        faded = not self.averaged
        signal = self._signal_dbm(tx_power_dbm, faded)
        interference = self._interference_dbm(interferer_power_dbm, faded)
        return sinr_db(signal, interference, self.noise_dbm)

    def success_probability(self, sinr: ArrayLike) -> np.ndarray:
        """Packet success probability of a packet received at ``sinr`` dB (one fade)."""
        cfg = self.config
        ebn0 = ebn0_from_sinr(db_to_linear(sinr), cfg.bandwidth_hz, cfg.bit_rate_bps)
        return packet_success_probability(ber(cfg.modulation, ebn0), cfg.packet_bits)

    def success(
        self, tx_power_dbm: ArrayLike, interferer_power_dbm: ArrayLike | None = None
    ) -> np.ndarray:
        """Each link's packet success probability at these powers: at the slot's drawn
        fading, or averaged over the fading (``slot_fading="average"``).
        ``tx_power_dbm`` may carry leading axes that broadcast against (k,)."""
        if not self.averaged:
            return self.success_probability(self.sinr_db(tx_power_dbm, interferer_power_dbm))
        signal = self._signal_dbm(tx_power_dbm, faded=False)
        interference = self._interference_dbm(interferer_power_dbm, faded=False)
        return averaged_success(self.config, signal, interference, self.noise_dbm)

    def success_sweep(self, tx_power_dbm: ArrayLike) -> Callable[[ArrayLike], np.ndarray]:
        """``f`` with ``f(q)`` equal to ``success(tx_power_dbm, q)``, for many ``q`` at the
        same ``tx_power_dbm`` (a power-control iteration): averaged over the fading, the
        signal's part is computed once."""
        if not self.averaged:
            return lambda interferer_power_dbm: self.success(tx_power_dbm, interferer_power_dbm)
        signal = self._signal_dbm(tx_power_dbm, faded=False)
        sweep = AveragedSweep(self.config, signal, self.noise_dbm)
        return lambda interferer_power_dbm: sweep(
            self._interference_dbm(interferer_power_dbm, faded=False)
        )

    def success_by_level(
        self, tx_power_dbm: ArrayLike, levels_dbm: ArrayLike
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """For a power-control iteration whose interferers each send at one of
        ``levels_dbm`` (n,): ``(table, heard)``, ``table[..., l, i]`` being link i's
        success at ``tx_power_dbm`` (..., k) when the one interferer it hears sends at
        ``levels_dbm[l]`` (the number :meth:`success` gives it then) and ``heard``
        (k, m) which interferer each link hears; None unless the slot is averaged over
        the fading and every link hears at most one interferer, the same at every level."""
        m = self.interferer_loss_db.shape[1]
        if not self.averaged or not m:
            return None
        levels = np.asarray(levels_dbm, dtype=float)
        interference = self._interference_dbm(
            np.broadcast_to(levels[:, None], (len(levels), m)), faded=False
        )  # (n, k, m)
        signal = self._signal_dbm(tx_power_dbm, faded=False)
        table = AveragedSweep(self.config, signal, self.noise_dbm).against_each(interference)
        if table is None:
            return None
        return table, np.isfinite(interference[0])

    def _interference_dbm(self, power_dbm: ArrayLike | None, faded: bool = True) -> np.ndarray:
        """Received power (k, m) of each interferer at each receiver; -inf where it does
        not reach. Powers (..., m) with leading axes give (..., k, m)."""
        k, m = self.interferer_loss_db.shape
        if m == 0:
            return np.full((k, 0), -np.inf)
        if power_dbm is None:
            raise ValueError("interferer_power_dbm is required with interferers")
        p = np.asarray(power_dbm, dtype=float)
        if p.shape[-1:] != (m,):
            p = np.broadcast_to(p, (m,))
        antennas = 2.0 * self.config.antenna_gain_dbi
        p = p[..., None, :]  # leading axes (powers (..., m)) come first: (..., k, m)
        if faded:
            received = p + antennas - self.interferer_loss_db + self.interferer_fading_db
        else:
            received = p + antennas - self.interferer_loss_db
        if self.interferer_reach is not None:
            received = np.where(self.interferer_reach, received, -np.inf)
        return received

    def measure(
        self, tx_power_dbm: ArrayLike, interferer_power_dbm: ArrayLike | None = None
    ) -> LinkMeasurement:
        """What the k receivers hear with these transmit and interferer powers: with
        ``slot_fading="average"`` the slot's mean powers, and the success averaged over
        the fading."""
        cfg = self.config
        k = self.large_scale_loss_db.shape[0]
        p_tx = np.asarray(tx_power_dbm, dtype=float)
        if p_tx.shape != (k,) and p_tx.ndim:  # one power for all: the sums broadcast it
            p_tx = np.broadcast_to(p_tx, (k,))
        faded = not self.averaged
        noise_dbm = cfg.noise_floor_dbm
        signal = self._signal_dbm(p_tx, faded)
        interference = self._interference_dbm(interferer_power_dbm, faded)
        noise = np.full(k, noise_dbm)
        # each power in mW once: the SINR, the RSSI and the interference total share them
        signal_mw, noise_mw = dbm_to_mw(signal), _noise_mw(noise_dbm, k)
        interference_mw = np.add.reduce(dbm_to_mw(interference), axis=-1)
        sinr = sinr_db_of_mw(signal_mw, interference_mw, noise_mw)
        ebn0 = ebn0_from_sinr(db_to_linear(sinr), cfg.bandwidth_hz, cfg.bit_rate_bps)
        bit_error = ber(cfg.modulation, ebn0)
        if faded:
            success = packet_success_probability(bit_error, cfg.packet_bits)
        else:
            success = averaged_success(cfg, signal, interference, noise_dbm)
        delivered = self.uniforms < success
        return LinkMeasurement(
            signal_dbm=signal,
            interference_dbm=mw_to_dbm(interference_mw),
            noise_dbm=noise,
            rssi_dbm=rssi_dbm_of_mw(signal_mw, interference_mw, noise_mw),
            sinr_db=sinr,
            ber=bit_error,
            success_probability=success,
            delivered=delivered,
            delivered_bits=np.where(delivered, cfg.packet_bits, 0),
            distance_m=self.distance_m,
            large_scale_loss_db=self.large_scale_loss_db,
            fading_db=self.fading_db,
        )


@lru_cache(maxsize=64)
def _noise_mw(noise_dbm: float, k: int) -> np.ndarray:
    """(k,) noise powers in mW, dbm_to_mw of the noise floor, kept (read-only)."""
    mw = dbm_to_mw(np.full(k, noise_dbm))
    mw.setflags(write=False)
    return mw


@lru_cache(maxsize=64)
def _sender_receiver_index(k: int) -> tuple[np.ndarray, np.ndarray]:
    """(k, k) indices of sender j and receiver i (the points after the k senders) at
    [i, j]: a slot's interference matrix over its 2k points."""
    ends = np.arange(k)
    senders = np.broadcast_to(ends[None, :], (k, k)).copy()
    receivers = np.broadcast_to(k + ends[:, None], (k, k)).copy()
    senders.setflags(write=False)
    receivers.setflags(write=False)
    return senders, receivers


@lru_cache(maxsize=64)
def _link_index(k: int, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Sender and receiver indices, over a slot's points (k senders, their k receivers,
    m interferers), of the k wanted paths and then the (k, m) interferer paths, flat."""
    links = np.arange(k)
    senders = np.concatenate([links, 2 * k + np.tile(np.arange(m), k)])
    receivers = np.concatenate([k + links, k + np.repeat(links, m)])
    senders.setflags(write=False)
    receivers.setflags(write=False)
    return senders, receivers


def _positions(xy: ArrayLike, name: str) -> np.ndarray:
    if isinstance(xy, np.ndarray) and xy.ndim == 2 and xy.shape[1] == 2 and xy.dtype == float:
        return xy
    arr = np.atleast_2d(np.asarray(xy, dtype=float))
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"{name} must have shape (n, 2) in metres, got {np.shape(xy)}")
    return arr


class RadioChannel:
    """OFDM radio channel over a ``width_m`` x ``height_m`` area.

    Args:
        config: physical-layer parameters.
        width_m, height_m: the area the shadowing map covers (x in [0, width], y in [0, height]).
        rng: the one source of randomness (shadowing map, fading, packet delivery).
        terrain: heights (m) as a callable ``(x, y) -> z`` or an array ``[row = y, col = x]`` of
            cell-centre values over the area. Heights count from the reflecting plane: an
            array is shifted so its lowest cell is 0, a callable's negative values are
            clipped to 0. The effective antenna height is antenna height + terrain height.
        foliage_depth: canopy depth (m) crossed by each path; used when
            ``config.foliage_enabled``. Without it the depth is ``foliage_density`` times the
            ground distance.
    """

    def __init__(
        self,
        config: RadioConfig,
        width_m: float,
        height_m: float,
        rng: np.random.Generator,
        terrain: TerrainHeight | ArrayLike | None = None,
        foliage_depth: FoliageDepth | None = None,
    ) -> None:
        if foliage_depth is not None and not config.foliage_enabled:
            raise ValueError("foliage_depth was given but config.foliage_enabled is False")
        self.config = config
        self.width_m = float(width_m)
        self.height_m = float(height_m)
        self.rng = rng
        self._terrain = self._terrain_function(terrain)
        self._foliage_depth = foliage_depth
        self.shadowing = ShadowingMap(
            width_m,
            height_m,
            config.shadowing_sigma_db,
            config.shadowing_decorrelation_m,
            config.shadowing_resolution_m,
            rng,
        )
        self.fading = FadingProcess(config.fading_model, config.rician_k_db, rng)
        self._link_index: dict[Hashable, int] = {}
        self._known_ids: dict[tuple, tuple[np.ndarray, None]] = {}
        """Link-id tuples seen in full -> their fading indices (all known)."""
        self._correlations: dict[tuple[float, float], np.ndarray] = {}
        self._points: dict[complex, complex] = {}
        """x + iy -> effective height + i shadowing of points :meth:`pair_loss_db` read."""

    def _terrain_function(self, terrain: TerrainHeight | ArrayLike | None) -> TerrainHeight:
        if terrain is None:
            return lambda x, y: np.zeros(np.broadcast(x, y).shape)
        if callable(terrain):
            return lambda x, y: np.maximum(np.asarray(terrain(x, y), dtype=float), 0.0)
        values = np.asarray(terrain, dtype=float)
        grid = RegularGrid.cell_centred(values - values.min(), self.width_m, self.height_m)
        return grid.sample

    # --- geometry and large-scale loss --------------------------------------------------------
    def terrain_height_m(self, xy: ArrayLike) -> np.ndarray:
        """Terrain height above the reflecting plane at positions (..., 2)."""
        xy = np.asarray(xy, dtype=float)
        return self._terrain(xy[..., 0], xy[..., 1])

    def effective_height_m(self, xy: ArrayLike) -> np.ndarray:
        """Antenna height plus terrain height at positions (..., 2)."""
        return self.config.antenna_height_m + self.terrain_height_m(xy)

    def large_scale_loss_db(self, tx_xy: ArrayLike, rx_xy: ArrayLike) -> np.ndarray:
        """Path loss + foliage + shadowing (dB) between broadcastable position arrays (..., 2)."""
        cfg = self.config
        tx = np.asarray(tx_xy, dtype=float)
        rx = np.asarray(rx_xy, dtype=float)
        if tx.shape != rx.shape:
            tx, rx = np.broadcast_arrays(tx, rx)
        ends = np.stack([tx, rx])  # both ends read off the terrain in one pass
        h_t, h_r = cfg.antenna_height_m + self._terrain(ends[..., 0], ends[..., 1])
        return self._path_loss_db(tx, rx, h_t, h_r) + self._shadowing_db(tx, rx)

    def pair_loss_db(self, points: ArrayLike, tx_index: ArrayLike, rx_index: ArrayLike):
        """:meth:`large_scale_loss_db` from ``points[tx_index]`` to ``points[rx_index]``
        (broadcastable index arrays; points (n, 2)): the same numbers, each point's
        effective height and shadowing read once and kept for points seen before (a
        slot's robots among themselves, where most robots stand where they stood)."""
        points = _positions(points, "points")
        height, shadow = self._point_values(points)
        ti, ri = np.asarray(tx_index), np.asarray(rx_index)
        if ti.shape != ri.shape:
            ti, ri = np.broadcast_arrays(ti, ri)
        loss = self._path_loss_db(points[ti], points[ri], height[ti], height[ri])
        return loss + self._shadowing_of(shadow[ti], shadow[ri])

    def remember_points(self, points: ArrayLike) -> None:
        """Read and keep the effective height and shadowing of ``points`` (n, 2) in one
        pass (the spots a world's robots can stand on) for :meth:`pair_loss_db`."""
        self._point_values(_positions(points, "points"))

    def _point_values(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(n,) effective heights and (n,) shadowing (dB) at ``points`` (n, 2), kept per
        point."""
        memo = self._points
        if len(memo) > _KEPT_POINTS:
            memo.clear()
        # a point's (x, y) as the bits of one complex number, its (height, shadowing) too:
        # keys and values the garbage collector need not track
        keys = np.ascontiguousarray(points).view(np.complex128).reshape(-1).tolist()
        values = [memo.get(key) for key in keys]
        missing = [j for j, value in enumerate(values) if value is None]
        if missing:
            at = points[missing]
            read = np.empty((len(missing), 2))
            read[:, 0] = self.config.antenna_height_m + self._terrain(at[:, 0], at[:, 1])
            read[:, 1] = self.shadowing.value_db(at[:, 0], at[:, 1])
            read_values = read.view(np.complex128).reshape(-1).tolist()
            for j, value in zip(missing, read_values, strict=True):
                values[j] = memo[keys[j]] = value
        table = np.array(values, dtype=np.complex128)
        return table.real, table.imag

    def _path_loss_db(
        self, tx: np.ndarray, rx: np.ndarray, h_t: np.ndarray, h_r: np.ndarray
    ) -> np.ndarray:
        """Path loss + foliage (dB) between positions of one shape (..., 2) whose antennas
        stand ``h_t`` and ``h_r`` above the reflecting plane."""
        cfg = self.config
        delta = rx - tx
        ground = np.hypot(delta[..., 0], delta[..., 1])
        if cfg.path_loss_model == "two_ray":
            loss = two_ray_loss_db(
                np.maximum(ground, cfg.min_distance_m),
                cfg.carrier_frequency_hz,
                h_t,
                h_r,
                cfg.two_ray_null_floor_db,
            )
        else:
            d3 = np.maximum(np.hypot(ground, h_r - h_t), cfg.min_distance_m)
            loss = log_distance_loss_db(
                d3, cfg.carrier_frequency_hz, cfg.path_loss_exponent, cfg.reference_distance_m
            )
        if cfg.foliage_enabled:
            loss = loss + weissberger_loss_db(self._depth(tx, rx, ground), cfg.carrier_frequency_hz)
        return loss

    def _depth(self, tx: np.ndarray, rx: np.ndarray, ground: np.ndarray) -> np.ndarray:
        if self._foliage_depth is None:
            return self.config.foliage_density * ground
        depth = self._foliage_depth(tx.reshape(-1, 2), rx.reshape(-1, 2))
        return np.asarray(depth, dtype=float).reshape(ground.shape)

    def _shadowing_db(self, tx: np.ndarray, rx: np.ndarray) -> np.ndarray:
        if self.config.shadowing_ends == "receiver":
            return self.shadowing.value_db(rx[..., 0], rx[..., 1])
        both = np.stack([tx, rx])
        at_tx, at_rx = self.shadowing.value_db(both[..., 0], both[..., 1])
        return self._shadowing_of(at_tx, at_rx)

    def _shadowing_of(self, at_tx: np.ndarray, at_rx: np.ndarray) -> np.ndarray:
        """A path's shadowing from the map's values at its two ends."""
        if self.config.shadowing_ends == "receiver":
            return at_rx
        return (at_tx + at_rx) / _SQRT2

    def mean_received_power_dbm(
        self, tx_xy: ArrayLike, rx_xy: ArrayLike, tx_power_dbm: ArrayLike
    ) -> np.ndarray:
        """Received power without small-scale fading (its mean power is 1)."""
        gains = 2.0 * self.config.antenna_gain_dbi
        return (
            np.asarray(tx_power_dbm, dtype=float) + gains - self.large_scale_loss_db(tx_xy, rx_xy)
        )

    # --- per-link fading state ----------------------------------------------------------------
    def _correlation(self, speed_mps: ArrayLike, dt_s: ArrayLike) -> np.ndarray:
        """:func:`slot_correlation` at the carrier, kept per scalar (speed, dt): a world
        asks the same every slot."""
        scalars = isinstance(speed_mps, float | int) and isinstance(dt_s, float | int)
        if not scalars and (np.ndim(speed_mps) or np.ndim(dt_s)):
            return slot_correlation(speed_mps, self.config.carrier_frequency_hz, dt_s)
        key = (float(speed_mps), float(dt_s))
        rho = self._correlations.get(key)
        if rho is None:
            rho = slot_correlation(speed_mps, self.config.carrier_frequency_hz, dt_s)
            rho.setflags(write=False)
            if len(self._correlations) >= 4096:  # a host varying the speed: bounded
                self._correlations.clear()
            self._correlations[key] = rho
        return rho

    def _fading_indices(self, link_ids: Sequence[Hashable]) -> tuple[np.ndarray, np.ndarray | None]:
        """Fading indices of ``link_ids`` and a mask of those seen before (new ones are
        added), None where all were; a set of ids seen before in full is answered from
        :attr:`_known_ids`."""
        key = tuple(link_ids)
        try:
            return self._known_ids[key]
        except (KeyError, TypeError):  # new, or an id that is hashable only alone
            pass
        if len(set(link_ids)) != len(link_ids):
            raise ValueError("link_ids must be distinct within one measurement")
        known = np.array([lid in self._link_index for lid in link_ids], dtype=bool)
        new = [lid for lid, seen in zip(link_ids, known, strict=True) if not seen]
        for offset, lid in enumerate(new):
            self._link_index[lid] = self.fading.n_links + offset
        self.fading.add_links(len(new))
        idx = np.array([self._link_index[lid] for lid in link_ids], dtype=int)
        if not known.all():
            return idx, known
        if len(self._known_ids) < _KNOWN_ID_SETS:
            idx.setflags(write=False)
            self._known_ids[key] = idx, None
        return idx, None

    def forget_links(self) -> None:
        """Drop all fading states (e.g. at a new episode); the shadowing map is kept."""
        cfg = self.config
        self.fading = FadingProcess(cfg.fading_model, cfg.rician_k_db, self.rng)
        self._link_index.clear()
        self._known_ids = {}

    # --- one slot -------------------------------------------------------------------------
    def measure(
        self,
        tx_positions: ArrayLike,
        rx_positions: ArrayLike,
        tx_power_dbm: ArrayLike,
        interferer_positions: ArrayLike | None = None,
        interferer_power_dbm: ArrayLike | None = None,
        *,
        link_ids: Sequence[Hashable] | None = None,
        interference_mask: ArrayLike | None = None,
        speed_mps: ArrayLike | None = None,
        dt_s: float | None = None,
    ) -> LinkMeasurement:
        """One slot on k links (tx i -> rx i) with m interferers heard by every receiver.

        Args:
            tx_positions, rx_positions: (k, 2) metres.
            tx_power_dbm: (k,) or scalar; -inf means silent.
            interferer_positions, interferer_power_dbm: (m, 2) and (m,) or scalar.
            link_ids: a hashable id per link whose fading state carries over between calls;
                default 0..k-1.
            interference_mask: (k, m) bool, True where interferer j reaches receiver i (set
                False for a link's own transmitter when all robots are listed); default all.
            speed_mps: relative speed per link for the Doppler; default the robot speed.
            dt_s: time since the previous slot; default the slot duration.

        The same as :meth:`draw_slot` followed by :meth:`SlotChannel.measure`.
        """
        if interferer_positions is not None and np.size(interferer_positions) != 0:
            if interferer_power_dbm is None:
                raise ValueError("interferer_power_dbm is required with interferer_positions")
        slot = self.draw_slot(
            tx_positions,
            rx_positions,
            interferer_positions,
            link_ids=link_ids,
            interference_mask=interference_mask,
            speed_mps=speed_mps,
            dt_s=dt_s,
        )
        return slot.measure(tx_power_dbm, interferer_power_dbm)

    def draw_slot(
        self,
        tx_positions: ArrayLike,
        rx_positions: ArrayLike,
        interferer_positions: ArrayLike | None = None,
        *,
        link_ids: Sequence[Hashable] | None = None,
        interference_mask: ArrayLike | None = None,
        speed_mps: ArrayLike | None = None,
        dt_s: float | None = None,
    ) -> SlotChannel:
        """Draw one slot's channel on k links without choosing their powers yet: the
        wanted links' fading (advanced one slot), the interferers' fading and the
        uniform numbers that decide delivery. Whoever knows the slot's true channel (an
        oracle) can read it before the powers are chosen; :meth:`SlotChannel.measure`
        then gives what the receivers hear at the chosen powers. The draws come in the
        same order as ever, whatever the powers."""
        cfg = self.config
        tx = _positions(tx_positions, "tx_positions")
        rx = _positions(rx_positions, "rx_positions")
        k = tx.shape[0]
        if rx.shape[0] != k:
            raise ValueError("tx_positions and rx_positions must have the same number of rows")
        ids = list(range(k)) if link_ids is None else list(link_ids)
        if len(ids) != k:
            raise ValueError("link_ids must have one id per link")

        idx, known = self._fading_indices(ids)
        speed = cfg.robot_speed_mps if speed_mps is None else speed_mps
        dt = cfg.slot_duration_s if dt_s is None else dt_s
        rho = self._correlation(speed, dt)
        if known is None:
            self.fading.advance(rho, idx)  # it broadcasts rho over the links itself
        else:
            self.fading.advance(np.broadcast_to(rho, (k,))[known], idx[known])
        fading_db = linear_to_db(self.fading.power(idx))
        if interferer_positions is tx_positions and k:
            # the senders interfere at every receiver (a slot's links among robots): one
            # matrix over the slot's points, the wanted paths on its diagonal (the same
            # numbers as on their own)
            loss = self.pair_loss_db(np.concatenate([tx, rx]), *_sender_receiver_index(k))
            large_scale = loss.diagonal().copy()
        elif k:
            # the wanted paths and the interferers' in one pass over the slot's points,
            # each point's height and shadowing kept (the same numbers as on their own)
            m = 0 if interferer_positions is None else int(np.size(interferer_positions)) // 2
            src = _positions(interferer_positions, "interferer_positions") if m else tx[:0]
            both = self.pair_loss_db(np.concatenate([tx, rx, src]), *_link_index(k, len(src)))
            large_scale = both[:k]
            loss = both[k:].reshape(k, len(src)) if m else None
        else:
            loss = None
            large_scale = self.large_scale_loss_db(tx, rx)
        loss, fading, reach = self._interferers(rx, interferer_positions, interference_mask, loss)
        uniforms = self.rng.random(k)
        return SlotChannel(
            config=cfg,
            large_scale_loss_db=large_scale,
            fading_db=fading_db,
            interferer_loss_db=loss,
            interferer_fading_db=fading,
            interferer_reach=reach,
            uniforms=uniforms,
            distance_m=np.hypot(rx[:, 0] - tx[:, 0], rx[:, 1] - tx[:, 1]),
        )

    def _interferers(
        self,
        rx: np.ndarray,
        positions: ArrayLike | None,
        mask: ArrayLike | None,
        loss: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Large-scale loss (k, m) (``loss`` when the caller has it) and this slot's
        fading (k, m) from each interferer to each receiver, and where it reaches (None:
        everywhere)."""
        k = rx.shape[0]
        if positions is None or np.size(positions) == 0:
            return np.zeros((k, 0)), np.zeros((k, 0)), None
        src = _positions(positions, "interferer_positions")
        m = src.shape[0]
        if loss is None:
            loss = self.large_scale_loss_db(src[None, :, :], rx[:, None, :])
        if self.config.fading_model == "none":
            fading_db = np.zeros((k, m))
        else:
            fading_db = linear_to_db(rayleigh_power(self.rng, (k, m)))
        reach = None if mask is None else np.broadcast_to(np.asarray(mask, dtype=bool), (k, m))
        return loss, fading_db, reach
