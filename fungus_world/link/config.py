"""Every number of the two-robot link scenario in one validated, frozen model.

Values from the paper or the research notes name their source; the rest say "ours".

Energy, which decides what bits per joule means here:

- A slot lasts as long as one move of robot B (``step_length_m / robot_speed_mps``, 10 s
  with the defaults) and robot A streams for the whole slot at the link's 3 Mb/s, so a
  move and a slot of transmission are charged over the same span with the radio's own
  physics: a 10 m move costs (kappa1 v + kappa2) 10 s = 77 J; a slot of streaming costs
  P_tx 10 s / eta_PA + P_circuit 10 s = 3.3 J + 5 J at full power.
- A move therefore costs about nine slots of full-power streaming: it pays only when it
  buys a lasting SINR gain, while transmit power still moves the energy total by up to
  40 %. With one 8000-bit packet a slot (0.9 mJ) against a 7.7 J/m move, bits per joule
  would count nothing but moves.

Learnability, which decides what the learners can show in a few iterations:

- the shadowing map (8 dB, 20 m decorrelation, all of it at the receiver since A never
  moves) gives B real good and bad spots a move or two apart (steps of half the
  decorrelation distance);
- every iteration starts on a marginal link (``start_snr_db``: 0-6 dB mean SNR at full
  power, against a packet-success cliff near 3 dB), so power and position matter;
- B repositions within ``roam_radius_m`` of its start (its work plot), so an
  iteration's outcome is not decided by where an aimless search happens to drift;
- fading is mild (Rician K = 10 dB, open field) and the K = 2 interferers are active a
  fifth of the time, so one slot's reading says something about the spot.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar, Literal

from pydantic import (
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from fungus_world.link.presets import PresetConfig, deep_merge
from fungus_world.radio import RadioConfig
from fungus_world.radio_learning import (
    LEARNER_KINDS,
    RADIO_LEARNING,
    TUNED_LEARNING,
    RadioLearning,
    TableSettings,
    tuned_epsilon,
)
from smca.finite import FiniteModel
from smca.learning import EpsilonSchedule, MADQRLConfig, TabularQConfig
from smca.learning.madqrl import check_run_memory

DEFAULT_LINK_RADIO = RadioConfig(
    n_power_levels=50,
    slot_duration_s=10.0,
    circuit_power_w=0.5,
    shadowing_sigma_db=8.0,
    shadowing_ends="receiver",
    rician_k_db=10.0,
    shadowing_decorrelation_m=20.0,
    shadowing_resolution_m=5.0,
)
"""The radio of the link scenario: the radio defaults except L = 50 power levels (the
paper's eq. 1) and (ours) a 10 s slot (one move), 0.5 W of radio circuit power while
transmitting, shadowing of 8 dB (the notes' upper end), 20 m decorrelation (their lower
end) on a 5 m map, all at the receiver, and Rician K = 10 dB (the notes' open-field LOS)."""

LINK_LEARNING = RADIO_LEARNING
"""The link's learners: the one learner configuration of both scenarios
(:data:`fungus_world.radio_learning.RADIO_LEARNING`, the paper preset), read, not copied.
Both robots decide every slot, so a learner makes T = 100 decisions an iteration and its
epsilon reaches its floor in ten iterations, well before the first reported one (25)."""

RING_E_LEARNING: dict[str, Any] = {"madqrl": {"replay_capacity": 2000}}
"""A ``learning`` table that bounds MADQRL's experience memory E to a ring of 2000, as the
paper preset had it before E followed Algorithm 1 (unbounded); the link records made
before then reproduce with it (the ablation of the memory)."""

SHARED_LINK_LEARNING: dict[str, Any] = {
    "madqrl": {
        "gamma": 0.6,
        "learning_rate": 0.001,
        "reward_scale": 1.0,
        "replay_capacity": 2000,
        "transmitter": {"gamma": None, "step": None, "reward_scale": None},
        "receiver": {"gamma": None, "step": None, "reward_scale": None},
    }
}
"""A ``learning`` table that gives both robots' MADQRL learners the paper preset's earlier
settings: one discount 0.6 (GZHU) and one step 0.001 for both, utilities as given, E a
ring of 2000. The records in ``experiments/results/paper/link-longer`` and
``link-interferer`` were made with it; it is also the ablation of the per-robot
settings."""

LINK_PRESETS: dict[str, dict[str, Any]] = {
    "paper": {},
    "tuned": {
        "radio": {"n_power_levels": 10},
        "silent_level": True,
        "power_cost_db": 0.5,
        "transmitter_utility": "sinr",
        "move_cost_db": 2.0,
        "learning": {
            **TUNED_LEARNING,
            "transmitter_epsilon": tuned_epsilon(11),
            "receiver_epsilon": tuned_epsilon(9),
        },
    },
}
"""Changes to the LinkConfig defaults (the paper preset) that make each preset. tuned: the
link as it was before: 10 power levels with a silent level 0, A's SINR utility with
D_U L = 5 dB, D_S = 2 dB, and the tuned learner engineering
(:data:`~fungus_world.link.presets.TUNED_LEARNING`)."""


def _describe_learner(exc: ValidationError) -> str:
    """One line per error of a learner config, without the union's ``kind`` tag."""
    parts = []
    for error in exc.errors(include_url=False):
        loc = [str(part) for part in error["loc"]]
        message = " ".join(error["msg"].removeprefix("Value error, ").split())
        parts.append(f"{'.'.join(loc)}: {message}" if loc else message)
    return "; ".join(parts)


class LearnerOverrides(FiniteModel):
    """Changes to one robot's learner config beyond the named settings of ``learning``,
    one table per learner kind (e.g. ``[learner_b.madqrl] hidden_units = 90``); the run's
    learner kind picks one."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    madqrl: dict[str, Any] = Field(
        default_factory=dict, description="Fields of MADQRLConfig to change (ours: none)."
    )
    qlearning: dict[str, Any] = Field(
        default_factory=dict, description="Fields of TabularQConfig to change (ours: none)."
    )
    qlearning_compact: dict[str, Any] = Field(
        default_factory=dict, description="Fields of TabularQConfig to change (ours: none)."
    )


class LinkConfig(PresetConfig, FiniteModel):
    """The paper's two robots A (transmitter) and B (receiver, mobile) and K interferers.

    Loaders and the constructor raise :class:`~fungus_world.errors.ConfigError`.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)
    config_name: ClassVar[str] = "link"
    presets: ClassVar[Mapping[str, Mapping[str, Any]]] = LINK_PRESETS

    field_size_m: float = Field(
        1000.0, gt=0, description="Side of the square field (m); the paper's 1000 m x 1000 m."
    )
    radio: RadioConfig = Field(
        DEFAULT_LINK_RADIO,
        description="Physical layer; its n_power_levels is L (see DEFAULT_LINK_RADIO).",
    )
    slots: int = Field(
        100,
        gt=0,
        description="T, slots per iteration (episode); ours (notes 3.3: T = 100-500).",
    )
    silent_level: bool = Field(
        False,
        description="Whether A may also choose level 0 (silence). The paper's eq. 1 has "
        "levels i Q_U / L for i = 1..L only; a silent level is ours.",
    )
    power_cost_db: float = Field(
        0.1,
        ge=0,
        description="D_U, A's cost per power level (dB); ours, D_U L = 5 dB for L = 50 "
        "(notes 1.5: D_U L about 5-10 dB).",
    )
    transmitter_utility: Literal["sinr", "rate"] = Field(
        "rate",
        description="A's utility: 'sinr', v_A = SINR - D_U y (dB; notes 1.5, after the "
        "anti-jamming papers); 'rate', v_A = R - D_U' y with R the slot's delivered rate "
        "(Mb/s, B's acknowledgement, Algorithm 1 step 16) as the IIT-Lab code's u = rate - "
        "C p. The paper gives A no utility; both are ours. 'rate' by default: with SINR in "
        "dB (the log of power) the utility-optimal level is 4.34 / D_U in every state, so "
        "no state-dependent power policy can be learned from it (EXPERIMENTS.md).",
    )
    power_cost_mbps: float = Field(
        0.01,
        ge=0,
        description="D_U' of the 'rate' utility (Mb/s per level); ours: the rate a level's "
        "transmit energy is worth at 1.5 Mbit/J (about full power's radio efficiency): "
        "1.5e6 bit/J x 0.1 W / 50 / 0.3 = 0.01 Mb/s.",
    )
    move_cost_db: float = Field(
        10.0,
        ge=0,
        description="D_S, B's cost of a move in eq. 7 (dB); ours. A move costs the energy "
        "of about nine slots of streaming; at 2 dB (the value before) B moved 8-10 times an "
        "iteration and its moves cost more energy than they bought (EXPERIMENTS.md).",
    )
    moves: int = Field(
        8,
        ge=1,
        description="N, B's move directions (evenly spaced, the first due north); "
        "B's actions are stay + N. Ours: the 8 compass moves of the grid worlds.",
    )
    step_length_m: float = Field(
        10.0,
        gt=0,
        description="Distance of one move of B (m); ours, half the shadowing decorrelation "
        "distance, so a move or two reaches a new shadowing value.",
    )
    roam_radius_m: float | None = Field(
        60.0,
        gt=0,
        description="B repositions within this distance of its start position (its work "
        "plot); a move beyond it is refused like one off the field. None: anywhere in the "
        "field. Ours: without it an iteration's outcome is dominated by where B's search "
        "happens to drift (toward or away from A), not by what B learned.",
    )
    slot_duration_s: float | None = Field(
        None,
        gt=0,
        description="Length of a slot (s): A streams for all of it, B's move fits in it. "
        "None: step_length_m / radio.robot_speed_mps (ours, see the module docstring).",
    )
    oracle_success_target: float = Field(
        0.9,
        gt=0,
        le=1,
        description="The oracle arm sends at the lowest level whose packet success on the "
        "slot's true channel reaches this (else at the level of most expected bits per "
        "joule). Ours.",
    )
    oracle_max_moves: int = Field(
        6,
        ge=0,
        le=12,
        description="The oracle arm considers every spot of B's plot within this many moves "
        "(6 x 10 m covers the 60 m roam disc). Ours.",
    )
    interferers: int = Field(2, ge=0, description="K, other robots on the channel; ours.")
    interferer_placement: Literal["per_seed", "per_iteration"] = Field(
        "per_seed",
        description="'per_seed': the interferers work at fixed spots drawn once per seed, "
        "like the shadowing map; 'per_iteration': drawn afresh with A and B. Ours.",
    )
    interferer_activity: float = Field(
        0.2, ge=0, le=1, description="Probability an interferer transmits in a slot; ours."
    )
    start_distance_m: tuple[float, float] = Field(
        (250.0, 400.0),
        description="Range of A-B start distances (m), drawn uniformly per iteration; ours, "
        "where the link is marginal (mean SNR at full power about 4-10 dB before "
        "shadowing).",
    )
    start_snr_db: tuple[float, float] | None = Field(
        (0.0, 6.0),
        description="B's start is redrawn until the mean SNR of the link at full power "
        "(path loss and shadowing, no fading or interference) lies in this band (dB), so "
        "every iteration starts on a marginal link where power and position matter. None: "
        "any start. Ours; the packet success cliff of BPSK 1/2 with 8000-bit packets lies "
        "near 3 dB SINR.",
    )
    sinr_floor_db: float = Field(
        -30.0,
        description="Reported SINR never goes below this (dB); a silent slot (level 0) "
        "reports it. Ours; keeps observations and utilities finite.",
    )
    robot_idle_power_w: float = Field(
        5.0,
        ge=0,
        description="Power each of A and B draws all the time for its computer, sensors "
        "and idle drive electronics (W); counted only in the whole-robot energy "
        "efficiency. Ours.",
    )
    interferer: Literal["random", "adaptive"] = Field(
        "random",
        description="'random': each interferer transmits with probability "
        "interferer_activity at a uniform level 1..L; 'adaptive': each is a tabular "
        "Q-learner that picks its level 0..L every slot for the utility "
        "interferer_utility. Ours (DESIGN 5).",
    )
    interferer_utility: Literal["eq3", "jammer"] = Field(
        "eq3",
        description="The adaptive interferer's utility: 'eq3', the paper's eq. 3, "
        "v_R = -RSSI - D_K z (RSSI at B in dBm, z its level); 'jammer', the anti-jamming "
        "papers' jammer, v_R = -SINR - D_K z.",
    )
    interferer_cost_db: float = Field(
        0.1, ge=0, description="D_K, the adaptive interferer's cost per level (dB); ours."
    )
    interferer_learning: TableSettings = Field(
        default_factory=TableSettings,
        description="The adaptive interferer's table (alpha, discount, bins of the [RSSI, "
        "SINR] it overhears on B's feedback channel).",
    )
    interferer_epsilon: EpsilonSchedule = Field(
        EpsilonSchedule(start=0.9, end=0.01, decay_steps=1000),
        description="The adaptive interferer's exploration over its decisions (one a slot).",
    )
    learning: RadioLearning = Field(
        LINK_LEARNING,
        description="How A's and B's learners learn (fungus_world.radio_learning: the "
        "one learner configuration of both scenarios).",
    )
    learner_a: LearnerOverrides = Field(
        default_factory=LearnerOverrides, description="Changes to A's learner config."
    )
    learner_b: LearnerOverrides = Field(
        default_factory=LearnerOverrides, description="Changes to B's learner config."
    )

    @field_validator("radio", mode="before")
    @classmethod
    def _onto_default_radio(cls, value: Any) -> Any:
        """A radio table changes only the fields it names of DEFAULT_LINK_RADIO."""
        if isinstance(value, Mapping):
            return {**DEFAULT_LINK_RADIO.model_dump(), **value}
        return value

    @field_validator("learning", mode="before")
    @classmethod
    def _onto_default_learning(cls, value: Any) -> Any:
        """A learning table changes only the settings it names of LINK_LEARNING."""
        if isinstance(value, Mapping):
            return deep_merge(LINK_LEARNING.model_dump(), value)
        return value

    @model_validator(mode="after")
    def _consistent(self) -> LinkConfig:
        low, high = self.start_distance_m
        if not 0 < low <= high:
            raise ValueError("start_distance_m: need 0 < low <= high")
        if high > self.field_size_m:
            raise ValueError("start_distance_m: longer than the field")
        if self.start_snr_db is not None and self.start_snr_db[0] > self.start_snr_db[1]:
            raise ValueError("start_snr_db: need low <= high")
        if self.radio.robot_speed_mps <= 0 and self.slot_duration_s is None:
            raise ValueError("slot_duration_s: needed when radio.robot_speed_mps is 0")
        if self.moves != 8:
            raise ValueError("moves: B is an SMCA mind whose moves are the 8 compass moves")
        for robot in ("a", "b"):
            for kind in LEARNER_KINDS:
                where = f"learner_{robot}.{kind.replace('-', '_')}"
                try:
                    self.learner_config(robot, kind, seed=0)
                except ValidationError as exc:
                    raise ValueError(f"{where}: {_describe_learner(exc)}") from None
                except ValueError as exc:
                    raise ValueError(f"{where}: {exc}") from None
        return self

    # --- derived quantities -------------------------------------------------------------
    @property
    def power_levels(self) -> int:
        """L: level i sends i/L of the maximum power (mW), i = 1..L (0: silent)."""
        return self.radio.n_power_levels

    @property
    def power_actions(self) -> int:
        """A's actions: the levels 1..L, and 0 first if ``silent_level``."""
        return self.power_levels + int(self.silent_level)

    def level_of(self, action: int) -> int:
        """The power level of A's action ``action``."""
        return int(action) + (0 if self.silent_level else 1)

    def action_of(self, level: int) -> int:
        """A's action that sends at power ``level``."""
        if level == 0 and not self.silent_level:
            raise ValueError("level 0 (silence) is not one of A's actions")
        return int(level) - (0 if self.silent_level else 1)

    @property
    def slot_s(self) -> float:
        """Length of one slot (s)."""
        if self.slot_duration_s is not None:
            return self.slot_duration_s
        return self.step_length_m / self.radio.robot_speed_mps

    @property
    def bits_per_slot(self) -> int:
        """Bits A sends in one slot: whole packets at the link rate over the slot."""
        packets = max(int(self.slot_s * self.radio.bit_rate_bps // self.radio.packet_bits), 1)
        return packets * self.radio.packet_bits

    def learner_config(self, robot: str, kind: str, seed: int) -> TabularQConfig | MADQRLConfig:
        """The learner config of robot ``"a"`` (transmitter) or ``"b"`` (receiver) for a
        learner ``kind`` (one of :data:`~fungus_world.link.presets.LEARNER_KINDS`)."""
        if robot not in ("a", "b"):
            raise ValueError(f"robot must be 'a' or 'b', got {robot!r}")
        n_actions = self.power_actions if robot == "a" else self.moves + 1
        role = "transmitter" if robot == "a" else "receiver"
        base = self.learning.learner_config(kind, role, n_actions, seed)
        overrides = getattr(getattr(self, f"learner_{robot}"), kind.replace("-", "_"))
        if not overrides:
            return base
        bad = {"kind", "n_actions"} & set(overrides)
        if bad:
            raise ValueError(f"{', '.join(sorted(bad))} is set by the scenario")
        merged = deep_merge(base.model_dump(), overrides)
        return type(base).model_validate(merged)

    def check_memory(self, iterations: int) -> None:
        """Refuse, in one line (``ValueError``), a run of ``iterations`` whose MADQRL
        learners would outgrow ``max_learner_bytes``: an unbounded E keeps one transition a
        slot, so its size follows from T and the iterations before the run starts."""
        for robot in ("a", "b"):
            config = self.learner_config(robot, "madqrl", 0)
            check_run_memory(config, self.slots * iterations, f"robot {robot.upper()}'s MADQRL")

    def interferer_config(self, seed: int) -> TabularQConfig:
        """The table of one adaptive interferer: its levels 0..L over the overheard t."""
        return self.interferer_learning.learner_config(
            self.power_levels + 1, seed, self.interferer_epsilon
        )

    # --- loading --------------------------------------------------------------------------
