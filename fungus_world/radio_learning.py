"""How the radio robots learn, in both scenarios: one learner configuration that the link
and the field read (neither keeps a copy), and the tuned preset's table of changes.

Per learner kind (``madqrl``, ``qlearning`` over the quantised mu, ``qlearning-compact``
over the quantised current t) a settings model holds what both robots share, and, under
``transmitter`` and ``receiver``, each robot's own discount, step and reward unit, where a
robot's choice needs them: A's power changes only its own slot, B's move pays over the
slots after it. The epsilon schedules count each robot's own decisions.

:data:`RADIO_LEARNING` is the paper preset: MADQRL as Algorithm 1 where the paper speaks
(plain SGD on eq. 9's square, C single-experience steps a slot from the first slot, the
target from the previous slot's parameters, an unbounded experience memory E) and ours
where it is silent (each value says so). :data:`TUNED_LEARNING` is a table of the tuned
preset's changes, laid over it.
"""

from __future__ import annotations

from typing import Any

from pydantic import ConfigDict, Field, model_validator

from smca.finite import FiniteModel
from smca.learning import EpsilonSchedule, MADQRLConfig, StateQuantiser, TabularQConfig
from smca.learning.madqrl import MADQRLSettings

LEARNER_KINDS: tuple[str, ...] = ("madqrl", "qlearning", "qlearning-compact")
"""madqrl: the CNN over mu; qlearning: the paper's baseline, a sparse table over the
same quantised mu; qlearning-compact: a dense table over the quantised current t."""

ARMS: tuple[str, ...] = (*LEARNER_KINDS, "full-power", "random", "oracle")
"""The arms of both radio scenarios (the link and the field): three learners, two
policies without learning, and the oracle that bounds what any policy could win."""

ROLES: tuple[str, ...] = ("transmitter", "receiver")


class RoleLearning(FiniteModel):
    """One robot's own settings for one learner kind; None keeps the kind's shared value."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    gamma: float | None = Field(None, ge=0, le=1, description="This robot's discount.")
    step: float | None = Field(
        None, gt=0, le=1, description="This robot's step: MADQRL's learning_rate, a table's alpha."
    )
    reward_scale: float | None = Field(
        None,
        gt=0,
        description="This robot's utility is divided by this before MADQRL stores it "
        "(MADQRL only: a table's values scale with the reward, its choices do not).",
    )


class MADQRLLearning(MADQRLSettings):
    """MADQRL's settings (:class:`~smca.learning.madqrl.MADQRLSettings`) and each robot's
    own discount, step and reward unit."""

    transmitter: RoleLearning = Field(default_factory=RoleLearning, description="Robot A's own.")
    receiver: RoleLearning = Field(default_factory=RoleLearning, description="Robot B's own.")

    def learner_config(
        self, role: str, n_actions: int, seed: int, epsilon: EpsilonSchedule, **extra: Any
    ) -> MADQRLConfig:
        """The :class:`MADQRLConfig` of the robot in ``role`` with ``n_actions`` actions."""
        own = getattr(self, role)
        data = self.model_dump(exclude={"transmitter", "receiver"})
        for key, value in (("gamma", own.gamma), ("learning_rate", own.step)):
            if value is not None:
                data[key] = value
        if own.reward_scale is not None:
            data["reward_scale"] = own.reward_scale
        data.update(extra)
        return MADQRLConfig(**data, n_actions=n_actions, seed=seed, epsilon=epsilon)


class TableSettings(FiniteModel):
    """The settings of a tabular Q-learner and the bins of its observation."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    alpha: float = Field(0.5, gt=0, le=1, description="Learning rate (IIT-Lab code: 0.5).")
    gamma: float = Field(0.5, ge=0, le=1, description="Discount (IIT-Lab code: 0.5).")
    rssi_range_dbm: tuple[float, float] = Field(
        (-100.0, -40.0), description="RSSI clipped to this range (notes 1.7)."
    )
    rssi_bins: int = Field(30, ge=1, description="RSSI bins (2 dB over the range; notes 1.7).")
    sinr_range_db: tuple[float, float] = Field(
        (-10.0, 30.0), description="SINR clipped to this range (notes 1.7)."
    )
    sinr_bins: int = Field(20, ge=1, description="SINR bins (2 dB over the range; notes 1.7).")

    def quantiser(self) -> StateQuantiser:
        return StateQuantiser(
            low=[self.rssi_range_dbm[0], self.sinr_range_db[0]],
            high=[self.rssi_range_dbm[1], self.sinr_range_db[1]],
            bins=[self.rssi_bins, self.sinr_bins],
        )

    def learner_config(
        self,
        n_actions: int,
        seed: int,
        epsilon: EpsilonSchedule,
        window: int = 0,
        **extra: Any,
    ) -> TabularQConfig:
        """A dense table over t (``window`` 0) or a sparse one over the sequence mu."""
        return TabularQConfig(
            n_actions=n_actions,
            quantiser=self.quantiser(),
            alpha=self.alpha,
            gamma=self.gamma,
            epsilon=epsilon,
            table="sparse" if window else "dense",
            window=window,
            seed=seed,
            **extra,
        )


class TableLearning(TableSettings):
    """A table's settings and each robot's own discount and step (alpha)."""

    transmitter: RoleLearning = Field(default_factory=RoleLearning, description="Robot A's own.")
    receiver: RoleLearning = Field(default_factory=RoleLearning, description="Robot B's own.")

    @model_validator(mode="after")
    def _no_reward_scale(self) -> TableLearning:
        for role in ROLES:
            if getattr(self, role).reward_scale is not None:
                raise ValueError(
                    f"{role}.reward_scale: a table's choices do not change with the reward's "
                    "unit; it is MADQRL's setting"
                )
        return self

    def role_config(
        self, role: str, n_actions: int, seed: int, epsilon: EpsilonSchedule, window: int = 0
    ) -> TabularQConfig:
        """The table of the robot in ``role``."""
        own = getattr(self, role)
        shared = TableSettings(**self.model_dump(exclude={"transmitter", "receiver"}))
        changes = {"alpha": own.step, "gamma": own.gamma}
        shared = shared.model_copy(update={k: v for k, v in changes.items() if v is not None})
        return shared.learner_config(n_actions, seed, epsilon, window)


class RadioLearning(FiniteModel):
    """How the learners of the transmitter (power) and the receiver (moves) learn.

    The epsilon schedules count each learner's own decisions.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    madqrl: MADQRLLearning = Field(default_factory=MADQRLLearning, description="MADQRL.")
    qlearning: TableLearning = Field(
        default_factory=TableLearning,
        description="The paper's Q-Learning-SMCA: a sparse table over the quantised mu "
        "(same W as MADQRL).",
    )
    qlearning_compact: TableLearning = Field(
        default_factory=TableLearning,
        description="A dense table over the quantised current (RSSI, SINR).",
    )
    transmitter_epsilon: EpsilonSchedule = Field(
        EpsilonSchedule(start=0.9, end=0.02, decay_steps=1500),
        description="Epsilon over the power learner's decisions.",
    )
    receiver_epsilon: EpsilonSchedule = Field(
        EpsilonSchedule(start=0.9, end=0.02, decay_steps=1500),
        description="Epsilon over the mobility learner's decisions.",
    )

    def learner_config(
        self, kind: str, role: str, n_actions: int, seed: int, **extra: Any
    ) -> TabularQConfig | MADQRLConfig:
        """The learner config of ``kind`` for ``role`` ("transmitter" or "receiver")."""
        if kind not in LEARNER_KINDS:
            raise ValueError(
                f"unknown learner kind {kind!r}; use one of {', '.join(LEARNER_KINDS)}"
            )
        if role not in ROLES:
            raise ValueError(f"unknown role {role!r}; use transmitter or receiver")
        epsilon = self.transmitter_epsilon if role == "transmitter" else self.receiver_epsilon
        if kind == "madqrl":
            return self.madqrl.learner_config(role, n_actions, seed, epsilon, **extra)
        table = self.qlearning if kind == "qlearning" else self.qlearning_compact
        window = self.madqrl.window if kind == "qlearning" else 0
        config = table.role_config(role, n_actions, seed, epsilon, window)
        return config.model_copy(update=extra) if extra else config


PAPER_MADQRL: dict[str, Any] = {
    "optimizer": "sgd",
    "momentum": 0.0,
    "weight_decay": 0.0,
    "loss": "mse",
    "batch_size": 1,
    "updates_per_slot": 4,
    "learning_starts": 1,
    "grad_clip_norm": None,
    "target_sync_interval": 1,
    "replay_capacity": None,
    "gamma": 0.6,
    "learning_rate": 0.001,
    "network_compute": "auto",
    "transmitter": {"gamma": 0.0, "step": 0.003},
    "receiver": {"gamma": 0.9, "step": 0.001, "reward_scale": 20.0},
}
"""The paper preset's MADQRL, over the settings' defaults. The paper: SGD on eq. 9's
square, one experience per step, from the first slot (Algorithm 1), no clipping, the
target theta(l-1), and E unbounded (step 20). Ours (the paper is silent): C = 4 steps a
slot; one discount and step per robot from what each robot's choice does (pilots on
development seeds, EXPERIMENTS.md): A's power changes only its own slot's rate (the
channel does not remember it), so its discount is 0 (eq. 9 without a bootstrapped max
over 50 noisy Q-values) and its step 0.003; a move of B pays over the slots after it (a
77 J move must buy nine slots of streaming), so B's discount is 0.9 and its utility in dB
is divided by 20 dB so that plain SGD fits Q-values of order one (unscaled, TD errors of
about 10 dB grew B's weights until they diverged). B's step 0.001: the best of six
configurations tried with E unbounded on runs as long as the endpoint, scored on it
(radio bit/J over iterations 76-100; ``experiments/results/pilots/link-tuning-100``,
:data:`smca_experiments.link_tuning.ENDPOINT`); the earlier 30-iteration tuning's 0.003
lost at iteration 100. 'auto': plain SGD runs in numpy (the same steps, several times
faster at a batch of one)."""

PAPER_COMPACT_TABLE: dict[str, Any] = {
    "alpha": 0.1,
    "transmitter": {"gamma": 0.0},
    "receiver": {"gamma": 0.8},
}
"""The paper preset's compact table, over the IIT-Lab code's alpha = gamma = 0.5: the best
of six configurations tried with the same budget and endpoint as MADQRL's (ours; A's
discount 0 and B's 0.8 at alpha 0.1; ``experiments/results/pilots/link-tuning-100``).
The table over mu keeps the IIT-Lab values: its six tries were the same six, and the
IIT-Lab values had the best mean (all six between 154k and 159k bit/J: it meets almost
every state once)."""

PAPER_LEARNING: dict[str, Any] = {
    "madqrl": PAPER_MADQRL,
    "qlearning_compact": PAPER_COMPACT_TABLE,
    "transmitter_epsilon": {"start": 0.9, "end": 0.001, "decay_steps": 1000},
    "receiver_epsilon": {"start": 0.9, "end": 0.001, "decay_steps": 1000},
}
"""The paper preset's learners. Epsilon falls 0.9 -> 0.001 over a robot's first 1000
decisions (ours: in the link ten iterations of T = 100 slots, MADQRL's first W = 11
random; a random move costs about nine slots of streaming, so at a floor of 0.01
exploration moves alone cost some 8% of the energy)."""

RADIO_LEARNING = RadioLearning.model_validate(PAPER_LEARNING)
"""The paper preset's learners, read by the link and by the field."""

TUNED_LEARNING: dict[str, Any] = {
    "madqrl": {
        "optimizer": "adam",
        "learning_rate": 1e-3,
        "momentum": 0.9,
        "weight_decay": 5e-7,
        "loss": "huber",
        "batch_size": 32,
        "updates_per_slot": 1,
        "learning_starts": 32,
        "grad_clip_norm": 10.0,
        "gamma": 0.3,
        "replay_capacity": 2000,
        "transmitter": {"gamma": None, "step": None, "reward_scale": None},
        "receiver": {"gamma": None, "step": None, "reward_scale": None},
    },
    "qlearning": {"alpha": 0.2},
    "qlearning_compact": {
        "alpha": 0.2,
        "transmitter": {"gamma": None, "step": None},
        "receiver": {"gamma": None, "step": None},
    },
}
"""The tuned learner engineering, laid over the paper preset's: Adam 1e-3 (the DQN_E
code), Huber (GZHU), norm clipping at 10, minibatch 32 after 32 slots, one discount 0.3
for both robots (ours: with 0.6 the bootstrapped max over noisy SINR estimates halved the
learning speed), a bounded ring E of 2000 (ours), table alpha 0.2 (ours)."""


def tuned_epsilon(n_actions: int) -> dict[str, Any]:
    """The tuned preset's epsilon: 0.9 -> 0.02 over 40 decisions per action (ours)."""
    return {"start": 0.9, "end": 0.02, "decay_steps": 40 * n_actions}
