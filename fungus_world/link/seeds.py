"""Many seeds of one link arm as one batch: ``run_link_seeds(config, arm, seeds, I)``.

Each seed is built as :func:`~fungus_world.link.run_link` builds it (a
:class:`~fungus_world.link.LinkScenario`: its channel, placements, traffic, minds and
learners from its own ``SeedSequence``), and the slots of all seeds are stepped
together, the three steps of a slot along a seed axis:

- what A and B sense: the last readings, as arrays;
- the minds' learning agents: A's power agents and B's mobility agents each decided
  through one :class:`~smca.learning.stacked.radio.StackedRadioAgents` step, their
  learners one stack per role (MADQRL's stacked networks with each seed's own growing
  E, the tables' stacked arrays, the random arm's uniform choosers in turn); B's strict
  guard refuses a move its plot does not allow, as in the percept's window;
- the world's side: B's moves, the channel (:class:`~fungus_world.link.seed_channel.SeedChannel`:
  each seed's own generators drawn in the order and sizes of the single run), energies,
  utilities and records; the oracle's levels from the drawn slot.

Per-iteration work (placement, the probe, the oracle's plan) runs per seed on the
seed's own scenario. Each seed's :class:`~fungus_world.link.LinkResult` equals
``run_link(config, arm, seed, iterations)``'s: the same decisions and counts, every
float bit for bit on a CPU (``tests/fungus_world/test_link_seeds.py``); ``wall_time_s``
is the batch's wall time over its seeds. On a GPU (``device="cuda"``) MADQRL's networks
agree with the CPU's to float rounding (see :mod:`smca.learning.stacked.madqrl`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np

from fungus_world.link.config import LinkConfig
from fungus_world.link.result import SLOT_ARRAYS, LinkResult
from fungus_world.link.scenario import LinkScenario
from fungus_world.link.seed_channel import SeedChannel, SlotDraws, SlotReading
from fungus_world.radio.phy import ber, ebn0_from_sinr, packet_success_probability, sinr_db
from fungus_world.radio.units import db_to_linear
from fungus_world.radio_minds import learning_agents
from smca.learning.stacked.radio import RadioReadings, StackedRadioAgents
from smca.learning.stacked.stacking import stack_learners


def _check_radio_mind(mind) -> None:
    """The minds a batch steps are the link's: a strict guard, and a learning layer of
    one agent asked every cycle (or none)."""
    levels = mind.levels
    if levels not in (["reflexive"], ["reflexive", "learning"]):
        raise ValueError(f"the batched link steps minds of a guard and a learning agent: {levels}")
    if len(mind.layers[0].agents) != 1 or (len(levels) == 2 and len(learning_agents(mind)) != 1):
        raise ValueError("the batched link steps minds of one guard and one learning agent")


class LinkSeeds:
    """S seeds of one link arm, stepped together (see the module).

    ``device`` places the stacked MADQRL networks ("cpu", or "cuda" where torch sees a
    GPU); ``chunk`` steps them in blocks of that many seeds (None: the stack's default).
    """

    def __init__(
        self,
        config: LinkConfig | None = None,
        arm: str = "madqrl",
        seeds: Sequence[int] = (0,),
        *,
        device: str = "cpu",
        chunk: int | None = None,
    ) -> None:
        seeds = [int(s) for s in seeds]
        if not seeds:
            raise ValueError("run_link_seeds needs at least one seed")
        if device != "cpu":  # named before any seed is built, whatever the arm
            from smca.learning.stacked.device import resolve_device

            resolve_device(device)
        self.scenarios = [LinkScenario(config, arm, seed) for seed in seeds]
        first = self.scenarios[0]
        self.config = cfg = first.config
        self.seeds = seeds
        self.n = len(seeds)
        self.policy = first.policy
        self.learner_kind = first.learner_kind
        for scenario in self.scenarios:
            _check_radio_mind(scenario.mind_a)
            _check_radio_mind(scenario.mind_b)
        self.channel = SeedChannel(
            [s.channel for s in self.scenarios],
            [s.traffic for s in self.scenarios],
            interferers=cfg.interferers,
            activity=cfg.interferer_activity,
            power_levels=cfg.power_levels,
            slot_s=cfg.slot_s,
        )
        options = {} if chunk is None else {"chunk": chunk}
        self.agents_a: StackedRadioAgents | None = None
        self.agents_b: StackedRadioAgents | None = None
        if learning_agents(first.mind_a):
            agents = [learning_agents(s.mind_a)[0] for s in self.scenarios]
            stack = stack_learners([a.learner for a in agents], device, **options)
            self.agents_a = StackedRadioAgents(agents, stack)
            agents = [learning_agents(s.mind_b)[0] for s in self.scenarios]
            stack = stack_learners([a.learner for a in agents], device, **options)
            self.agents_b = StackedRadioAgents(agents, stack)
        self.jammers = [
            stack_learners([s.interferer_learners[j] for s in self.scenarios])
            for j in range(len(first.interferer_learners))
        ]
        self._steps = first.move_steps
        self._slot_energy = first.slot_energy_j(np.arange(cfg.power_levels + 1))
        self._move_energy = first.energy_per_move_j
        self._records: list[dict[str, np.ndarray]] = []
        self._jamming: list[np.ndarray] = []
        self._memory: list[np.ndarray] = []
        self._wall = 0.0
        if self.policy == "oracle":
            oracle = first.oracle
            self._oracle_levels = oracle.levels
            self._oracle_energy = oracle.energy
            self._oracle_power = np.asarray(cfg.radio.tx_power_dbm(oracle.levels), dtype=float)

    # --- one iteration ------------------------------------------------------------------

    def run_iteration(self) -> None:
        """One episode of T slots of every seed."""
        started = time.perf_counter()
        cfg, n, slots = self.config, self.n, self.config.slots
        states = [s.begin_iteration() for s in self.scenarios]  # placement, probe, plans
        for stacked in (self.agents_a, self.agents_b):
            if stacked is not None:
                stacked.reset()
        for jammer in self.jammers:
            jammer.begin_episode()
        self.channel.take_fading()
        a = np.stack([s.a for s in states])
        b = np.stack([s.b for s in states])
        home = b.copy()
        interferers = np.stack([s.interferers for s in states])
        rssi = np.array([s.rssi for s in states])
        sinr = np.array([s.sinr for s in states])
        delivered = np.zeros(n, bool)
        rate = np.zeros(n)
        level = np.zeros(n, np.int64)
        moved = np.zeros(n, bool)
        rec = {
            name: np.zeros((n, slots), dtype=bool if name == "delivered" else np.float64)
            for name in SLOT_ARRAYS
        }
        jamming = np.zeros((n, slots, cfg.interferers), dtype=np.int16)
        for slot in range(slots):
            readings = RadioReadings(
                rssi, sinr, delivered, transmitted=level > 0, delivered_rate_mbps=rate,
                pending=None, incoming=np.ones(n, np.int64), heard=np.ones(n, bool), moved=moved,
            )  # fmt: skip
            observation = np.column_stack([rssi, sinr])
            if self.policy == "oracle":
                level = np.full(n, cfg.power_levels, np.int64)
                move = np.array([s.oracle.move(None) for s in self.scenarios], np.int64)
            else:
                level, move = self._decide(readings, b, home)
            jam = self._jam(observation)
            moved = np.zeros(n, bool)
            stepping = move != 0
            if stepping.any():
                target = b + self._steps[move]
                moved = stepping & self.scenarios[0].move_allowed(target, home)
                b = np.where(moved[:, None], target, b)
            draws = self.channel.draw()
            if self.policy == "oracle":
                level = self._oracle_level(draws, a, b, interferers)
            reading = self.channel.measure(draws, a, b, interferers, level, jam)
            rssi, sinr, delivered, rate = self._record(rec, slot, reading, level, move, moved, a, b)
            if jam is not None:
                jamming[:, slot] = jam
                next_observation = np.column_stack([rssi, sinr])
                heard = rssi if cfg.interferer_utility == "eq3" else sinr
                for j, jammer in enumerate(self.jammers):
                    value = -heard - cfg.interferer_cost_db * jam[:, j]
                    jammer.observe(observation, jam[:, j], value, next_observation)
        if self.policy != "oracle" and self.agents_a is not None:
            readings = RadioReadings(
                rssi, sinr, delivered, transmitted=level > 0, delivered_rate_mbps=rate,
                incoming=np.ones(n, np.int64), heard=np.ones(n, bool), moved=moved,
            )  # fmt: skip
            self.agents_a.conclude(readings)
            self.agents_b.conclude(readings)
        self._records.append(rec)
        self._jamming.append(jamming)
        self._memory.append(self._memory_bytes())
        self._wall += time.perf_counter() - started

    def _decide(
        self, readings: RadioReadings, b: np.ndarray, home: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(A's power level, B's move after its guard) of every seed."""
        cfg, n = self.config, self.n
        if self.agents_a is None:  # full power: minds without a learning layer
            return np.full(n, cfg.power_levels, np.int64), np.zeros(n, np.int64)
        level = self.agents_a.levels(self.agents_a.step(readings))
        move = self.agents_b.step(readings)
        for i in np.flatnonzero(move > 0).tolist():
            if not self._guard_allows(int(move[i]), b[i], home[i]):
                move[i] = 0  # the strict guard refuses the step and B stays
        return level, move

    def _guard_allows(self, move: int, b: np.ndarray, home: np.ndarray) -> bool:
        """Whether B's percept window leaves ``move`` open (as ``_allowed_moves``)."""
        cfg = self.config
        size, roam = cfg.field_size_m, cfg.roam_radius_m
        dx, dy = self.scenarios[0]._step_list[move - 1]
        x, y = float(b[0]) + dx, float(b[1]) + dy
        ok = 0.0 <= x <= size and 0.0 <= y <= size
        if ok and roam is not None:
            ok = math.hypot(x - float(home[0]), y - float(home[1])) <= roam + 1e-9
        return ok

    def _jam(self, observation: np.ndarray) -> np.ndarray | None:
        """The adaptive interferers' levels of every seed (None: random traffic)."""
        if not self.jammers:
            return None
        return np.column_stack([jammer.act(observation) for jammer in self.jammers])

    def _oracle_level(
        self, draws: SlotDraws, a: np.ndarray, b: np.ndarray, interferers: np.ndarray
    ) -> np.ndarray:
        """The oracle's level of every seed from the slot's true channel (its rehearsal's
        :func:`~fungus_world.radio_oracle.success_by_level` and
        :func:`~fungus_world.radio_oracle.lowest_delivering_level`, per seed)."""
        cfg = self.config
        radio = cfg.radio
        look = self.channel.measure(
            draws, a, b, interferers, np.full(self.n, cfg.power_levels, np.int64)
        )
        power = self._oracle_power
        signal = (
            power[None, :]
            + 2.0 * radio.antenna_gain_dbi
            - look.large_scale_loss_db[:, None]
            + look.fading_db[:, None]
        )
        interference = np.broadcast_to(look.interference_dbm[:, None, None], (*signal.shape, 1))
        sinr = sinr_db(signal, interference, np.full(signal.shape, look.noise_dbm))
        ebn0 = ebn0_from_sinr(db_to_linear(sinr), radio.bandwidth_hz, radio.bit_rate_bps)
        success = packet_success_probability(ber(radio.modulation, ebn0), radio.packet_bits)
        success = np.where(np.isfinite(power)[None, :], success, 0.0)
        levels, energy = self._oracle_levels, self._oracle_energy
        delivering = success >= cfg.oracle_success_target
        value = np.where(energy > 0, success / np.where(energy > 0, energy, 1.0), 0.0)
        best = np.where(delivering.any(axis=1), delivering.argmax(axis=1), value.argmax(axis=1))
        return levels[best].astype(np.int64)

    def _record(
        self,
        rec: dict[str, np.ndarray],
        slot: int,
        reading: SlotReading,
        level: np.ndarray,
        move: np.ndarray,
        moved: np.ndarray,
        a: np.ndarray,
        b: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The slot's record of every seed (``play_slot``'s); the new reading."""
        cfg = self.config
        sinr = np.maximum(reading.sinr_db, cfg.sinr_floor_db)
        rssi = reading.rssi_dbm
        sending = level > 0
        delivered = reading.delivered & sending
        success = reading.success_probability
        rate = np.where(sending, cfg.bits_per_slot * success / cfg.slot_s / 1e6, 0.0)
        if cfg.transmitter_utility == "sinr":
            utility_a = sinr - cfg.power_cost_db * level
        else:
            utility_a = rate - cfg.power_cost_mbps * level
        rec["utility_a"][:, slot] = utility_a
        rec["utility_b"][:, slot] = sinr - cfg.move_cost_db * moved
        rec["sinr_db"][:, slot] = sinr
        rec["rssi_dbm"][:, slot] = rssi
        rec["delivered"][:, slot] = delivered
        rec["delivered_bits"][:, slot] = np.where(sending, cfg.bits_per_slot * success, 0.0)
        rec["transmit_energy_j"][:, slot] = self._slot_energy[level]
        rec["motion_energy_j"][:, slot] = np.where(moved, self._move_energy, 0.0)
        rec["power_level"][:, slot] = level
        rec["move"][:, slot] = np.where(moved, move, 0)
        rec["distance_m"][:, slot] = np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1])
        return rssi, sinr, delivered, rate

    def _memory_bytes(self) -> np.ndarray:
        """(S, 2) A's and B's learner bytes at the iteration's end (0 without learners)."""
        out = np.zeros((self.n, 2), np.int64)
        if self.policy == "learn":
            for j, stacked in enumerate((self.agents_a, self.agents_b)):
                for i in range(self.n):
                    out[i, j] = stacked.stack.memory_bytes(i)
        return out

    # --- results ------------------------------------------------------------------------

    def results(self) -> list[LinkResult]:
        """Every seed's :class:`LinkResult`, in seed order; its learners read out of the
        stacks as ordinary learners."""
        cfg = self.config
        out = []
        k = cfg.interferers
        for i, (seed, scenario) in enumerate(zip(self.seeds, self.scenarios, strict=True)):
            arrays = {
                name: np.stack([rec[name][i] for rec in self._records])
                if self._records
                else np.zeros((0, cfg.slots))
                for name in SLOT_ARRAYS
            }
            memory = np.array([m[i] for m in self._memory], dtype=np.int64).reshape(-1, 2)
            learners = (None, None)
            if self.policy == "learn":
                learners = (self.agents_a.stack.learner(i), self.agents_b.stack.learner(i))
            jamming = None
            if self.jammers:
                jamming = (
                    np.stack([j[i] for j in self._jamming])
                    if self._jamming
                    else np.zeros((0, cfg.slots, k))
                )
            out.append(
                LinkResult(
                    learners=learners,
                    learner_kind=self.learner_kind,
                    policy=self.policy,
                    seed=seed,
                    memory_bytes_a=memory[:, 0],
                    memory_bytes_b=memory[:, 1],
                    wall_time_s=self._wall / self.n,
                    idle_energy_per_slot_j=scenario.idle_energy_per_slot_j,
                    interferer_levels=jamming,
                    **arrays,
                )
            )
        return out


def run_link_seeds(
    config: LinkConfig | None = None,
    arm: str = "madqrl",
    seeds: Sequence[int] = (0,),
    iterations: int = 1,
    *,
    device: str = "cpu",
    chunk: int | None = None,
) -> list[LinkResult]:
    """Run ``iterations`` episodes of one arm for every seed of ``seeds`` as one batch;
    each seed's result equals ``run_link(config, arm, seed, iterations)``'s (see the
    module). ``device``: where the stacked MADQRL networks run."""
    if iterations < 1:
        raise ValueError(f"iterations must be >= 1, got {iterations}")
    batch = LinkSeeds(config, arm, seeds, device=device, chunk=chunk)
    if batch.learner_kind == "madqrl" and batch.policy == "learn":
        batch.config.check_memory(iterations)
    for _ in range(iterations):
        batch.run_iteration()
    return batch.results()
