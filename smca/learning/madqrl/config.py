"""What defines a MADQRL learner: the settings a scenario's preset fills, and the config of
one robot's learner (those settings plus its actions, exploration and seed).

:class:`MADQRLSettings` is the one model of MADQRL's settings. A scenario holds one (its
presets are tables of values laid over the defaults here, never a second list of the
fields), and :class:`MADQRLConfig` is the same model with what only one robot's learner
knows: how many actions it has, its epsilon schedule and its seed. The defaults are the
GZHU-DVL anti-jamming code's where the paper is silent (``reference/radio_dqn_notes.md``
1.2-1.4).
"""

from __future__ import annotations

from typing import Literal

from pydantic import ConfigDict, Field, model_validator

from smca.core.tunable import PositiveFloat, Seed
from smca.finite import FiniteModel
from smca.learning.checkpoint import check_learner_bytes
from smca.learning.schedule import EpsilonSchedule

FLOAT_BYTES = 4


class MADQRLSettings(FiniteModel):
    """How a MADQRL learner learns, whichever robot it serves."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    # state sequence mu(l)
    observation_size: int = Field(2, ge=1, description="d: values per slot observation t(l).")
    obs_offset: list[float] = Field(
        [100.0, 0.0], description="Added to t(l) before scaling (RSSI dBm + 100, SINR dB + 0)."
    )
    obs_scale: list[float] = Field(
        [50.0, 30.0], description="t(l) is divided by this after the offset (RSSI /50, SINR /30)."
    )
    window: int = Field(11, ge=0, description="W: past (t, y) pairs in the state sequence.")
    grid_side: int = Field(6, ge=1, description="The sequence is zero-padded to side x side.")

    # network (paper / Han et al.: conv 20@3x3, conv 40@2x2, FC 180, linear output)
    conv1_channels: int = Field(20, ge=1, description="Filters of the first convolution.")
    conv1_kernel: int = Field(3, ge=1, description="Kernel size of the first convolution.")
    conv2_channels: int = Field(40, ge=1, description="Filters of the second convolution.")
    conv2_kernel: int = Field(2, ge=1, description="Kernel size of the second convolution.")
    hidden_units: int = Field(180, ge=1, description="Units of the hidden fully connected layer.")

    # exploration
    random_slots: int | None = Field(
        None, ge=0, description="Uniformly random slots at the start (None: W, the paper)."
    )

    # learning (eq. 9)
    gamma: float = Field(0.6, ge=0.0, le=1.0, description="beta, the discount (GZHU: 0.6).")
    reward_scale: float = Field(
        1.0,
        gt=0.0,
        description="Rewards are divided by this before they are stored, so that the "
        "Q-values plain SGD fits are of order one whatever the utility's units (a dB "
        "utility with a long discount gives Q-values of tens); a positive scale leaves "
        "the greedy policy unchanged. 1: the reward as given. Ours.",
    )
    replay_capacity: int | None = Field(
        2000,
        ge=1,
        description="Transitions the replay memory E keeps: a ring that overwrites the "
        "oldest once full. None: unbounded, as Algorithm 1 step 20 (E <- {...} U E), within "
        "smca.limits' max_learner_bytes (a run that would outgrow it is refused).",
    )
    batch_size: int = Field(
        32, ge=1, description="Experiences per SGD step (1: single-experience SGD, the paper)."
    )
    learning_starts: int | None = Field(
        None,
        ge=1,
        description="Updates start once the replay holds this many transitions (None: "
        "batch_size; 1: from the first slot, the paper's Algorithm 1).",
    )
    updates_per_slot: int = Field(1, ge=0, description="C: minibatch SGD steps per slot.")
    target_sync_interval: int = Field(
        1,
        ge=0,
        description="Slots between copies of the weights into the target network "
        "(1: theta(l-1), the paper; 0: no target network, bootstrap from the online net).",
    )
    loss: Literal["mse", "huber"] = Field("mse", description="mse: eq. 9; huber: GZHU code.")
    optimizer: Literal["sgd", "adam"] = Field("sgd", description="SGD (the paper) or Adam.")
    learning_rate: PositiveFloat | None = Field(
        None, description="Step size (None: 0.01 for SGD, 1e-3 for Adam)."
    )
    momentum: float = Field(0.9, ge=0.0, lt=1.0, description="SGD momentum (GZHU: 0.9).")
    weight_decay: float = Field(5e-7, ge=0.0, description="L2 weight decay (GZHU: 5e-7).")
    grad_clip_norm: float | None = Field(
        10.0,
        gt=0.0,
        description="Clip the gradient's global norm to this (None: no clipping). The GZHU "
        "code clamps gradients to +-1; unclipped SGD at 0.01 on squared dB errors diverges.",
    )
    network_compute: Literal["matmul", "modules", "numpy", "auto"] = Field(
        "matmul",
        description="How updates evaluate the CNN: 'matmul' as plain matrix products with "
        "the gradient written out (smca.learning.matmul_q: the same function and gradient "
        "to float rounding, about 2x faster updates on CPU); 'modules' through the "
        "nn.Conv2d/nn.Linear modules and autograd; 'numpy' in numpy on the parameters' "
        "memory, acting included (plain SGD only: no momentum; several times faster at the "
        "paper's single-experience steps); 'auto': numpy for plain SGD, else matmul. Same "
        "parameters and checkpoints either way.",
    )
    fused_optimizer: bool = Field(
        True,
        description="Use torch's fused optimiser kernel where available (about 2x "
        "faster steps on CPU; same algorithm).",
    )
    num_threads: int | None = Field(
        1,
        ge=1,
        description="torch.set_num_threads when built (process-wide; None: leave it). "
        "Tiny nets run far slower on several threads.",
    )

    @model_validator(mode="after")
    def _check_settings(self) -> MADQRLSettings:
        d = self.observation_size
        if len(self.obs_offset) != d or len(self.obs_scale) != d:
            raise ValueError(f"obs_offset and obs_scale need observation_size = {d} entries")
        if any(scale == 0.0 for scale in self.obs_scale):
            raise ValueError("obs_scale entries must be non-zero")
        if self.sequence_length > self.grid_side**2:
            raise ValueError(
                f"the state sequence has (d+1)W + d = {self.sequence_length} values and does "
                f"not fit a {self.grid_side}x{self.grid_side} grid; raise grid_side or lower window"
            )
        if self.conv_output_side < 1:
            raise ValueError(
                f"a {self.grid_side}x{self.grid_side} grid is too small for kernels "
                f"{self.conv1_kernel} and {self.conv2_kernel}"
            )
        if self.network_compute == "numpy" and not self.plain_sgd:
            raise ValueError("network_compute 'numpy' runs plain SGD: optimizer 'sgd', momentum 0")
        return self

    @property
    def plain_sgd(self) -> bool:
        """SGD without momentum: what the numpy backend runs."""
        return self.optimizer == "sgd" and self.momentum == 0.0

    @property
    def compute(self) -> Literal["matmul", "modules", "numpy"]:
        """The backend that runs the updates (``network_compute`` with 'auto' resolved)."""
        if self.network_compute != "auto":
            return self.network_compute
        return "numpy" if self.plain_sgd else "matmul"

    @property
    def sequence_length(self) -> int:
        return (self.observation_size + 1) * self.window + self.observation_size

    @property
    def conv_output_side(self) -> int:
        return self.grid_side - self.conv1_kernel - self.conv2_kernel + 2

    @property
    def effective_learning_rate(self) -> float:
        if self.learning_rate is not None:
            return self.learning_rate
        return 0.01 if self.optimizer == "sgd" else 1e-3

    @property
    def transition_bytes(self) -> int:
        """Bytes of one stored transition (mu and mu' images, action, reward, done)."""
        return 2 * FLOAT_BYTES * self.grid_side**2 + 8 + 2 * FLOAT_BYTES

    def replay_bytes(self, transitions: int, capacity: int | None | Literal["config"] = "config"):
        """Bytes a replay memory of ``capacity`` (default: this config's) holds after
        ``transitions`` were added: a ring is allocated whole, an unbounded memory holds
        what was added."""
        capacity = self.replay_capacity if capacity == "config" else capacity
        held = transitions if capacity is None else capacity
        return held * self.transition_bytes


class MADQRLConfig(MADQRLSettings):
    """Everything that defines one robot's :class:`~smca.learning.madqrl.MADQRLLearner`:
    the settings, and its actions, exploration and seed."""

    kind: Literal["madqrl"] = Field("madqrl", description="Selects this learner.")
    n_actions: int = Field(ge=1, description="Number of discrete actions (CNN outputs).")
    epsilon: EpsilonSchedule = Field(
        EpsilonSchedule(start=0.9, end=0.1, decay_steps=300),
        description="Epsilon-greedy schedule; its step 0 is the first slot after the random "
        "ones (GZHU code: 0.9 -> 0.1 over 100 after 50).",
    )
    seed: Seed = Field(0, description="Seeds the weights and the learner's own numpy Generator.")

    @model_validator(mode="after")
    def _check_memory(self) -> MADQRLConfig:
        ring = 0 if self.replay_capacity is None else self.replay_bytes(0)
        what = "no replay memory yet (E unbounded)"
        if self.replay_capacity is not None:
            what = f"a replay memory of {self.replay_capacity} transitions"
        check_learner_bytes(
            f"a network of {self.parameter_count} parameters (weights, target, optimiser "
            f"state) and {what}",
            FLOAT_BYTES * 4 * self.parameter_count + ring,
        )
        return self

    @property
    def parameter_count(self) -> int:
        """Weights and biases of the CNN :func:`~smca.learning.madqrl.q_network` builds."""
        c1, c2 = self.conv1_channels, self.conv2_channels
        k1, k2 = self.conv1_kernel, self.conv2_kernel
        flat = c2 * self.conv_output_side**2
        return (
            c1 * (k1 * k1 + 1)
            + c2 * (c1 * k2 * k2 + 1)
            + self.hidden_units * (flat + 1)
            + self.n_actions * (self.hidden_units + 1)
        )

    def run_bytes(self, transitions: int) -> int:
        """Bytes this learner asks for once ``transitions`` were stored (for the check a
        run makes before it starts)."""
        return FLOAT_BYTES * 4 * self.parameter_count + self.replay_bytes(transitions)


def check_run_memory(config: MADQRLConfig, transitions: int, who: str = "a MADQRL learner") -> None:
    """Refuse, in one line, a run whose learner would outgrow ``max_learner_bytes`` after
    ``transitions`` slots (an unbounded E grows by one transition a slot)."""
    try:
        check_learner_bytes(
            f"{who} after {transitions} slots (E "
            + ("unbounded" if config.replay_capacity is None else f"of {config.replay_capacity}")
            + ")",
            config.run_bytes(transitions),
        )
    except ValueError as exc:
        raise ValueError(f"{exc}; bound E (replay_capacity) or run fewer slots") from None


__all__ = ["MADQRLConfig", "MADQRLSettings", "check_run_memory"]
