"""The paper's link scenario: robot A picks a transmit power, robot B picks where to stand.

One slot (Algorithm 1, with both robots learning at once from the shared feedback):

1. both robots observe t(l) = [RSSI(l-1), SINR(l-1)] of the previous slot (B measures it
   on what it receives and reports it to A on the feedback channel, here ideal);
2. A picks a power level y in 1..L (eq. 1; 0 = silence too with ``silent_level``), B,
   the receiver, picks stay or one of N moves of ``step_length_m`` (eq. 2; a move off the
   field or out of B's ``roam_radius_m`` is refused: B stays and pays nothing);
3. the channel measures the slot: path loss, the seed's shadowing map, fading, and the
   K interferers: active this slot at a random power (level 1..L), or, with
   ``interferer="adaptive"``, each at the level its own Q-table picks for eq. 3;
4. utilities v_A = SINR - D_U y and v_B = SINR - D_S [moved] (eq. 7, notes 1.5), and
   each learner is shown its transition.

Arms (:data:`ARMS`), all on the same channel of a seed: ``madqrl``, ``qlearning`` (a
sparse table over the same quantised mu), ``qlearning-compact`` (a dense table over the
quantised current t), ``full-power`` (A at level L, B never moves) and ``random``
(uniform levels and moves).

What a slot delivers: A streams ``bits_per_slot`` bits in 8000-bit packets that all see
the slot's SINR; the delivered bits are their expected goodput (bits x packet success
probability), and ``delivered`` (the success the learners' feedback and the success
rate count) is the fate of the slot's first packet, drawn by the channel. A silent slot
(level 0) delivers nothing, costs nothing and reports the SINR floor.

An iteration is an episode of T slots. Learners persist across iterations; every iteration
places A, B and (with ``interferer_placement="per_iteration"``) the interferers afresh
and starts a fresh fading state, while the shadowing map stays that of the seed, so what
a learner learns about good and bad spots stays true. The first observation of an
iteration is a probe packet at full power (not counted).

Seeds: ``SeedSequence(seed)`` is split into channel (shadowing, fading, delivery),
placement, learner (learners, and the random policy's choices) and traffic (interferer
activity and power) streams. The channel and traffic streams draw the same numbers
whatever the robots do, so two policies run on one seed meet the same channel, and
learners replaying a seed (``learners=``) meet the conditions of its first iterations.
"""

from __future__ import annotations

import math
import time
from typing import Literal

import numpy as np

from fungus_world.link.config import LinkConfig
from fungus_world.link.presets import LEARNER_KINDS
from fungus_world.link.result import SLOT_ARRAYS, LinkResult, window_summary
from fungus_world.radio import RadioChannel, move_energy_j, transmit_energy_j
from fungus_world.radio.report import HEADLINE_KEYS, headline_first
from smca.learning import Learner, make_learner

Policy = Literal["learn", "random", "full-power"]
_PLACEMENT_TRIES = 1000
POLICIES: tuple[str, ...] = ("learn", "random", "full-power")
ARMS: tuple[str, ...] = ("madqrl", "qlearning", "qlearning-compact", "full-power", "random")
"""The arms of the experiment: three learners and two policies without learning."""


def arm_policy(arm: str) -> tuple[str, str]:
    """(learner kind, policy) of an arm; the kind is "madqrl" for the policies."""
    if arm in LEARNER_KINDS:
        return arm, "learn"
    if arm in ("random", "full-power"):
        return "madqrl", arm
    raise ValueError(f"unknown arm {arm!r}; use one of {', '.join(ARMS)}")


class LinkScenario:
    """Robots A and B, K interferers, one channel and (for ``policy="learn"``) two learners.

    Call :meth:`run_iteration` once per iteration, then :meth:`result`. ``learners`` (A's,
    B's) continues with learners trained elsewhere, e.g. to replay a seed's iterations
    with trained learners: the channel, placements and traffic are those of the seed.
    """

    def __init__(
        self,
        config: LinkConfig | None = None,
        arm: str = "madqrl",
        seed: int = 0,
        policy: Policy | None = None,
        learners: tuple[Learner, Learner] | None = None,
    ) -> None:
        learner_kind, arm_default = arm_policy(arm)
        policy = arm_default if policy is None else policy
        if policy not in POLICIES:
            raise ValueError(f"unknown policy {policy!r}; use one of {', '.join(POLICIES)}")
        self.config = config if config is not None else LinkConfig()
        self.learner_kind = learner_kind
        self.policy = policy
        self.arm = learner_kind if policy == "learn" else policy
        self.seed = seed
        cfg = self.config
        channel_seq, placement_seq, learner_seq, traffic_seq = np.random.SeedSequence(seed).spawn(4)
        size = cfg.field_size_m
        self.channel = RadioChannel(cfg.radio, size, size, np.random.default_rng(channel_seq))
        self._placement = np.random.default_rng(placement_seq)
        self._traffic = np.random.default_rng(traffic_seq)
        self._policy_rng = np.random.default_rng(learner_seq.spawn(1)[0])
        seed_a, seed_b = (int(s.generate_state(1)[0]) for s in learner_seq.spawn(2))
        self.learner_a: Learner | None = None
        self.learner_b: Learner | None = None
        if learners is not None:
            if policy != "learn":
                raise ValueError("learners are given, so the policy must be 'learn'")
            self.learner_a, self.learner_b = learners
            wanted = (cfg.power_actions, cfg.moves + 1)
            if (self.learner_a.n_actions, self.learner_b.n_actions) != wanted:
                raise ValueError(f"the learners need {wanted[0]} and {wanted[1]} actions")
        elif policy == "learn":
            self.learner_a = make_learner(cfg.learner_config("a", learner_kind, seed_a))
            self.learner_b = make_learner(cfg.learner_config("b", learner_kind, seed_b))
        self.interferer_learners: list[Learner] = []
        if cfg.interferer == "adaptive":
            seeds = [int(s.generate_state(1)[0]) for s in learner_seq.spawn(cfg.interferers)]
            self.interferer_learners = [make_learner(cfg.interferer_config(s)) for s in seeds]
        self._interferer_levels = np.zeros(cfg.interferers, dtype=np.int64)
        angles = 2.0 * np.pi * np.arange(cfg.moves) / cfg.moves
        self._steps = cfg.step_length_m * np.stack(
            [np.zeros(2), *np.stack([np.sin(angles), np.cos(angles)], axis=1)]
        )
        self._move_energy = float(move_energy_j(cfg.radio, cfg.step_length_m))
        self._idle_energy_per_slot = 2.0 * cfg.robot_idle_power_w * cfg.slot_s
        self._interferers: np.ndarray | None = None
        self._records: list[dict[str, np.ndarray]] = []
        self._jamming: list[np.ndarray] = []
        self._memory: list[tuple[int, int]] = []
        self._wall = 0.0

    # --- placement ------------------------------------------------------------------------
    def _place(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A, B and the interferers for a new iteration: B inside the field, at a start
        distance in range and, if ``start_snr_db`` is set, on a link of that mean SNR."""
        cfg, rng = self.config, self._placement
        size = cfg.field_size_m
        low, high = cfg.start_distance_m
        full_power = float(cfg.radio.tx_power_dbm(cfg.power_levels))
        fallback = None
        for _ in range(_PLACEMENT_TRIES):
            a = rng.uniform(0.0, size, 2)
            d = rng.uniform(low, high)
            angle = rng.uniform(0.0, 2.0 * np.pi)
            b = a + d * np.array([math.sin(angle), math.cos(angle)])
            if not np.all((b >= 0.0) & (b <= size)):
                continue
            fallback = (a, b)
            if cfg.start_snr_db is None:
                break
            snr = (
                float(self.channel.mean_received_power_dbm(a, b, full_power))
                - cfg.radio.noise_floor_dbm
            )
            if cfg.start_snr_db[0] <= snr <= cfg.start_snr_db[1]:
                break
        else:  # no start met the SNR band: keep the last one inside the field
            if fallback is None:  # pragma: no cover - a range fitting the field is always found
                fallback = (np.full(2, size / 2.0), np.full(2, size / 2.0) + [0.0, low])
            a, b = fallback
        if cfg.interferer_placement == "per_iteration" or self._interferers is None:
            self._interferers = rng.uniform(0.0, size, (cfg.interferers, 2))
        return a, b, self._interferers

    # --- one slot's channel -----------------------------------------------------------------
    def _measure(
        self,
        a: np.ndarray,
        b: np.ndarray,
        interferers: np.ndarray,
        level: int,
        interferer_levels: np.ndarray | None = None,
    ) -> tuple[float, float, bool, float]:
        """(RSSI dBm, reported SINR dB, delivered, packet success probability) of a slot.
        ``interferer_levels`` (adaptive interferers) replace the random traffic's levels;
        the traffic stream draws the same numbers either way."""
        cfg = self.config
        k = cfg.interferers
        active = self._traffic.random(k) < cfg.interferer_activity
        levels = self._traffic.integers(1, cfg.power_levels + 1, k)
        if interferer_levels is not None:
            active, levels = interferer_levels > 0, interferer_levels
        power = np.where(active, cfg.radio.tx_power_dbm(levels), -np.inf)
        m = self.channel.measure(
            a,
            b,
            cfg.radio.tx_power_dbm(level),
            interferers if k else None,
            power if k else None,
            link_ids=("ab",),
            dt_s=cfg.slot_s,
        )
        sinr = max(float(m.sinr_db[0]), cfg.sinr_floor_db)
        delivered = bool(m.delivered[0]) and level > 0
        return float(m.rssi_dbm[0]), sinr, delivered, float(m.success_probability[0])

    # --- choosing -------------------------------------------------------------------------
    def _choose(self, observation: np.ndarray) -> tuple[int, int]:
        """(A's action, B's move) of the slot; A's action indexes its levels."""
        cfg = self.config
        if self.policy == "random":
            rng = self._policy_rng
            return int(rng.integers(cfg.power_actions)), int(rng.integers(cfg.moves + 1))
        if self.policy == "full-power":
            return cfg.action_of(cfg.power_levels), 0
        assert self.learner_a is not None and self.learner_b is not None
        return self.learner_a.act(observation), self.learner_b.act(observation)

    def _jam(self, observation: np.ndarray) -> np.ndarray | None:
        """The adaptive interferers' levels for the slot (None: random traffic)."""
        if not self.interferer_learners:
            return None
        for i, learner in enumerate(self.interferer_learners):
            self._interferer_levels[i] = learner.act(observation)
        return self._interferer_levels

    def transmitter_utility(self, level: int, sinr: float, success: float) -> float:
        """A's utility of a slot at ``level``: SINR - D_U y, or rate - D_U' y (Mb/s)."""
        cfg = self.config
        if cfg.transmitter_utility == "sinr":
            return sinr - cfg.power_cost_db * level
        rate = cfg.bits_per_slot * success / cfg.slot_s / 1e6 if level > 0 else 0.0
        return rate - cfg.power_cost_mbps * level

    def _interferer_utility(self, rssi: float, sinr: float, level: int) -> float:
        """Eq. 3, v_R = -RSSI - D_K z, or the jammer's -SINR - D_K z."""
        cfg = self.config
        heard = rssi if cfg.interferer_utility == "eq3" else sinr
        return -heard - cfg.interferer_cost_db * level

    # --- one iteration --------------------------------------------------------------------
    def run_iteration(self) -> dict[str, float]:
        """Run one episode of T slots; returns its summary."""
        started = time.perf_counter()
        cfg = self.config
        size = cfg.field_size_m
        slots = cfg.slots
        rec = {
            name: np.zeros(slots, dtype=bool if name == "delivered" else np.float64)
            for name in SLOT_ARRAYS
        }
        a, b, interferers = self._place()
        home = b.copy()
        roam = cfg.roam_radius_m
        self.channel.forget_links()
        for learner in (self.learner_a, self.learner_b, *self.interferer_learners):
            if learner is not None:
                learner.begin_episode()
        rssi, sinr, _, _ = self._measure(a, b, interferers, cfg.power_levels)  # probe
        observation = np.array([rssi, sinr])
        bits_per_slot = cfg.bits_per_slot
        slot_s = cfg.slot_s
        radio = cfg.radio
        jamming = np.zeros((slots, cfg.interferers), dtype=np.int16)
        for slot in range(slots):
            action, move = self._choose(observation)
            level = cfg.level_of(action)
            jam = self._jam(observation)
            moved = False
            if move:
                target = b + self._steps[move]
                inside = bool(np.all((target >= 0.0) & (target <= size)))
                if inside and (roam is None or np.hypot(*(target - home)) <= roam + 1e-9):
                    b, moved = target, True
            rssi, sinr, delivered, success = self._measure(a, b, interferers, level, jam)
            tx_energy = float(
                transmit_energy_j(radio.tx_power_dbm(level), slot_s, radio.pa_efficiency)
            )
            if level > 0:
                tx_energy += radio.circuit_power_w * slot_s
            utility_a = self.transmitter_utility(level, sinr, success)
            utility_b = sinr - cfg.move_cost_db * moved
            next_observation = np.array([rssi, sinr])
            if self.learner_a is not None and self.learner_b is not None:
                self.learner_a.observe(observation, action, utility_a, next_observation)
                self.learner_b.observe(observation, move, utility_b, next_observation)
            if jam is not None:
                jamming[slot] = jam
                for z, learner in zip(jam.tolist(), self.interferer_learners, strict=True):
                    value = self._interferer_utility(rssi, sinr, z)
                    learner.observe(observation, z, value, next_observation)
            observation = next_observation
            rec["utility_a"][slot] = utility_a
            rec["utility_b"][slot] = utility_b
            rec["sinr_db"][slot] = sinr
            rec["rssi_dbm"][slot] = rssi
            rec["delivered"][slot] = delivered
            rec["delivered_bits"][slot] = bits_per_slot * success if level > 0 else 0.0
            rec["transmit_energy_j"][slot] = tx_energy
            rec["motion_energy_j"][slot] = self._move_energy if moved else 0.0
            rec["power_level"][slot] = level
            rec["move"][slot] = move if moved else 0
            rec["distance_m"][slot] = float(np.hypot(*(b - a)))
        self._records.append(rec)
        self._jamming.append(jamming)
        memory = tuple(
            0 if learner is None else learner.memory_bytes()
            for learner in (self.learner_a, self.learner_b)
        )
        self._memory.append(memory)
        self._wall += time.perf_counter() - started
        summary = window_summary(rec, self._idle_energy_per_slot)
        summary["iteration"] = len(self._records)
        summary["learner_memory_bytes"] = sum(memory)
        return summary

    def result(self) -> LinkResult:
        """Everything measured so far."""
        arrays = {
            name: np.stack([rec[name] for rec in self._records])
            if self._records
            else np.zeros((0, self.config.slots))
            for name in SLOT_ARRAYS
        }
        memory = np.array(self._memory, dtype=np.int64).reshape(-1, 2)
        k = self.config.interferers
        jamming = np.stack(self._jamming) if self._jamming else np.zeros((0, self.config.slots, k))
        return LinkResult(
            learners=(self.learner_a, self.learner_b),
            learner_kind=self.learner_kind,
            policy=self.policy,
            seed=self.seed,
            memory_bytes_a=memory[:, 0],
            memory_bytes_b=memory[:, 1],
            wall_time_s=self._wall,
            idle_energy_per_slot_j=self._idle_energy_per_slot,
            interferer_levels=jamming if self.interferer_learners else None,
            **arrays,
        )


def run_link(
    config: LinkConfig | None = None,
    arm: str = "madqrl",
    seed: int = 0,
    iterations: int = 1,
    policy: Policy | None = None,
    learners: tuple[Learner, Learner] | None = None,
) -> LinkResult:
    """Run ``iterations`` episodes of one arm (:data:`ARMS`) of the link scenario;
    learners persist across them. ``learners`` continues with given (e.g. trained)
    learners of A and B."""
    if iterations < 1:
        raise ValueError(f"iterations must be >= 1, got {iterations}")
    scenario = LinkScenario(config, arm, seed, policy, learners)
    for _ in range(iterations):
        scenario.run_iteration()
    return scenario.result()


SUMMARY_KEYS = HEADLINE_KEYS


def link_summary(
    config: LinkConfig | None = None,
    arm: str = "madqrl",
    seed: int = 0,
    iterations: int = 1,
    policy: Policy | None = None,
) -> dict:
    """Run one arm of the link scenario and return its :meth:`LinkResult.summary` (plain
    numbers; :data:`SUMMARY_KEYS` first)."""
    summary = run_link(config, arm, seed, iterations, policy).summary()
    return headline_first(summary)
