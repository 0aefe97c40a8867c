"""How the radio learners learn, as named settings, and the two presets of the experiment.

``paper`` follows the paper where it speaks (Algorithm 1 and eq. 9): plain stochastic
gradient descent on the squared TD error, C single-experience steps per slot from the
first slot, the target from the previous slot's parameters, no minibatch, clipping,
Huber loss or warm-up. Where the paper is silent the value names its source (the
anti-jamming code of the same group, ``reference/radio_dqn_notes.md``) or says "ours".

``tuned`` is the engineering the experiment used before it followed the paper (Adam,
Huber loss, gradient clipping, minibatches of 32 after a warm-up of 32 slots, a short
discount), kept as an ablation.

A preset is a table of config values: :data:`LINK_PRESETS` for
:class:`~fungus_world.link.LinkConfig` (whose defaults are the paper preset) and
:data:`FIELD_PRESETS` for the field. :func:`deep_merge` lays a user's TOML over one.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar, Literal

from pydantic import ConfigDict, Field

from fungus_world.errors import ConfigError
from fungus_world.loading import LoadableConfig, read_table
from smca.finite import FiniteModel
from smca.learning import EpsilonSchedule, MADQRLConfig, StateQuantiser, TabularQConfig

PRESETS: tuple[str, ...] = ("paper", "tuned")
LEARNER_KINDS: tuple[str, ...] = ("madqrl", "qlearning", "qlearning-compact")
"""madqrl: the CNN over mu; qlearning: the paper's baseline, a sparse table over the
same quantised mu; qlearning-compact: a dense table over the quantised current t."""


class MADQRLSettings(FiniteModel):
    """The learning settings of every MADQRL learner (paper preset values)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    window: int = Field(
        11, ge=0, description="W, (t, y) pairs in mu; 11 fills the paper's 6 x 6 (notes 1.3)."
    )
    optimizer: Literal["sgd", "adam"] = Field("sgd", description="The paper: SGD.")
    learning_rate: float = Field(
        0.001,
        gt=0,
        description="SGD step size of the transmitter's learner, and of the receiver's "
        "unless receiver_learning_rate is set; the paper is silent. Ours, from pilots of "
        "plain SGD on the squared loss (the link: 0.003 for A, finite at discount 0; the "
        "field: 0.0003, the largest that did not diverge; EXPERIMENTS.md).",
    )
    receiver_learning_rate: float | None = Field(
        None,
        gt=0,
        description="SGD step size of the receiver's (B's) learner (None: learning_rate). "
        "The paper is silent. Ours.",
    )
    momentum: float = Field(
        0.0, ge=0, lt=1, description="SGD momentum; 0: the paper names plain SGD."
    )
    weight_decay: float = Field(0.0, ge=0, description="L2 decay; 0: not in the paper.")
    loss: Literal["mse", "huber"] = Field("mse", description="The paper: eq. 9's square.")
    batch_size: int = Field(
        1, ge=1, description="Experiences per SGD step; 1: the paper's single experience."
    )
    updates_per_slot: int = Field(
        4,
        ge=0,
        description="C, SGD steps per slot, each on a randomly chosen experience; the "
        "paper is silent on C. Ours.",
    )
    learning_starts: int = Field(
        1, ge=1, description="Transitions stored before the first update; 1: the first slot."
    )
    grad_clip_norm: float | None = Field(
        None, gt=0, description="Clip the gradient norm (None: no clipping, the paper)."
    )
    gamma: float = Field(
        0.6,
        ge=0,
        le=1,
        description="beta, the discount of the transmitter's learner, and of the "
        "receiver's unless receiver_gamma is set; the paper is silent (GZHU: 0.6).",
    )
    receiver_gamma: float | None = Field(
        None,
        ge=0,
        le=1,
        description="beta of the receiver's (B's) learner, whose moves pay over the slots "
        "after them (None: gamma). The paper is silent. Ours.",
    )
    transmitter_reward_scale: float = Field(
        1.0,
        gt=0,
        description="The transmitter's utility is divided by this before it is stored "
        "(MADQRLConfig.reward_scale); 1: as given. Ours.",
    )
    receiver_reward_scale: float = Field(
        1.0,
        gt=0,
        description="The receiver's utility (dB) is divided by this before it is stored, "
        "so that plain SGD fits Q-values of order one; 1: as given. Ours.",
    )
    replay_capacity: int = Field(
        2000, ge=1, description="E, experiences kept; the paper is silent. Ours."
    )
    target_sync_interval: int = Field(
        1, ge=0, description="Slots between target copies; 1: theta(l-1), eq. 9."
    )

    def learner_config(
        self,
        n_actions: int,
        seed: int,
        epsilon: EpsilonSchedule,
        role: str = "transmitter",
        **extra: Any,
    ) -> MADQRLConfig:
        """The :class:`MADQRLConfig` of a robot with ``n_actions`` actions in ``role``
        ("transmitter" or "receiver"). Plain SGD runs in numpy (the same steps, several
        times faster at a batch of one)."""
        plain_sgd = self.optimizer == "sgd" and self.momentum == 0.0
        extra.setdefault("network_compute", "numpy" if plain_sgd else "matmul")
        receiver = role == "receiver"
        gamma = self.gamma
        if receiver and self.receiver_gamma is not None:
            gamma = self.receiver_gamma
        scale = self.receiver_reward_scale if receiver else self.transmitter_reward_scale
        step = self.learning_rate
        if receiver and self.receiver_learning_rate is not None:
            step = self.receiver_learning_rate
        return MADQRLConfig(
            n_actions=n_actions,
            window=self.window,
            optimizer=self.optimizer,
            learning_rate=step,
            momentum=self.momentum,
            weight_decay=self.weight_decay,
            loss=self.loss,
            batch_size=self.batch_size,
            updates_per_slot=self.updates_per_slot,
            learning_starts=self.learning_starts,
            grad_clip_norm=self.grad_clip_norm,
            gamma=gamma,
            reward_scale=scale,
            replay_capacity=self.replay_capacity,
            target_sync_interval=self.target_sync_interval,
            epsilon=epsilon,
            seed=seed,
            **extra,
        )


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


class RadioLearning(FiniteModel):
    """How the learners of the transmitter (power) and the receiver (moves) learn.

    The epsilon schedules count each learner's own decisions, so they are sized per
    scenario to the decisions each role really makes (see the scenario's preset).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    madqrl: MADQRLSettings = Field(default_factory=MADQRLSettings, description="MADQRL.")
    qlearning: TableSettings = Field(
        default_factory=TableSettings,
        description="The paper's Q-Learning-SMCA: a sparse table over the quantised mu "
        "(same W as MADQRL).",
    )
    qlearning_compact: TableSettings = Field(
        default_factory=TableSettings,
        description="A dense table over the quantised current (RSSI, SINR).",
    )
    transmitter_epsilon: EpsilonSchedule = Field(
        EpsilonSchedule(start=0.9, end=0.02, decay_steps=1500),
        description="Epsilon over the power learner's decisions (sized per scenario).",
    )
    receiver_epsilon: EpsilonSchedule = Field(
        EpsilonSchedule(start=0.9, end=0.02, decay_steps=1500),
        description="Epsilon over the mobility learner's decisions (sized per scenario).",
    )

    def learner_config(
        self, kind: str, role: str, n_actions: int, seed: int, **extra: Any
    ) -> TabularQConfig | MADQRLConfig:
        """The learner config of ``kind`` for ``role`` ("transmitter" or "receiver")."""
        if kind not in LEARNER_KINDS:
            raise ValueError(
                f"unknown learner kind {kind!r}; use one of {', '.join(LEARNER_KINDS)}"
            )
        if role not in ("transmitter", "receiver"):
            raise ValueError(f"unknown role {role!r}; use transmitter or receiver")
        epsilon = self.transmitter_epsilon if role == "transmitter" else self.receiver_epsilon
        if kind == "madqrl":
            return self.madqrl.learner_config(n_actions, seed, epsilon, role, **extra)
        if kind == "qlearning":
            window = self.madqrl.window
            return self.qlearning.learner_config(n_actions, seed, epsilon, window, **extra)
        return self.qlearning_compact.learner_config(n_actions, seed, epsilon, 0, **extra)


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
        "receiver_gamma": None,
        "receiver_learning_rate": None,
        "transmitter_reward_scale": 1.0,
        "receiver_reward_scale": 1.0,
    },
    "qlearning": {"alpha": 0.2},
    "qlearning_compact": {"alpha": 0.2},
}
"""The tuned learner engineering: Adam 1e-3 (the DQN_E code), Huber (GZHU), norm clipping
at 10, minibatch 32 after 32 slots, discount 0.3 (ours: with 0.6 the bootstrapped max over
noisy SINR estimates halved the learning speed), table alpha 0.2 (ours)."""


def tuned_epsilon(n_actions: int) -> dict[str, Any]:
    """The tuned preset's epsilon: 0.9 -> 0.02 over 40 decisions per action (ours)."""
    return {"start": 0.9, "end": 0.02, "decay_steps": 40 * n_actions}


def deep_merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``over`` laid on it; tables merge key by key, other values replace."""
    out = dict(base)
    for key, value in over.items():
        old = out.get(key)
        if isinstance(value, Mapping) and isinstance(old, Mapping):
            out[key] = deep_merge(old, value)
        else:
            out[key] = value
    return out


class PresetConfig(LoadableConfig):
    """Mixin of the configs built from a preset (put it before ``BaseModel``):
    ``preset(name, overrides)`` and ``preset_file(name, path)``."""

    presets: ClassVar[Mapping[str, Mapping[str, Any]]] = {}
    """The table of config values of each preset name."""

    @classmethod
    def preset(
        cls,
        name: str = "paper",
        overrides: Mapping[str, Any] | None = None,
        source: str | None = None,
    ):
        """The config of preset ``name`` ("paper" or "tuned") with ``overrides`` (a table
        of fields, e.g. parsed TOML) laid over it."""
        if name not in PRESETS:
            raise ConfigError(f"unknown preset {name!r}; use one of {', '.join(PRESETS)}")
        if overrides is not None and not isinstance(overrides, Mapping):
            what = cls.config_name
            raise ConfigError(f"{source or what}: a {what} config must be a table of fields")
        return cls.from_mapping(deep_merge(cls.presets[name], overrides or {}), source=source)

    @classmethod
    def preset_file(cls, name: str, path: str | None):
        """Preset ``name`` with the fields of a TOML/JSON file (if any) laid over it."""
        if path is None:
            return cls.preset(name)
        return cls.preset(name, read_table(path), source=str(path))
