"""The settings of the field robots' minds, one validated model (part of FieldConfig).

The paper's minds (Fig. 1) have reflexive, reactive, deliberative (BDI) and learning
layers; the learning layer holds a transmit-power learner (the robot as sender) and a
mobility learner (the robot as receiver, every slot a message for it waits, as robot B
of Algorithm 1). Values say where they come from; "ours" where the paper is silent.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

from pydantic import ConfigDict, Field, field_validator, model_validator

from fungus_world.link.presets import deep_merge
from fungus_world.radio_learning import RADIO_LEARNING, RadioLearning
from smca.finite import FiniteModel

FIELD_LEARNING_CHANGES: dict[str, Any] = {
    "madqrl": {"receiver": {"step": 0.001}},
    "qlearning": {"alpha": 0.1, "transmitter": {"gamma": 0.0}, "receiver": {"gamma": 0.95}},
    "qlearning_compact": {"alpha": 0.2, "transmitter": {"gamma": 0.0}, "receiver": {"gamma": 0.9}},
    "transmitter_epsilon": {"decay_steps": 300},
    "receiver_epsilon": {"decay_steps": 300},
}
"""What the field's learners take other than the one learner configuration of both
scenarios (:data:`fungus_world.radio_learning.RADIO_LEARNING`, the paper preset), in one
place. Epsilon is sized to the field's decisions: every sender decides its power and
every receiver stay or a repositioning step every slot, T = 30 decisions an iteration in
the experiment's field, so epsilon falls 0.9 -> 0.001 over 300 decisions (10 iterations,
as the link's 1000 at T = 100). The rest are the field's tuning picks, four tries per
learner arm on spawn_seeds(2, 3) (experiments/field_tuning.py, EXPERIMENTS.md): B's
MADQRL step 0.001 (0.0003 was worse; the link's endpoint tuning picked 0.001 too, so
the entry changes nothing today and keeps the field's pick its own), the compact
table's alpha 0.2 with A's discount 0 and B's 0.9, the table over mu's alpha 0.1 with
A's 0 and B's 0.95. Ours."""

FIELD_LEARNING = RadioLearning.model_validate(
    deep_merge(RADIO_LEARNING.model_dump(), FIELD_LEARNING_CHANGES)
)
"""The field's learners: RADIO_LEARNING (each robot's discount, step and reward unit, the
unbounded memory E of the paper preset) with FIELD_LEARNING_CHANGES laid over it."""


class FieldBDISettings(FiniteModel):
    """The field's deliberative layer (ours: the paper names BDI agents, no numbers)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    path_cost: float = Field(
        0.1, ge=0, description="Utility lost per cell of travel to a ready cell (of 1)."
    )
    switch_margin: float = Field(
        0.2,
        ge=0,
        description="A committed target is dropped for another only if the other's utility "
        "is higher by this much (commitment).",
    )
    reserve_fraction: float = Field(
        0.1,
        ge=0,
        le=1,
        description="Battery kept in reserve beyond the drive to the nearest charger.",
    )
    wait_when_idle: bool = Field(
        True,
        description="A robot that knows no ready cell waits where it is (False: the "
        "reactive and reflexive layers wander). A robot learns of ready cells only from "
        "messages, so wandering finds nothing; ours.",
    )


class FieldMinds(FiniteModel):
    """How the field robots think: layers, utilities, battery rules, learners."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    deliberative: bool = Field(
        True, description="Include the BDI layer (Fig. 1 has one; False: the old minds)."
    )
    mobility: Literal["reposition", "receiver", "sender", "none"] = Field(
        "reposition",
        description="Who learns to move for the link, and how: 'reposition' (robot B of "
        "Algorithm 1: every slot a transmission for it waits, the receiver picks stay or "
        "a repositioning step of the world's reposition_m, beside its task driving), "
        "'receiver' (the receiver, with task-cell moves that stop its work), 'sender' "
        "(the sender, after its own failed transmission; the minds before they followed "
        "the paper) or 'none' (no mobility learner: the power learner alone, an "
        "ablation).",
    )
    silent_level: bool = Field(
        False,
        description="Whether the power learner may also choose level 0 (silence: back off); "
        "the paper's eq. 1 has levels 1..L only.",
    )
    transmitter_utility: Literal["sinr", "rate"] = Field(
        "rate",
        description="The power learner's utility: 'rate', R - D_U' y with R the link rate "
        "if the message was acknowledged (Mb/s), or 'sinr', SINR - D_U y; as in the link.",
    )
    power_cost_db: float = Field(
        0.1, ge=0, description="D_U per power level (dB) of 'sinr'; ours, D_U L = 5 dB."
    )
    power_cost_mbps: float | None = Field(
        None,
        ge=0,
        description="D_U' per power level (Mb/s) of 'rate'. None: D_U' = R * (E_PA / L) / "
        "E_slot, with R the link rate, E_PA the amplifier's energy of a full-power slot "
        "(P_max T / eta) and E_slot the whole full-power slot's (E_PA + circuit): a "
        "level's energy priced at the bit rate a full-power slot buys per joule, so that "
        "R [ack] - D_U' y is the slot's bits less what its energy costs at full power's "
        "bits per joule, up to a constant (0.024 Mb/s for the field's radio). Ours.",
    )
    move_cost_db: float | None = Field(
        None,
        ge=0,
        description="D_S, the cost of a link move in the receiver's utility (dB). None: "
        "D_S = E_move / (E_PA ln(10) / 10), the dB-slots of transmit power the move's "
        "energy would buy at full power: one dB more for one slot costs E_PA ln(10) / 10 "
        "joules there, E_PA being the amplifier's energy of a full-power slot "
        "(P_max T / eta) and E_move the energy of one move (a repositioning step of "
        "reposition_m, or a task cell for the other mobility modes). 10.0 dB for the "
        "field's 10 m step (76.9 J) against E_PA = 33.3 J. With transmission = "
        "\"packet\" a slot's amplifier energy is one packet's, so the formula prices a "
        "move at some 10^5 dB and the receivers' learners diverge: set D_S there. Ours.",
    )
    low_battery: float = Field(
        0.3, gt=0, lt=1, description="Head for a charger at this battery fraction; ours."
    )
    resume_battery: float = Field(
        0.95, gt=0, le=1, description="Leave the charger at this battery fraction; ours."
    )
    bdi: FieldBDISettings = Field(
        default_factory=FieldBDISettings, description="The deliberative layer."
    )
    learning: RadioLearning = Field(
        FIELD_LEARNING, description="How the power and mobility learners learn."
    )

    @field_validator("learning", mode="before")
    @classmethod
    def _onto_default_learning(cls, value: Any) -> Any:
        """A learning table changes only the settings it names of FIELD_LEARNING."""
        if isinstance(value, Mapping):
            return deep_merge(FIELD_LEARNING.model_dump(), value)
        return value

    @model_validator(mode="after")
    def _battery_order(self) -> FieldMinds:
        if self.low_battery >= self.resume_battery:
            raise ValueError("low_battery: must lie below resume_battery")
        return self
