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

Robots A and B are SMCA minds (:func:`fungus_world.radio_minds.radio_mind`, the factory
the field's robots come from): a reflexive layer whose guard refuses a move off the field
or out of B's roam disc, and a learning layer whose agent picks A's power or B's move.
Arms (:data:`ARMS`), all on the same channel of a seed: ``madqrl`` (MADQRL-SMCA: minds
whose learning layers hold MADQRL), ``qlearning`` (a sparse table over the same quantised
mu), ``qlearning-compact`` (a dense table over the quantised current t), ``full-power``
(minds without a learning layer: A at level L, B never moves), ``random`` (the learning
agents choosing uniformly) and ``oracle`` (not a learner: it knows each slot's true
channel and the shadowing map, :mod:`fungus_world.link.oracle`).

What a slot delivers: A streams ``bits_per_slot`` bits in 8000-bit packets that all see
the slot's SINR; the delivered bits are their expected goodput (bits x packet success
probability), and ``delivered`` (the success the learners' feedback and the success
rate count) is the fate of the slot's first packet, drawn by the channel. A silent slot
(level 0) delivers nothing, costs nothing and reports the SINR floor.

A slot is three plain steps, each a function of the iteration's :class:`LinkSlotState`
and the last reading: :meth:`LinkScenario.percepts` (what A and B sense), the minds'
``decide`` (the learners' act and observe), :meth:`LinkScenario.play_slot` (the world's
side); so slots of many seeds can be stacked step by step.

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
from types import MappingProxyType
from typing import Literal

import numpy as np

from fungus_world.link.config import LinkConfig
from fungus_world.link.result import SLOT_ARRAYS, LinkResult, window_summary
from fungus_world.link.slot_state import LinkSlotState
from fungus_world.radio import RadioChannel, move_energy_j, transmit_energy_j
from fungus_world.radio.report import HEADLINE_KEYS, headline_first
from fungus_world.radio_learning import ARMS as RADIO_ARMS
from fungus_world.radio_learning import LEARNER_KINDS
from fungus_world.radio_minds import MobilityRole, PowerRole, learning_agents, radio_mind
from smca.core import Layer, Mind, Move, Percept, RadioReading
from smca.core.action import MOVE_OFFSETS
from smca.learning import Learner, make_learner
from smca.reflexive.guard import StrictGuard

Policy = Literal["learn", "random", "full-power", "oracle"]
_PLACEMENT_TRIES = 1000
POLICIES: tuple[str, ...] = ("learn", "random", "full-power", "oracle")
ARMS = RADIO_ARMS  # the link runs every arm of the radio scenarios

_LEGEND = MappingProxyType({"open": 0})
_OPEN = np.zeros((3, 3), dtype=np.int64)
_FREE = np.zeros((3, 3), dtype=bool)
for _array in (_OPEN, _FREE):
    _array.setflags(write=False)
_WINDOW_CELL = [(1 + MOVE_OFFSETS[Move(m)][0], 1 + MOVE_OFFSETS[Move(m)][1]) for m in range(1, 9)]
"""The 3 x 3 window cell of each of B's moves 1..8 (north up)."""


def arm_policy(arm: str) -> tuple[str, str]:
    """(learner kind, policy) of an arm; the kind is "madqrl" for the policies."""
    if arm in LEARNER_KINDS:
        return arm, "learn"
    if arm in ("random", "full-power", "oracle"):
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
        if learners is not None:
            if policy != "learn":
                raise ValueError("learners are given, so the policy must be 'learn'")
            wanted = (cfg.power_actions, cfg.moves + 1)
            if (learners[0].n_actions, learners[1].n_actions) != wanted:
                raise ValueError(f"the learners need {wanted[0]} and {wanted[1]} actions")
        self.interferer_learners: list[Learner] = []
        if cfg.interferer == "adaptive":
            seeds = [int(s.generate_state(1)[0]) for s in learner_seq.spawn(cfg.interferers)]
            self.interferer_learners = [make_learner(cfg.interferer_config(s)) for s in seeds]
        mind_seeds = learner_seq.spawn(2)
        self.mind_a, self.mind_b = self._minds(learners, (seed_a, seed_b), mind_seeds)
        self.learner_a: Learner | None = None
        self.learner_b: Learner | None = None
        if policy == "learn":
            self.learner_a = learning_agents(self.mind_a)[0].learner
            self.learner_b = learning_agents(self.mind_b)[0].learner
        self._slot_energy = self._slot_energies()
        self.oracle = None
        if policy == "oracle":
            from fungus_world.link.oracle import LinkOracle

            self.oracle = LinkOracle(self)
        self._interferer_levels = np.zeros(cfg.interferers, dtype=np.int64)
        self._power_dbm = cfg.radio.tx_power_dbm(np.arange(cfg.power_levels + 1))
        """The dBm of every level 0..L, as tx_power_dbm computes each (read every slot)."""
        self._power_dbm.setflags(write=False)
        self._bits_per_slot, self._slot_s = cfg.bits_per_slot, cfg.slot_s  # read every slot
        angles = 2.0 * np.pi * np.arange(cfg.moves) / cfg.moves
        self._steps = cfg.step_length_m * np.stack(
            [np.zeros(2), *np.stack([np.sin(angles), np.cos(angles)], axis=1)]
        )
        self._step_list = [(float(x), float(y)) for x, y in self._steps[1:]]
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
        m = self.slot_measurement(
            self.channel, self._traffic, a, b, interferers, level, interferer_levels
        )
        sinr = max(float(m.sinr_db[0]), self.config.sinr_floor_db)
        delivered = bool(m.delivered[0]) and level > 0
        return float(m.rssi_dbm[0]), sinr, delivered, float(m.success_probability[0])

    def slot_measurement(
        self,
        channel: RadioChannel,
        traffic: np.random.Generator,
        a: np.ndarray,
        b: np.ndarray,
        interferers: np.ndarray,
        level: int,
        interferer_levels: np.ndarray | None = None,
    ):
        """The channel's measurement of a slot at A's ``level``, the interferers' activity
        and levels drawn from ``traffic`` (an oracle passes copies to look ahead)."""
        cfg = self.config
        k = cfg.interferers
        active = traffic.random(k) < cfg.interferer_activity
        levels = traffic.integers(1, cfg.power_levels + 1, k)
        if interferer_levels is not None:
            active, levels = interferer_levels > 0, interferer_levels
            self._check_levels(levels)
        self._check_levels(level)
        power = np.where(active, self._power_dbm[levels], -np.inf)
        return channel.measure(
            a,
            b,
            self._power_dbm[level],
            interferers if k else None,
            power if k else None,
            link_ids=("ab",),
            dt_s=cfg.slot_s,
        )

    def _check_levels(self, levels: int | np.ndarray) -> None:
        """Refuse a power level outside 0..L (as tx_power_dbm does)."""
        top = self.config.power_levels
        if isinstance(levels, int | np.integer) or np.ndim(levels) == 0:
            ok = 0 <= levels <= top
        else:
            ok = not len(levels) or (levels.min() >= 0 and levels.max() <= top)
        if not ok:
            raise ValueError(f"power level must lie in 0..{top}")

    # --- the robots' minds ----------------------------------------------------------------
    def _minds(
        self,
        learners: tuple[Learner, Learner] | None,
        seeds: tuple[int, int],
        mind_seeds: list[np.random.SeedSequence],
    ) -> tuple[Mind, Mind]:
        """A's and B's minds for the policy: learning layers driven by the learner kind
        (``learn``), by uniform choices (``random``; one generator for both robots), or
        none (``full-power``, ``oracle``: the world's full power, B stays)."""
        cfg = self.config
        chooser = {"learn": self.learner_kind, "random": "uniform"}.get(self.policy)
        robot = {"transmitter": "a", "receiver": "b"}
        given = dict(zip(("transmitter", "receiver"), learners or (None, None), strict=True))

        def config_of(role: str, n_actions: int, seed: int):
            if given[role] is not None:
                return given[role]
            return cfg.learner_config(robot[role], self.learner_kind, seed)

        power = PowerRole(
            cfg.power_levels,
            silent_level=cfg.silent_level,
            utility=cfg.transmitter_utility,
            power_cost_db=cfg.power_cost_db,
            power_cost_mbps=cfg.power_cost_mbps,
            link_rate_mbps=cfg.radio.bit_rate_bps / 1e6,
            sinr_floor_db=cfg.sinr_floor_db,
        )
        mobility = MobilityRole("receiver", cfg.move_cost_db, cfg.sinr_floor_db)
        name = self.arm
        uniform = self._policy_rng if chooser == "uniform" else None
        a = radio_mind(
            [Layer("reflexive", [StrictGuard()])],
            chooser,
            config_of,
            power=power,
            seeds=(seeds[0], 0),
            mind_seed=mind_seeds[0],
            name=f"A-{name}",
            uniform_rng=uniform,
        )
        b = radio_mind(
            [Layer("reflexive", [StrictGuard()])],
            chooser,
            config_of,
            mobility=mobility,
            seeds=(0, seeds[1]),
            mind_seed=mind_seeds[1],
            name=f"B-{name}",
            uniform_rng=uniform,
        )
        return a, b

    def percepts(self, state: LinkSlotState) -> tuple[Percept, Percept]:
        """What A and B sense at the start of a slot: the last slot's reading (A's from B
        on the ideal feedback channel: the acknowledgement and the delivered rate) and,
        for B, which of its moves its plot allows."""
        reading = RadioReading(state.rssi, state.sinr, state.delivered)
        common = dict(
            cycle=state.slot,
            heading=Move.N,
            energy=1.0,
            energy_cap=1.0,
            diseased=False,
            window=_OPEN,
            robots=_FREE,
            legend=_LEGEND,
            radius=1,
            radio=reading,
        )
        a = Percept(
            position=(0, 0),
            blocked=_FREE,
            extras=MappingProxyType(
                {
                    "pending_messages": 1,
                    "transmitted": state.level > 0,
                    "delivered_rate_mbps": state.delivered_rate_mbps,
                }
            ),
            **common,
        )
        blocked = np.zeros((3, 3), dtype=bool)
        for (r, c), ok in zip(_WINDOW_CELL, self._allowed_moves(state), strict=True):
            blocked[r, c] = not ok
        b = Percept(
            position=(int(round(state.b[1])), int(round(state.b[0]))),
            blocked=blocked,
            extras=MappingProxyType(
                {"incoming": 1, "heard": True, "reception": reading, "moved": state.moved}
            ),
            **common,
        )
        return a, b

    def move_allowed(self, targets: np.ndarray, home: np.ndarray) -> np.ndarray:
        """(n,) whether B may stand at each of ``targets`` (n, 2): inside the field and,
        with ``roam_radius_m``, within it of ``home``."""
        cfg = self.config
        size = cfg.field_size_m
        ok = np.all((targets >= 0.0) & (targets <= size), axis=-1)
        if cfg.roam_radius_m is not None:
            offset = targets - home
            ok &= np.hypot(offset[..., 0], offset[..., 1]) <= cfg.roam_radius_m + 1e-9
        return ok

    def _may_stand(self, target: np.ndarray, home: np.ndarray) -> bool:
        """:meth:`move_allowed` of one target (2,), on Python floats: the same comparisons
        and numpy's hypot of the same differences."""
        cfg = self.config
        size, roam = cfg.field_size_m, cfg.roam_radius_m
        x, y = float(target[0]), float(target[1])
        ok = 0.0 <= x <= size and 0.0 <= y <= size
        if ok and roam is not None:
            ok = float(np.hypot(x - float(home[0]), y - float(home[1]))) <= roam + 1e-9
        return bool(ok)

    def _allowed_moves(self, state: LinkSlotState) -> list[bool]:
        """:meth:`move_allowed` of B's 8 moves from where it stands, in plain floats (the
        percept's window is built every slot)."""
        cfg = self.config
        size, roam = cfg.field_size_m, cfg.roam_radius_m
        bx, by = float(state.b[0]), float(state.b[1])
        hx, hy = float(state.home[0]), float(state.home[1])
        out = []
        for dx, dy in self._step_list:
            x, y = bx + dx, by + dy
            ok = 0.0 <= x <= size and 0.0 <= y <= size
            if ok and roam is not None:
                ok = math.hypot(x - hx, y - hy) <= roam + 1e-9
            out.append(ok)
        return out

    def _decide(self, percepts: tuple[Percept, Percept]) -> tuple[int, int]:
        """(A's power level, B's move) the minds choose for the slot."""
        action_a = self.mind_a.decide(percepts[0])
        action_b = self.mind_b.decide(percepts[1])
        level = action_a.power_level
        return (self.config.power_levels if level is None else int(level)), int(action_b.move)

    def _conclude(self, percepts: tuple[Percept, Percept]) -> None:
        """The iteration's end: the minds learn the last slot's outcome, then end."""
        for mind, percept in zip((self.mind_a, self.mind_b), percepts, strict=True):
            for agent in learning_agents(mind):
                agent.conclude(percept, mind.state)
            mind.end(died=False)

    @property
    def move_steps(self) -> np.ndarray:
        """(moves + 1, 2): B's displacement in metres for each move code (0: stay)."""
        return self._steps

    @property
    def energy_per_move_j(self) -> float:
        """The motion energy of one of B's steps."""
        return self._move_energy

    @property
    def idle_energy_per_slot_j(self) -> float:
        """Both robots' idle energy over one slot, which the summary's whole-robot energy
        and ``energy_efficiency`` count."""
        return self._idle_energy_per_slot

    @property
    def traffic(self) -> np.random.Generator:
        """The generator of the interferers' traffic (activity and levels), which the
        slots draw from in turn: an oracle rehearses a slot on a copy of it."""
        return self._traffic

    def slot_energy_j(self, level: int | np.ndarray) -> np.ndarray:
        """A's energy for a slot at ``level``: radiated power / eta_PA and, while it
        sends, the circuit's power."""
        return np.asarray(self._slot_energy)[np.asarray(level)]

    def _slot_energies(self) -> list[float]:
        """:meth:`slot_energy_j` of every level 0..L, computed once."""
        radio, slot_s = self.config.radio, self.config.slot_s
        out = []
        for level in range(self.config.power_levels + 1):
            energy = float(
                transmit_energy_j(radio.tx_power_dbm(level), slot_s, radio.pa_efficiency)
            )
            if level > 0:
                energy += radio.circuit_power_w * slot_s
            out.append(energy)
        return out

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
        rate = self._bits_per_slot * success / self._slot_s / 1e6 if level > 0 else 0.0
        return rate - cfg.power_cost_mbps * level

    def _interferer_utility(self, rssi: float, sinr: float, level: int) -> float:
        """Eq. 3, v_R = -RSSI - D_K z, or the jammer's -SINR - D_K z."""
        cfg = self.config
        heard = rssi if cfg.interferer_utility == "eq3" else sinr
        return -heard - cfg.interferer_cost_db * level

    # --- one iteration --------------------------------------------------------------------
    def begin_iteration(self) -> LinkSlotState:
        """Place the robots, start fresh fading, reset the minds (learners keep what they
        learned), and read the probe packet at full power (not counted)."""
        cfg = self.config
        a, b, interferers = self._place()
        self.channel.forget_links()
        for mind in (self.mind_a, self.mind_b):
            mind.reset()
        for learner in self.interferer_learners:
            learner.begin_episode()
        rssi, sinr, _, _ = self._measure(a, b, interferers, cfg.power_levels)  # probe
        state = LinkSlotState(a, b, b.copy(), interferers, rssi, sinr)
        if self.oracle is not None:
            self.oracle.begin_iteration(state)
        return state

    def play_slot(
        self, state: LinkSlotState, level: int, move: int, jam: np.ndarray | None = None
    ) -> dict[str, float]:
        """The world's side of one slot: B's move (refused off the field or its plot), the
        channel's measurement at A's ``level``, energies and utilities. Updates ``state``
        to the slot's reading; returns the slot's record (:data:`SLOT_ARRAYS`)."""
        cfg = self.config
        moved = False
        if move:
            target = state.b + self._steps[move]
            if self._may_stand(target, state.home):
                state.b, moved = target, True
        if self.oracle is not None:
            level = self.oracle.level(state)
        rssi, sinr, delivered, success = self._measure(
            state.a, state.b, state.interferers, level, jam
        )
        bits, slot_s = self._bits_per_slot, self._slot_s
        rate = bits * success / slot_s / 1e6 if level > 0 else 0.0
        record = {
            "utility_a": self.transmitter_utility(level, sinr, success),
            "utility_b": sinr - cfg.move_cost_db * moved,
            "sinr_db": sinr,
            "rssi_dbm": rssi,
            "delivered": delivered,
            "delivered_bits": bits * success if level > 0 else 0.0,
            "transmit_energy_j": self._slot_energy[level],
            "motion_energy_j": self._move_energy if moved else 0.0,
            "power_level": level,
            "move": move if moved else 0,
            "distance_m": float(np.hypot(*(state.b - state.a))),
        }
        state.rssi, state.sinr, state.delivered = rssi, sinr, delivered
        state.delivered_rate_mbps, state.level, state.moved = rate, level, moved
        state.slot += 1
        return record

    def run_iteration(self) -> dict[str, float]:
        """Run one episode of T slots; returns its summary."""
        started = time.perf_counter()
        cfg = self.config
        slots = cfg.slots
        rec = {
            name: np.zeros(slots, dtype=bool if name == "delivered" else np.float64)
            for name in SLOT_ARRAYS
        }
        state = self.begin_iteration()
        jamming = np.zeros((slots, cfg.interferers), dtype=np.int16)
        for slot in range(slots):
            observation = state.observation
            if self.oracle is not None:
                level, move = cfg.power_levels, self.oracle.move(state)
            else:
                level, move = self._decide(self.percepts(state))
            jam = self._jam(observation)
            record = self.play_slot(state, level, move, jam)
            if jam is not None:
                jamming[slot] = jam
                next_observation = state.observation
                for z, learner in zip(jam.tolist(), self.interferer_learners, strict=True):
                    value = self._interferer_utility(state.rssi, state.sinr, z)
                    learner.observe(observation, z, value, next_observation)
            for name, value in record.items():
                rec[name][slot] = value
        if self.oracle is None:
            self._conclude(self.percepts(state))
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
    if scenario.learner_kind == "madqrl" and scenario.policy == "learn":
        scenario.config.check_memory(iterations)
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
