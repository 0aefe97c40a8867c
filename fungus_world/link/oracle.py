"""The link's oracle arm: what A and B would do if they knew the true channel.

It knows the shadowing map and, each slot, the slot's true channel (its fading and the
interferers' activity, seen through a rehearsal of the channel that draws what the real
one will draw: :func:`~fungus_world.radio_oracle.rehearsal`). At the start of an
iteration it walks B to the spot of its plot with the most expected bits per joule over
the iteration, its moves charged, if any spot pays for them
(:func:`~fungus_world.radio_oracle.best_reposition`, on the mean channel: path loss and
shadowing); every slot A sends at the lowest level that delivers on that slot's channel
(:func:`~fungus_world.radio_oracle.lowest_delivering_level`). It is not a learner: it
bounds what the learners could win (the headroom over full power).
"""

from __future__ import annotations

import copy
from typing import TYPE_CHECKING, Protocol

import numpy as np

from fungus_world.radio.phy import ber, ebn0_from_sinr, packet_success_probability
from fungus_world.radio.units import db_to_linear
from fungus_world.radio_oracle import (
    best_reposition,
    lowest_delivering_level,
    reachable_spots,
    rehearsal,
    success_by_level,
)

if TYPE_CHECKING:
    from fungus_world.link.config import LinkConfig
    from fungus_world.link.slot_state import LinkSlotState
    from fungus_world.radio import RadioChannel


class LinkWorld(Protocol):
    """What the oracle reads of the scenario it plays in (a
    :class:`~fungus_world.link.scenario.LinkScenario`): declared here, so that the oracle
    needs nothing of the scenario's module, which makes it."""

    config: LinkConfig
    channel: RadioChannel

    @property
    def move_steps(self) -> np.ndarray: ...

    @property
    def energy_per_move_j(self) -> float: ...

    @property
    def traffic(self) -> np.random.Generator: ...

    def move_allowed(self, targets: np.ndarray, home: np.ndarray) -> np.ndarray: ...

    def slot_energy_j(self, level: int | np.ndarray) -> np.ndarray: ...

    def slot_measurement(
        self,
        channel: RadioChannel,
        traffic: np.random.Generator,
        a: np.ndarray,
        b: np.ndarray,
        interferers: np.ndarray,
        level: int,
        interferer_levels: np.ndarray | None = None,
    ): ...


class LinkOracle:
    """The oracle's two decisions for one scenario (a :class:`LinkWorld`)."""

    def __init__(self, scenario: LinkWorld) -> None:
        self.scenario = scenario
        cfg = scenario.config
        low = 0 if cfg.silent_level else 1
        self.levels = np.arange(low, cfg.power_levels + 1)
        self.energy = np.asarray(scenario.slot_energy_j(self.levels), dtype=float)
        self.plan: list[int] = []

    def begin_iteration(self, state: LinkSlotState) -> None:
        """Plan B's walk for the iteration from its start."""
        s, cfg = self.scenario, self.scenario.config
        spots, paths = reachable_spots(
            state.b,
            s.move_steps,
            lambda targets: s.move_allowed(targets, state.home),
            cfg.oracle_max_moves,
        )
        plan = best_reposition(
            spots, paths, lambda xy: self._mean_slot(state.a, xy), cfg.slots, s.energy_per_move_j
        )
        self.plan = list(plan.moves)

    def _mean_slot(self, a: np.ndarray, spots: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Expected (bits, energy) of one slot at each spot on the mean channel (no
        fading or interference), A at the level the oracle's rule picks there."""
        s, cfg = self.scenario, self.scenario.config
        radio = cfg.radio
        power = np.asarray(radio.tx_power_dbm(self.levels), dtype=float)
        mean = s.channel.mean_received_power_dbm(a, spots, 0.0)  # (n,): gains - losses
        sinr = mean[:, None] + power[None, :] - radio.noise_floor_dbm
        ebn0 = ebn0_from_sinr(db_to_linear(sinr), radio.bandwidth_hz, radio.bit_rate_bps)
        success = packet_success_probability(ber(radio.modulation, ebn0), radio.packet_bits)
        success = np.where(np.isfinite(power)[None, :], success, 0.0)
        bits, energy = np.zeros(len(spots)), np.zeros(len(spots))
        for i, row in enumerate(success):
            level = lowest_delivering_level(
                self.levels, row, self.energy, cfg.oracle_success_target
            )
            j = int(np.flatnonzero(self.levels == level)[0])
            bits[i] = cfg.bits_per_slot * row[j] if level > 0 else 0.0
            energy[i] = self.energy[j]
        return bits, energy

    def move(self, state: LinkSlotState) -> int:
        """B's move this slot: the next of the plan, then stay."""
        return self.plan.pop(0) if self.plan else 0

    def level(self, state: LinkSlotState) -> int:
        """A's level this slot, from the slot's true channel at B's spot after its move."""
        s, cfg = self.scenario, self.scenario.config
        look = s.slot_measurement(
            rehearsal(s.channel),
            copy.deepcopy(s.traffic),
            state.a,
            state.b,
            state.interferers,
            cfg.power_levels,
        )
        success = success_by_level(cfg.radio, look, self.levels)
        return lowest_delivering_level(self.levels, success, self.energy, cfg.oracle_success_target)
