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
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from fungus_world.loading import LoadableConfig
from fungus_world.radio import RadioConfig
from smca.learning import (
    EpsilonSchedule,
    MADQRLConfig,
    StateQuantiser,
    TabularQConfig,
    parse_learner_config,
)

LearnerKind = Literal["qlearning", "madqrl"]
LEARNER_KINDS: tuple[str, ...] = ("qlearning", "madqrl")

DEFAULT_LINK_RADIO = RadioConfig(
    n_power_levels=10,
    slot_duration_s=10.0,
    circuit_power_w=0.5,
    shadowing_sigma_db=8.0,
    shadowing_ends="receiver",
    rician_k_db=10.0,
    shadowing_decorrelation_m=20.0,
    shadowing_resolution_m=5.0,
)
"""The radio of the link scenario: the radio defaults except (all ours) 10 power levels
(after the IIT-Lab code's 10; the paper's L = 50 is a config change), a 10 s slot (one
move), 0.5 W of radio circuit power while transmitting, shadowing of 8 dB (the notes'
upper end), 20 m decorrelation (their lower end) on a 5 m map, all at the receiver, and
Rician K = 10 dB (the notes' open-field LOS)."""


def default_quantiser() -> StateQuantiser:
    """(RSSI, SINR) in 2 dB bins: RSSI -100..-40 dBm (30 bins), SINR -10..30 dB (20 bins),
    clipped at the edges (notes 1.7)."""
    return StateQuantiser(low=[-100.0, -10.0], high=[-40.0, 30.0], bins=[30, 20])


def default_learner_config(
    kind: str, n_actions: int, seed: int, /, **overrides: Any
) -> TabularQConfig | MADQRLConfig:
    """A learner config for ``n_actions`` actions over the 2-value observation [RSSI, SINR].

    Both learners explore with epsilon 0.9 -> 0.02 over 40 steps per action (ours: time to
    try each action in the common states; the first iteration is mostly exploration).

    qlearning: :func:`default_quantiser`, discount 0.5 (IIT-Lab) and alpha 0.2 (ours; the
    IIT-Lab 0.5 leaves each Q-value about as noisy as one SINR sample, fading,
    interference and the other robot's exploration included, and the greedy max over the
    eight equivalent moves then favours whichever was lucky).

    madqrl: the paper's CNN and W = 11 window; Adam at 1e-3 (the DQN_E code's optimiser;
    SGD at 0.01 learns more slowly in iterations of a few hundred slots); discount
    beta = 0.3 (ours; with the GZHU 0.6 the bootstrapped max over noisy SINR estimates
    halves the learning speed here); Huber loss (the GZHU code's; the -30 dB floor of a
    silent slot is an outlier that squared errors chase); replay 2000, minibatch 32, C = 1,
    target synced every slot (the paper's theta(l-1)).

    ``overrides`` replace any field but ``kind`` and ``n_actions`` (tables such as
    ``epsilon`` merge field by field).
    """
    if kind not in LEARNER_KINDS:
        raise ValueError(f"unknown learner kind {kind!r}; use one of {', '.join(LEARNER_KINDS)}")
    bad = {"kind", "n_actions"} & set(overrides)
    if bad:
        raise ValueError(f"{', '.join(sorted(bad))} is set by the scenario, not by overrides")
    decay = 40 * n_actions
    if kind == "qlearning":
        base: dict[str, Any] = {
            "kind": "qlearning",
            "n_actions": n_actions,
            "quantiser": default_quantiser(),
            "alpha": 0.2,
            "epsilon": EpsilonSchedule(start=0.9, end=0.02, decay_steps=decay),
            "seed": seed,
        }
    else:
        base = {
            "kind": "madqrl",
            "n_actions": n_actions,
            "epsilon": EpsilonSchedule(start=0.9, end=0.02, decay_steps=decay),
            "optimizer": "adam",
            "gamma": 0.3,
            "loss": "huber",
            "seed": seed,
        }
    return parse_learner_config(_merge(base, overrides))


def _merge(base: dict[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``overrides``; nested tables (epsilon, quantiser) merge field by field."""
    merged = dict(base)
    for key, value in overrides.items():
        old = merged.get(key)
        if isinstance(value, Mapping) and isinstance(old, BaseModel):
            value = {**old.model_dump(), **value}
        merged[key] = value
    return merged


def _describe_learner(exc: ValidationError) -> str:
    """One line per error of a learner config, without the union's ``kind`` tag."""
    parts = []
    for error in exc.errors(include_url=False):
        loc = [str(part) for part in error["loc"]]
        if loc and loc[0] in LEARNER_KINDS:
            loc = loc[1:]
        message = " ".join(error["msg"].removeprefix("Value error, ").split())
        parts.append(f"{'.'.join(loc)}: {message}" if loc else message)
    return "; ".join(parts)


class LearnerOverrides(BaseModel):
    """Changes to :func:`default_learner_config` for one robot, one table per learner kind
    (e.g. ``[learner_b.madqrl] batch_size = 16``); the run's learner kind picks one."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    qlearning: dict[str, Any] = Field(
        default_factory=dict, description="Fields of TabularQConfig to change (ours: none)."
    )
    madqrl: dict[str, Any] = Field(
        default_factory=dict, description="Fields of MADQRLConfig to change (ours: none)."
    )


class LinkConfig(LoadableConfig, BaseModel):
    """The paper's two robots A (transmitter) and B (receiver, mobile) and K interferers.

    Loaders and the constructor raise :class:`~fungus_world.errors.ConfigError`.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)
    config_name: ClassVar[str] = "link"

    field_size_m: float = Field(
        1000.0, gt=0, description="Side of the square field (m); the paper's 1000 m x 1000 m."
    )
    radio: RadioConfig = Field(
        DEFAULT_LINK_RADIO,
        description="Physical layer; its n_power_levels is L (see DEFAULT_LINK_RADIO).",
    )
    slots: int = Field(
        200,
        gt=0,
        description="T, slots per iteration (episode); ours (notes 3.3: T = 100-500).",
    )
    power_cost_db: float = Field(
        0.5,
        ge=0,
        description="D_U, A's cost per power level (dB); ours, D_U L = 5 dB for L = 10 "
        "(notes 1.5: D_U L about 5-10 dB).",
    )
    move_cost_db: float = Field(
        2.0,
        ge=0,
        description="D_S, B's cost of a move (dB); ours, so that leaving a bad spot pays "
        "and leaving a good one does not.",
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
    learner_a: LearnerOverrides = Field(
        default_factory=LearnerOverrides, description="Changes to A's default learner."
    )
    learner_b: LearnerOverrides = Field(
        default_factory=LearnerOverrides, description="Changes to B's default learner."
    )

    @field_validator("radio", mode="before")
    @classmethod
    def _onto_default_radio(cls, value: Any) -> Any:
        """A radio table changes only the fields it names of DEFAULT_LINK_RADIO."""
        if isinstance(value, Mapping):
            return {**DEFAULT_LINK_RADIO.model_dump(), **value}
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
        for robot in ("a", "b"):
            for kind in LEARNER_KINDS:
                try:
                    self.learner_config(robot, kind, seed=0)
                except ValidationError as exc:
                    raise ValueError(f"learner_{robot}.{kind}: {_describe_learner(exc)}") from None
                except ValueError as exc:
                    raise ValueError(f"learner_{robot}.{kind}: {exc}") from None
        return self

    # --- derived quantities -------------------------------------------------------------
    @property
    def power_levels(self) -> int:
        """L: A's actions are the power levels 0..L (level i sends i/L of the maximum mW)."""
        return self.radio.n_power_levels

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
        """The learner config of robot ``"a"`` or ``"b"`` for a learner ``kind``."""
        n_actions = self.power_levels + 1 if robot == "a" else self.moves + 1
        overrides = getattr(self, f"learner_{robot}")
        return default_learner_config(kind, n_actions, seed, **getattr(overrides, kind))

    # --- loading --------------------------------------------------------------------------
