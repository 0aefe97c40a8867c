"""The field's oracle: what a policy that knew the channel could win over full power.

It is not a learner and learns nothing; it bounds (without proving optimality) what a
learner could win, so that an experiment can tell a field where learning can pay from
one where no policy can. It acts inside each slot with the world's own knowledge, and
prices energy at ``lambda``, the bits per joule of a delivering full-power slot:

- **Power**: it knows the slot's true channel (every link's and every interferer's gain,
  and the slot's fading where a slot meets one fade), so with ``oracle.rule = "best"``
  each transmission is sent at its level of most ``bits - lambda * energy`` given the
  others' levels (all answer together from level 1 until none changes; where the
  answers cycle, the profile of most total worth seen). Where success jumps from 0 to 1
  with the power that is the lowest level that delivers; with ``rule = "lowest"`` it is
  that by definition: the lowest level whose success reaches ``oracle.success`` (the
  minimal power vector, reached from below by the classical power-control iteration),
  and a transmission that cannot reach it takes its level of most worth.
- **Repositioning** (the stream mode): it knows the shadowing map, the terrain and the
  foliage, i.e. every spot's mean channel. Every slot, each receiver that stays on its
  cell looks at every spot within reach; a spot's value per slot is the sum over the
  robot's links of ``bits - lambda * energy`` at the level the rule gives them there, on
  the spot's mean channel with the co-channel senders' mean interference at their
  latest levels. It steps toward the best spot when ``stay * (value there - value
  here)`` exceeds ``lambda`` times the energy of the walk, ``stay`` being the slots it
  will stay: the work its cell still needs if it is working, none if it is about to
  drive or waits for work (how long depends on messages it cannot foresee: valued over
  the rest of the episode, the waiting robots' walks cost more than they won).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from fungus_world.field.config import FieldConfig
from fungus_world.field.links import first_step, path_length_m, reachable_offsets
from fungus_world.radio import (
    SlotChannel,
    move_energy_j,
    slot_transmit_energy_j,
    transmit_energy_j,
)
from fungus_world.radio.averaged import mean_success
from fungus_world.radio.units import dbm_to_mw, mw_to_dbm

if TYPE_CHECKING:
    from fungus_world.field.world import FieldWorld


def best_response_levels(
    slot: SlotChannel,
    mask: np.ndarray,
    levels_dbm: np.ndarray,
    value: np.ndarray,
    max_rounds: int = 20,
) -> np.ndarray:
    """Index (into ``levels_dbm``) of each transmission's level of most
    ``p * value[0] - value[1:]`` (``p`` its success probability at each level against the
    others at their own levels; ``value``: a slot's bits, then lambda times each level's
    energy), all links answering the others' levels together from level 1 for all, until
    no link changes; where the answers cycle, the profile of most total worth visited."""
    k = slot.large_scale_loss_db.shape[0]
    reach = np.asarray(mask, dtype=bool)
    if slot.interferer_reach is not None:
        reach = reach & slot.interferer_reach
    slot = replace(slot, interferer_reach=reach)
    chosen = np.zeros(k, dtype=np.int64)
    seen: dict[bytes, float] = {}
    links = np.arange(k)
    # every level, against others' levels: read off one table where each link hears one
    # interferer at most (the numbers the sweep gives), else swept round by round
    by_level = slot.success_by_level(levels_dbm[:, None], levels_dbm)
    if by_level is None:
        success = slot.success_sweep(levels_dbm[:, None])
    else:
        table, heard = by_level
        hears, interferer = heard.any(axis=1), heard.argmax(axis=1)
    bits, energy_worth = value[0], value[1:, None]
    for _ in range(max_rounds):
        if by_level is None:
            every = success(levels_dbm[chosen])  # (levels, k)
        else:  # each link against its interferer's chosen level (any level: none heard)
            every = table[:, np.where(hears, chosen[interferer], 0), links]
        worth = every * bits - energy_worth
        seen[chosen.tobytes()] = float(worth[chosen, links].sum())
        new = np.argmax(worth, axis=0)
        if (new == chosen).all():
            return chosen
        if new.tobytes() in seen:  # a cycle: the best profile visited
            break
        chosen = new
    best = max(seen, key=seen.get)
    return np.frombuffer(best, dtype=np.int64).copy()


def lowest_delivering_levels(
    slot: SlotChannel,
    mask: np.ndarray,
    levels_dbm: np.ndarray,
    success: float,
    fallback: np.ndarray | None = None,
    max_rounds: int = 100,
) -> np.ndarray:
    """Index (into ``levels_dbm``, lowest power first) of each transmission's lowest
    level whose success probability (:meth:`SlotChannel.success`: at the slot's fading,
    or averaged over it) reaches ``success`` against the interference of the others at
    their own levels: the minimal power vector, reached from below by the classical
    power-control iteration (levels only rise). A transmission that cannot reach it at
    any level takes the index maximising ``p * fallback[0] - fallback[1:]`` (``p`` its
    success probability at each level; ``fallback``: a slot's bits, then lambda times
    each level's energy), after which the others are found again from below; without
    ``fallback`` it sends at the highest level. ``mask[i, j]``: transmission j
    interferes at receiver i."""
    k = slot.large_scale_loss_db.shape[0]
    n = len(levels_dbm)
    reach = np.asarray(mask, dtype=bool)
    if slot.interferer_reach is not None:
        reach = reach & slot.interferer_reach
    slot = replace(slot, interferer_reach=reach)

    def p_at(index: np.ndarray, chosen: np.ndarray) -> np.ndarray:
        """Success of each link at level ``index[i]`` with the others at ``chosen``."""
        return slot.success(levels_dbm[index], levels_dbm[chosen])

    def lowest(chosen: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Each link's lowest level reaching ``success`` against the others at
        ``chosen``, and whether any does: every level at once (one fade a slot is
        cheap), or by bisection (averaged over the fading, a level's success costs a
        mean over quadrature samples)."""
        if not slot.averaged:
            ok = slot.success(levels_dbm[:, None], levels_dbm[chosen]) >= success
            return ok.argmax(axis=0), ok.any(axis=0)
        low, high = np.zeros(k, dtype=np.int64), np.full(k, n - 1)
        able = p_at(high, chosen) >= success
        while True:
            open_ = able & (low < high)
            if not open_.any():
                return high, able
            mid = (low + high) // 2
            ok = p_at(mid, chosen) >= success
            high = np.where(open_ & ok, mid, high)
            low = np.where(open_ & ~ok, mid + 1, low)

    def from_below(chosen: np.ndarray, fixed: np.ndarray) -> np.ndarray:
        for _ in range(max_rounds):
            level, able = lowest(chosen)
            new = np.where(fixed, chosen, np.maximum(np.where(able, level, n - 1), chosen))
            if np.array_equal(new, chosen):
                break
            chosen = new
        return chosen

    chosen = from_below(np.zeros(k, dtype=np.int64), np.zeros(k, dtype=bool))
    hopeless = p_at(chosen, chosen) < success
    if fallback is None or not hopeless.any():
        return chosen
    every = slot.success(levels_dbm[:, None], levels_dbm[chosen])  # (n, k)
    value = every * fallback[0] - fallback[1:, None]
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
        """(link, robot, the positions and levels its value depends on) -> its spot values."""
        self._walks: dict[tuple[float, float], tuple[int, np.ndarray]] = {}
        """A receiver's offset -> (its index in the offsets, lambda times each walk's energy)."""
        self._level_offset = (self._levels_dbm - float(self._levels_dbm[-1]))[:, None]
        self._energy_worth = self.price * self._energy[:, None]
        self._roles: tuple[object, dict[int, list[tuple[int, np.ndarray]]]] | None = None

    # --- power --------------------------------------------------------------------------
    def levels(self, world: FieldWorld, slot: SlotChannel, mask: np.ndarray) -> np.ndarray:
        if not self.config.oracle.knows_fading:
            slot = replace(
                slot,
                fading_db=np.zeros_like(slot.fading_db),
                interferer_fading_db=np.zeros_like(slot.interferer_fading_db),
            )
        fallback = np.concatenate([[self._bits], self.price * self._energy])
        if self.config.oracle.rule == "best":
            index = best_response_levels(slot, mask, self._levels_dbm, fallback)
        else:
            index = lowest_delivering_levels(
                slot, mask, self._levels_dbm, self.config.oracle.success, fallback
            )
        return self._levels[index]

    # --- repositioning ------------------------------------------------------------------
    def repositions(self, world: FieldWorld) -> np.ndarray:
        cfg = self.config
        out = np.zeros(cfg.n_robots, dtype=np.int64)
        if not cfg.oracle.repositions or cfg.transmission != "stream" or not world.links:
            return out
        slots_left = self.slots - world.cycle
        # what every receiver's decision reads, once a slot (the accessors copy)
        battery, moved, positions = world.battery, world.moved_last, world.positions
        progress, offsets = world.progress, world.offsets
        antennas, levels = world.antenna_xy(), world.last_levels
        power = np.where(levels > 0, self.config.radio.tx_power_dbm(np.maximum(levels, 1)), -np.inf)
        roles = self._links_of(world)
        for robot in roles:
            stay = self._stay(world, robot, battery, moved, positions, progress)
            stay = min(stay, slots_left)
            if stay <= 0:
                continue
            here = offsets[robot]
            value = self._spot_values(world, robot, roles[robot], positions, antennas, power)
            index, walk_worth = self._walk(here)
            gain = stay * (value - value[index]) - walk_worth
            best = int(np.argmax(gain))
            if gain[best] > 1e-9 * self._bits:
                out[robot] = first_step(here, self._offsets[best])
        return out

    def _links_of(self, world: FieldWorld) -> dict[int, list[tuple[int, np.ndarray]]]:
        """Each receiver (in robot order) -> (link, its co-channel senders) of each link
        it is an end of."""
        if self._roles is None or self._roles[0] is not world:
            roles = {}
            for robot in np.unique(world.link_receiver).tolist():
                roles[robot] = [
                    (i, world.link_sender[np.flatnonzero(world.co_channel[i])])
                    for i, link in enumerate(world.links)
                    if robot in (link.sender, link.receiver)
                ]
            self._roles = (world, roles)
        return self._roles[1]

    def _walk(self, here: np.ndarray) -> tuple[int, np.ndarray]:
        """The index of offset ``here`` among the reachable offsets, and lambda times
        the energy of the walk from it to each of them (kept per offset)."""
        key = tuple(here.tolist())
        kept = self._walks.get(key)
        if kept is None:
            walk = path_length_m(here[None, :], self._offsets, self.config.reposition_m)
            kept = (self._offset_index(here), self.price * self._walk_energy(walk))
            if len(self._walks) > 4096:
                self._walks.clear()
            self._walks[key] = kept
        return kept

    def _walk_energy(self, walk_m: np.ndarray) -> np.ndarray:
        """Motion energy of walks of these lengths (every step costs its own length)."""
        return np.asarray(move_energy_j(self.config.radio, walk_m), dtype=float)

    def _stay(
        self,
        world: FieldWorld,
        robot: int,
        battery: np.ndarray,
        moved: np.ndarray,
        positions: np.ndarray,
        progress: np.ndarray,
    ) -> int:
        """Slots the robot will stay on its cell, as the oracle foresees them (from the
        world's battery, moves, positions and progress of this slot)."""
        if battery[robot] <= 0 or moved[robot]:
            return 0
        kind = int(world.kinds[robot])
        row, col = (int(v) for v in positions[robot])
        if world.knows_ready(kind, row, col):
            need = int(world.map.durations[kind, row, col]) - int(progress[kind, row, col])
            return max(need, 0)
        return 0  # it drives to known work, or waits for word it cannot foresee

    def _offset_index(self, offset: np.ndarray) -> int:
        """Index of a lattice offset in the reachable offsets."""
        return int(np.argmin(np.abs(self._offsets - offset[None, :]).sum(axis=1)))

    def _spot_values(
        self,
        world: FieldWorld,
        robot: int,
        links: list[tuple[int, np.ndarray]],
        positions: np.ndarray,
        antennas: np.ndarray,
        power: np.ndarray,
    ) -> np.ndarray:
        """(n,) bits - lambda * energy per slot, over the robot's links, if its antenna
        stood at each offset from its cell's centre, on each spot's mean channel (path
        loss, foliage, shadowing, noise and the co-channel senders' mean interference at
        their latest levels, ``power`` dBm; no fading), each link at the level the
        oracle's rule gives it there. The receiver's shadowing is shared by the wanted
        and the interfering paths, so a spot buys an interference-limited link little."""
        centre = world.metres(positions[robot])
        total = np.zeros(len(self._offsets))
        for i, senders in links:
            total += self._link_spot_values(world, robot, i, senders, centre, antennas, power)
        return total

    def _link_spot_values(
        self,
        world: FieldWorld,
        robot: int,
        i: int,
        senders: np.ndarray,
        centre: np.ndarray,
        antennas: np.ndarray,
        power: np.ndarray,
    ) -> np.ndarray:
        """Link ``i``'s part of :meth:`_spot_values`, kept per the positions and levels
        it depends on."""
        link = world.links[i]
        # the value reads the link's other end and the co-channel senders, never the
        # robot's own antenna (its spots replace it) or level
        other = link.sender if link.receiver == robot else link.receiver
        ends = [other, *senders.tolist()]
        key = (
            i,
            robot,
            *centre.tolist(),
            *antennas[ends].ravel().tolist(),
            *power[senders].tolist(),
        )
        kept = self._cache.get(key)
        if kept is not None:
            return kept
        spots = centre[None, :] + self._offsets
        n, m = len(spots), len(senders)
        radio = self.config.radio
        full = float(self._levels_dbm[-1])
        gains = 2.0 * radio.antenna_gain_dbi
        noise = radio.noise_floor_dbm
        channel = world.channel
        if link.receiver == robot:  # the spot moves the receiving end
            # points: the sender, the co-channel senders, the spots; one (spots, 1 + m)
            # matrix: column 0 the wanted path, the rest the interferers'
            points = np.concatenate([antennas[[link.sender]], antennas[senders], spots])
            paths = channel.pair_loss_db(
                points, np.arange(1 + m)[None, :], (1 + m + np.arange(n))[:, None]
            )
            loss = paths[:, 0]
            heard = np.ascontiguousarray(paths[:, 1:])  # (spots, senders)
        else:  # the spot moves the sending end; the interference at the receiver stays
            # points: the receiver, the co-channel senders, the spots; the spots' paths
            # to it, then the senders'
            points = np.concatenate([antennas[[link.receiver]], antennas[senders], spots])
            paths = channel.pair_loss_db(points, np.r_[1 + m + np.arange(n), 1 + np.arange(m)], 0)
            loss = paths[:n]
            heard = np.broadcast_to(paths[n:], (n, m))
        interference_mw = dbm_to_mw(power[senders][None, :] + gains - heard).sum(axis=1)
        inr = mw_to_dbm(interference_mw) - noise
        value = self._link_value(full + gains - loss - noise, inr, full)
        if len(self._cache) > 4096:
            self._cache.clear()
        self._cache[key] = value
        return value

    def _link_value(self, snr_full_db: np.ndarray, inr_db: np.ndarray, full_dbm: float):
        """bits - lambda * energy of a slot on links of these mean SNRs at full power and
        INRs, at the level the oracle's rule picks (the best one, or the lowest that
        delivers; where none does, the best)."""
        if full_dbm == float(self._levels_dbm[-1]):
            offset = self._level_offset
        else:
            offset = (self._levels_dbm - full_dbm)[:, None]
        success = mean_success(self.config.radio, snr_full_db[None, :] + offset, inr_db[None, :])
        value = self._bits * success - self._energy_worth
        if self.config.oracle.rule == "best":
            return value.max(axis=0)
        ok = success >= self.config.oracle.success
        index = np.where(ok.any(axis=0), ok.argmax(axis=0), value.argmax(axis=0))
        return value[index, np.arange(success.shape[1])]
