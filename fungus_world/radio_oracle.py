"""An oracle for radio robots: what a policy that knew the true channel would do. It is
not a learner; it bounds what a learner could win (the headroom over full power).

It knows, for each slot, the true channel: the path loss, the shadowing map, this slot's
fading and interference (a :func:`rehearsal` of the channel measures the coming slot
without touching it). Two decisions, each a plain function a
scenario calls with what it knows:

- power, every slot: :func:`lowest_delivering_level`, the lowest level whose packet
  success reaches a target on this slot's channel (:func:`success_by_level`), else the
  level of most expected bits per joule;
- position, at the start of an episode: :func:`best_reposition`, the spot within the
  receiver's reach that gives the most expected bits per joule over the slots left,
  moves charged, found on the mean channel (path loss and shadowing, no fading), with
  the moves that lead there; the receiver stays where no spot pays for its moves.

A scenario with an oracle arm (the link's ``oracle``; the field can give its pairs the
same) peeks at the slot, asks :func:`lowest_delivering_level`, and walks the receiver
along :func:`best_reposition`'s moves.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fungus_world.radio.channel import LinkMeasurement, RadioChannel
from fungus_world.radio.config import RadioConfig
from fungus_world.radio.phy import (
    ber,
    ebn0_from_sinr,
    packet_success_probability,
    sinr_db,
)
from fungus_world.radio.units import db_to_linear


def rehearsal(channel: RadioChannel) -> RadioChannel:
    """A copy of ``channel`` that draws exactly what ``channel`` would draw next (fading,
    interferers' fading, delivery) and shares its shadowing map: measuring on it shows the
    coming slot's true channel without touching the real one (the oracle's look ahead)."""
    peek = copy.copy(channel)
    peek.rng, peek.fading = copy.deepcopy((channel.rng, channel.fading))
    peek._link_index = dict(channel._link_index)
    peek._known_ids = {}  # indices of links only the copy may add are its own
    return peek


def success_by_level(
    radio: RadioConfig, slot: LinkMeasurement, levels: np.ndarray, link: int = 0
) -> np.ndarray:
    """Packet success at each of ``levels`` on the channel of ``slot`` (a measurement of
    the coming slot at any power): the same path loss, fading, interference and noise,
    only the transmit power changed."""
    power = np.asarray(radio.tx_power_dbm(levels), dtype=float)
    signal = (
        power + 2.0 * radio.antenna_gain_dbi - slot.large_scale_loss_db[link] + slot.fading_db[link]
    )
    interference = np.full((len(power), 1), slot.interference_dbm[link])
    sinr = sinr_db(signal, interference, np.full(len(power), slot.noise_dbm[link]))
    ebn0 = ebn0_from_sinr(db_to_linear(sinr), radio.bandwidth_hz, radio.bit_rate_bps)
    success = packet_success_probability(ber(radio.modulation, ebn0), radio.packet_bits)
    return np.where(np.isfinite(power), success, 0.0)


def lowest_delivering_level(
    levels: np.ndarray, success: np.ndarray, energy_j: np.ndarray, target: float
) -> int:
    """The lowest of ``levels`` whose packet success reaches ``target``; when none does,
    the level of most expected bits per joule (success / energy), the lowest on a tie."""
    levels = np.asarray(levels)
    success = np.asarray(success, dtype=float)
    delivering = np.flatnonzero(success >= target)
    if len(delivering):
        return int(levels[delivering[np.argmin(levels[delivering])]])
    energy = np.asarray(energy_j, dtype=float)
    value = np.where(energy > 0, success / np.where(energy > 0, energy, 1.0), 0.0)
    best = np.flatnonzero(value == value.max())
    return int(levels[best[np.argmin(levels[best])]])


@dataclass(frozen=True)
class Reposition:
    """Where the oracle sends the receiver, and what it expects there."""

    moves: tuple[int, ...]
    """Move codes (1..8) from the start to the spot; empty: stay."""
    spot: np.ndarray
    bits_per_joule: float
    """Expected bits per joule over the slots left, the moves charged."""


def reachable_spots(
    start: np.ndarray,
    steps: np.ndarray,
    allowed: Callable[[np.ndarray], np.ndarray],
    max_moves: int,
) -> tuple[np.ndarray, list[tuple[int, ...]]]:
    """Every spot reachable from ``start`` in at most ``max_moves`` moves of ``steps``
    (row k: move code k, row 0 stay) through spots ``allowed`` ((n, 2) -> (n,) bool), each
    with a shortest move sequence (breadth first; spots within 1 mm are one)."""
    spots, paths = [np.asarray(start, dtype=float)], [()]
    seen = {tuple(np.round(start, 3))}
    frontier = [0]
    for _ in range(max_moves):
        grown = []
        for index in frontier:
            here, path = spots[index], paths[index]
            targets = here + steps[1:]
            ok = allowed(targets)
            for code in np.flatnonzero(ok):
                key = tuple(np.round(targets[code], 3))
                if key in seen:
                    continue
                seen.add(key)
                spots.append(targets[code])
                paths.append((*path, int(code) + 1))
                grown.append(len(spots) - 1)
        frontier = grown
        if not frontier:
            break
    return np.array(spots), paths


def best_reposition(
    spots: np.ndarray,
    paths: list[tuple[int, ...]],
    slot_value: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
    slots_left: int,
    move_energy_j: float,
) -> Reposition:
    """The spot of most expected bits per joule over ``slots_left`` slots, its moves
    charged (``move_energy_j`` each; a spot whose moves do not fit the slots left is out);
    ``slot_value(spots)`` gives each spot's expected (bits, energy) of one slot."""
    bits, energy = slot_value(spots)
    moves = np.array([len(p) for p in paths])
    total_bits = slots_left * np.asarray(bits, dtype=float)
    total_energy = slots_left * np.asarray(energy, dtype=float) + moves * move_energy_j
    value = np.where(total_energy > 0, total_bits / np.maximum(total_energy, 1e-300), 0.0)
    value = np.where(moves <= slots_left, value, -np.inf)
    best = int(np.flatnonzero(value == value.max())[0])  # ties: the fewest moves (BFS order)
    return Reposition(tuple(paths[best]), spots[best], float(value[best]))
