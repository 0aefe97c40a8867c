"""The field's oracle: what a policy that knew the channel could win over full power.

It is not a learner and learns nothing; it bounds (without proving optimality) what a
learner could win, so that an experiment can tell a field where learning can pay from
one where no policy can. It acts inside each slot with the world's own knowledge:

- **Power**: it knows the slot's true channel (this slot's fading and every
  interferer's), so it sends each transmission at the lowest level whose packet
  success probability reaches ``oracle.success`` (0.99), given the levels the others
  send at: starting from level 1 for all, each transmission is raised to its lowest
  delivering level against the others' interference until none changes (the minimal
  power vector of the classical power-control iteration). A transmission that cannot
  deliver at any level is sent at the level of most ``bits - lambda * energy`` (below):
  full power on a marginal link, level 1 on a hopeless one.
- **Repositioning** (the stream mode): it knows the shadowing map, the terrain and the
  foliage, i.e. every spot's mean channel. Every slot, each receiver that stays on its
  cell looks at every spot within reach; a spot's value per slot is the sum over the
  robot's links of ``bits - lambda * energy`` at the level the spot needs on its own mean
  channel (without the other links' interference, which changes over a stay), with
  ``lambda`` the bits per joule of a delivering full-power slot (a move is worth what
  its energy would buy at full power). It steps toward the best spot when
  ``stay * (value there - value here)`` exceeds ``lambda`` times the energy of the walk,
  ``stay`` being the slots it will stay: the work its cell still needs if it is working,
  the rest of the episode if it knows no work and waits, none if it is about to drive.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from fungus_world.field.config import FieldConfig
from fungus_world.field.links import first_step, path_length_m, reachable_offsets
from fungus_world.radio import (
    RadioConfig,
    SlotChannel,
    move_energy_j,
    slot_transmit_energy_j,
    transmit_energy_j,
)
from fungus_world.radio.phy import ber, ebn0_from_sinr, packet_success_probability
from fungus_world.radio.units import db_to_linear, dbm_to_mw, mw_to_dbm

if TYPE_CHECKING:
    from fungus_world.field.world import FieldWorld


def success_threshold_db(radio: RadioConfig, success: float) -> float:
    """The SINR (dB) at which a packet's success probability reaches ``success`` (the
    probability rises with the SINR), to 1e-6 dB."""
    low, high = -40.0, 60.0
    for _ in range(60):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if packet_success(radio, np.array(mid)) < success else (low, mid)
    return high


def lowest_delivering_levels(
    slot: SlotChannel,
    mask: np.ndarray,
    levels_dbm: np.ndarray,
    threshold_db: float,
    fallback: np.ndarray | None = None,
    max_rounds: int = 100,
) -> np.ndarray:
    """Index (into ``levels_dbm``, lowest power first) of each transmission's lowest
    level whose SINR reaches ``threshold_db`` against the interference of the others at
    their own levels (the minimal power vector, reached from below by the classical
    power-control iteration: levels only rise). A transmission that cannot reach it at
    any level takes the index maximising ``p * fallback[0] - fallback[1:]`` (``p`` its
    success probability at each level; ``fallback``: a slot's bits, then lambda times
    each level's energy), after which the others are found again from below; without
    ``fallback`` it sends at the highest level. ``mask[i, j]``: transmission j
    interferes at receiver i."""
    k = slot.large_scale_loss_db.shape[0]
    n = len(levels_dbm)
    cross = np.where(np.asarray(mask, dtype=bool), slot.interferer_gain_db, -np.inf)
    gain = slot.gain_db
    noise_mw = float(dbm_to_mw(slot.noise_dbm))

    def floor_dbm(chosen: np.ndarray) -> np.ndarray:
        received = levels_dbm[chosen][None, :] + cross
        return mw_to_dbm(dbm_to_mw(received).sum(axis=1) + noise_mw)

    def from_below(chosen: np.ndarray, fixed: np.ndarray) -> np.ndarray:
        for _ in range(max_rounds):
            need = threshold_db - gain + floor_dbm(chosen)  # transmit power needed (dBm)
            new = np.searchsorted(levels_dbm, need - 1e-9)
            new = np.where(fixed, chosen, np.maximum(np.minimum(new, n - 1), chosen))
            if np.array_equal(new, chosen):
                break
            chosen = new
        return chosen

    chosen = from_below(np.zeros(k, dtype=np.int64), np.zeros(k, dtype=bool))
    sinr = levels_dbm[chosen] + gain - floor_dbm(chosen)
    hopeless = sinr < threshold_db - 1e-9
    if fallback is None or not hopeless.any():
        return chosen
    all_sinr = levels_dbm[:, None] + gain[None, :] - floor_dbm(chosen)[None, :]
    value = slot.success_probability(all_sinr) * fallback[0] - fallback[1:, None]
    chosen = np.where(hopeless, value.argmax(axis=0), 0)
    return from_below(chosen, hopeless)


class FieldOracle:
    """The oracle arm's slot policy (:class:`~fungus_world.field.world.SlotPolicy`) for
    episodes of ``slots`` slots."""

    def __init__(self, config: FieldConfig, slots: int) -> None:
        self.config = cfg = config
        self.slots = int(slots)
        radio = cfg.radio
        self._levels = np.arange(1, cfg.power_levels + 1)
        self._levels_dbm = np.asarray(radio.tx_power_dbm(self._levels), dtype=float)
        if cfg.transmission == "packet":
            energy = slot_transmit_energy_j(radio, self._levels_dbm)
        else:
            energy = transmit_energy_j(
                self._levels_dbm, cfg.slot_s, radio.pa_efficiency, radio.circuit_power_w, cfg.slot_s
            )
        self._energy = np.asarray(energy, dtype=float)
        bits = cfg.radio.packet_bits if cfg.transmission == "packet" else cfg.bits_per_slot
        self._bits = float(bits)
        self.price = self._bits / float(self._energy[-1])
        """lambda: bits per joule of a delivering full-power slot."""
        self._offsets = reachable_offsets(cfg.reposition_m, cfg.reach_m)
        self._cache: dict[tuple, np.ndarray] = {}
        self._threshold = success_threshold_db(radio, cfg.oracle.success)

    # --- power --------------------------------------------------------------------------
    def levels(self, world: FieldWorld, slot: SlotChannel, mask: np.ndarray) -> np.ndarray:
        if not self.config.oracle.knows_fading:
            slot = replace(
                slot,
                fading_db=np.zeros_like(slot.fading_db),
                interferer_fading_db=np.zeros_like(slot.interferer_fading_db),
            )
        fallback = np.concatenate([[self._bits], self.price * self._energy])
        index = lowest_delivering_levels(slot, mask, self._levels_dbm, self._threshold, fallback)
        return self._levels[index]

    # --- repositioning ------------------------------------------------------------------
    def repositions(self, world: FieldWorld) -> np.ndarray:
        cfg = self.config
        out = np.zeros(cfg.n_robots, dtype=np.int64)
        if not cfg.oracle.repositions or cfg.transmission != "stream" or not world.links:
            return out
        slots_left = self.slots - world.cycle
        for robot in np.unique(world.link_receiver):
            stay = min(self._stay(world, int(robot)), slots_left)
            if stay <= 0:
                continue
            here = world.offsets[robot]
            value = self._spot_values(world, int(robot))
            now = value[self._offset_index(here)]
            walk = path_length_m(here[None, :], self._offsets, cfg.reposition_m)
            walk_energy = self._walk_energy(walk)
            gain = stay * (value - now) - self.price * walk_energy
            best = int(np.argmax(gain))
            if gain[best] > 1e-9 * self._bits:
                out[robot] = first_step(here, self._offsets[best])
        return out

    def _walk_energy(self, walk_m: np.ndarray) -> np.ndarray:
        """Motion energy of walks of these lengths (every step costs its own length)."""
        return np.asarray(move_energy_j(self.config.radio, walk_m), dtype=float)

    def _stay(self, world: FieldWorld, robot: int) -> int:
        """Slots the robot will stay on its cell, as the oracle foresees them."""
        if world.battery[robot] <= 0 or world.moved_last[robot]:
            return 0
        kind = int(world.kinds[robot])
        row, col = (int(v) for v in world.positions[robot])
        ready = world.ready_known(kind)
        if ready[row, col]:
            need = int(world.map.durations[kind, row, col]) - int(world.progress[kind, row, col])
            return max(need, 0)
        return self.slots if not ready.any() else 0  # waits for work, or drives to it

    def _offset_index(self, offset: np.ndarray) -> int:
        """Index of a lattice offset in the reachable offsets."""
        return int(np.argmin(np.abs(self._offsets - offset[None, :]).sum(axis=1)))

    def _spot_values(self, world: FieldWorld, robot: int) -> np.ndarray:
        """(n,) bits - lambda * energy per slot, over the robot's links, if its antenna
        stood at each offset from its cell's centre, on each spot's own mean channel (path
        loss, foliage, shadowing and noise; no fading, and no interference: the other
        links' powers and places change over a stay, and valued with them the walks
        chased noise and cost more than they won)."""
        centre = world.metres(world.positions[robot])
        antennas = world.antenna_xy()
        partners = []  # (partner robot, whether the robot receives from it)
        for link in world.links:
            if link.receiver == robot:
                partners.append((link.sender, True))
            elif link.sender == robot:
                partners.append((link.receiver, False))
        key = (robot, *centre, *(float(v) for p, _ in partners for v in antennas[p]))
        if key in self._cache:
            return self._cache[key]
        spots = centre[None, :] + self._offsets
        radio = self.config.radio
        full = float(self._levels_dbm[-1])
        snr_at_full = full + 2.0 * radio.antenna_gain_dbi - radio.noise_floor_dbm
        total = np.zeros(len(spots))
        for partner, receiving in partners:
            other = antennas[partner][None, :]
            if receiving:
                loss = world.channel.large_scale_loss_db(other, spots)
            else:
                loss = world.channel.large_scale_loss_db(spots, other)
            total += self._link_value(snr_at_full - loss, full)
        if len(self._cache) > 4096:
            self._cache.clear()
        self._cache[key] = total
        return total

    def _link_value(self, snr_full_db: np.ndarray, full_dbm: float) -> np.ndarray:
        """bits - lambda * energy of a slot on links of these mean SINRs at full power,
        sent at the lowest level that delivers (full power where none does)."""
        sinr = snr_full_db[None, :] + (self._levels_dbm - full_dbm)[:, None]  # (levels, n)
        success = packet_success(self.config.radio, sinr)
        ok = success >= self.config.oracle.success
        value = self._bits * success - self.price * self._energy[:, None]
        index = np.where(ok.any(axis=0), ok.argmax(axis=0), value.argmax(axis=0))
        return value[index, np.arange(sinr.shape[1])]


def packet_success(radio: RadioConfig, sinr_db: np.ndarray) -> np.ndarray:
    """Success probability of a packet received at ``sinr_db``."""
    ebn0 = ebn0_from_sinr(db_to_linear(sinr_db), radio.bandwidth_hz, radio.bit_rate_bps)
    return packet_success_probability(ber(radio.modulation, ebn0), radio.packet_bits)
