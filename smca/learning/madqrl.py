"""MADQRL: the mobility-aware deep Q-learner of the paper (Algorithm 1, eq. 9).

A robot's slot observation t(l) is a d-vector (d = 2: [RSSI dBm, SINR dB] of the last
slot). The learner keeps a window of its last W (t, y) pairs and feeds the state sequence

    mu(l) = {t(l-W), y(l-W), ..., t(l-1), y(l-1), t(l)}          ((d+1)W + d values)

normalised, zero-padded and reshaped to a side x side image (W = 11, d = 2: 35 values,
one pad, 6 x 6), to a small CNN whose outputs are the Q-values of the actions. The first
W slots act at random (the paper's steps 5-6), then epsilon-greedy. Each slot it stores
(mu, y, v, mu') in a bounded replay memory and takes C minibatch SGD steps on eq. 9,

    (v + beta * max_y' Q(mu', y'; theta(l-1)) - Q(mu, y; theta(l)))^2,

bootstrapping from theta(l-1), the previous slot's weights, held as a target network
synced every ``target_sync_interval`` slots (1 = the paper). Defaults the paper leaves
open come from the GZHU-DVL code of the same group (``reference/radio_dqn_notes.md``
1.2-1.4): beta 0.6, SGD with momentum 0.9 and weight decay 5e-7, epsilon 0.9 -> 0.1.

Updates evaluate the CNN as plain matrix products with the gradient written out
(:mod:`smca.learning.matmul_q`, ``network_compute="matmul"``), about twice as fast on a
CPU as the nn modules with autograd (``"modules"``), which remain the reference: the
same parameters, function and gradient to float rounding.
"""

from __future__ import annotations

import copy
import json
import os
from typing import Literal

import numpy as np
import torch
import torch.nn.functional as F
from pydantic import ConfigDict, Field, model_validator
from torch import nn

from smca.core.tunable import PositiveFloat, Probability, Seed, Tunable, check_value
from smca.files import InputFileError
from smca.finite import FiniteModel
from smca.learning.checkpoint import (
    FORMAT_VERSION,
    CheckpointError,
    atomic_write,
    check_finite,
    check_header,
    check_learner_bytes,
    check_rows,
    check_runtime,
    check_tensor_storage,
    check_torch_file,
    read_json_text,
    saved_count,
    unreadable,
)
from smca.learning.matmul_q import MatmulQNetwork, NumpyQNetwork
from smca.learning.replay import ReplayBatch, ReplayMemory
from smca.learning.schedule import EpsilonSchedule

CHECKPOINT_FORMAT = "smca.learning.madqrl"
_RUNTIME = ("steps", "learn_slots", "epsilon", "rng")
_CHECKPOINT_KEYS = (
    "format",
    "format_version",
    "config",
    "runtime",
    "online",
    "target",
    "optimizer",
    "replay",
    "history",
)


# --- config ------------------------------------------------------------------------------


class MADQRLConfig(FiniteModel):
    """Everything that defines a :class:`MADQRLLearner`."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    kind: Literal["madqrl"] = Field("madqrl", description="Selects this learner.")
    n_actions: int = Field(ge=1, description="Number of discrete actions (CNN outputs).")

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
    epsilon: EpsilonSchedule = Field(
        EpsilonSchedule(start=0.9, end=0.1, decay_steps=300),
        description="Epsilon-greedy schedule; its step 0 is the first slot after the random "
        "ones (GZHU code: 0.9 -> 0.1 over 100 after 50).",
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
    replay_capacity: int = Field(2000, ge=1, description="Transitions the replay memory keeps.")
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
    network_compute: Literal["matmul", "modules", "numpy"] = Field(
        "matmul",
        description="How minibatch updates evaluate the CNN: 'matmul' as plain matrix "
        "products with the gradient written out (smca.learning.matmul_q: the same function "
        "and gradient to float rounding, about 2x faster updates on CPU); 'modules' through "
        "the nn.Conv2d/nn.Linear modules and autograd; 'numpy' in numpy on the parameters' "
        "memory, acting included (plain SGD only: no momentum; several times faster at the "
        "paper's single-experience steps). Same parameters and checkpoints either way.",
    )
    fused_optimizer: bool = Field(
        True,
        description="Use torch's fused optimiser kernel where available (about 2x "
        "faster steps on CPU; same algorithm).",
    )
    seed: Seed = Field(0, description="Seeds the weights and the learner's own numpy Generator.")
    num_threads: int | None = Field(
        1,
        ge=1,
        description="torch.set_num_threads when built (process-wide; None: leave it). "
        "Tiny nets run far slower on several threads.",
    )

    @model_validator(mode="after")
    def _check_shapes(self) -> MADQRLConfig:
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
        if self.network_compute == "numpy" and (self.optimizer != "sgd" or self.momentum):
            raise ValueError("network_compute 'numpy' runs plain SGD: optimizer 'sgd', momentum 0")
        check_learner_bytes(
            f"a network of {self.parameter_count} parameters (weights, target, optimiser "
            f"state) and a replay memory of {self.replay_capacity} transitions",
            4 * (4 * self.parameter_count + self.replay_capacity * (2 * self.grid_side**2 + 4)),
        )
        return self

    @property
    def parameter_count(self) -> int:
        """Weights and biases of the CNN :func:`q_network` builds."""
        c1, c2 = self.conv1_channels, self.conv2_channels
        k1, k2 = self.conv1_kernel, self.conv2_kernel
        flat = c2 * self.conv_output_side**2
        return (
            c1 * (k1 * k1 + 1)
            + c2 * (c1 * k2 * k2 + 1)
            + self.hidden_units * (flat + 1)
            + self.n_actions * (self.hidden_units + 1)
        )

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


def q_network(config: MADQRLConfig) -> nn.Sequential:
    """The CNN: (batch, 1, side, side) state images -> (batch, n_actions) Q-values."""
    flat = config.conv2_channels * config.conv_output_side**2
    return nn.Sequential(
        nn.Conv2d(1, config.conv1_channels, config.conv1_kernel),
        nn.ReLU(),
        nn.Conv2d(config.conv1_channels, config.conv2_channels, config.conv2_kernel),
        nn.ReLU(),
        nn.Flatten(),
        nn.Linear(flat, config.hidden_units),
        nn.ReLU(),
        nn.Linear(config.hidden_units, config.n_actions),
    )


def _tensor_bytes(tensors) -> int:
    return sum(t.numel() * t.element_size() for t in tensors)


def _head(acts: tuple[np.ndarray, ...], n: int, net: NumpyQNetwork) -> tuple[np.ndarray, ...]:
    """The numpy activations of the first ``n`` samples of a stacked forward pass."""
    patches, h1, w2, h2, flat, h3 = acts
    rows = n * net.p
    taps = h1.shape[0] // h2.shape[0]
    return (patches[: rows * taps], h1[: rows * taps], w2, h2[:rows], flat[:n], h3[:n])


# --- learner -----------------------------------------------------------------------------


class MADQRLLearner:
    """Algorithm 1 of the paper as a :class:`~smca.learning.protocol.Learner`.

    Run-time knobs a metacognition layer may set: ``learning_rate`` (the optimiser's step
    size) and ``epsilon`` (a fixed epsilon, or None to follow the random slots and then
    the schedule), checked as the config checks them.
    """

    epsilon = Tunable(Probability | None)

    def __init__(self, config: MADQRLConfig) -> None:
        if config.num_threads is not None:
            torch.set_num_threads(config.num_threads)
        self.config = config
        self.n_actions = config.n_actions
        self.epsilon: float | None = None
        self.steps = 0  # act() calls
        self._learn_slots = 0  # slots that ran updates
        self._rng = np.random.default_rng(config.seed)
        self._random_slots = config.window if config.random_slots is None else config.random_slots
        starts = config.batch_size if config.learning_starts is None else config.learning_starts
        self._learning_starts = max(starts, config.batch_size)

        # Weights from a torch RNG of our own, leaving the global one untouched.
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(config.seed)
            self.online = q_network(config)
        self._target: nn.Module | None = None
        if config.target_sync_interval > 0:
            self._target = copy.deepcopy(self.online).requires_grad_(False)
        self._online_params = list(self.online.parameters())
        self._target_params = [] if self._target is None else list(self._target.parameters())
        self._bootstrap_net = self.online if self._target is None else self._target
        self._learning_rate = config.effective_learning_rate
        self._optimizer: torch.optim.Optimizer | None = None  # see the optimizer property
        self._loss = F.mse_loss if config.loss == "mse" else F.huber_loss
        self._matmul: MatmulQNetwork | None = None
        self._numpy: NumpyQNetwork | None = None
        if config.network_compute == "matmul":
            self._init_matmul()
        elif config.network_compute == "numpy":
            self._numpy = NumpyQNetwork(self.online, config.grid_side)
            self._numpy_target = (
                None if self._target is None else NumpyQNetwork(self._target, config.grid_side)
            )

        # Preallocated buffers: the (t, y) window and the two state images of a slot.
        side, d = config.grid_side, config.observation_size
        self._history = np.zeros((d + 1) * config.window, np.float32)
        self._state = np.zeros((1, side, side), np.float32)  # mu(l), written in place
        self._next_state = np.zeros((1, side, side), np.float32)  # mu(l+1)
        self._state_input = torch.from_numpy(self._state).unsqueeze(0)  # shares memory
        self._offset = np.asarray(config.obs_offset, np.float32)
        self._inv_scale = 1.0 / np.asarray(config.obs_scale, np.float32)
        self.replay = ReplayMemory(config.replay_capacity, (1, side, side))

    def _init_matmul(self) -> None:
        """The matmul evaluators of the online (and target) net, and the gradient as
        views of one flat buffer, so that clipping is one norm and one scale."""
        side = self.config.grid_side
        self._matmul = MatmulQNetwork(self.online, side)  # params in _online_params order
        # The bootstrap weights equal the online ones at update time (no target network,
        # or one synced before each single update): one forward pass serves both, and a
        # target evaluator is needed only otherwise.
        stack = self._target is None or (
            self.config.target_sync_interval == 1 and self.config.updates_per_slot == 1
        )
        self._matmul_target = None if stack else MatmulQNetwork(self._target, side)
        params = self._online_params
        sizes = [p.numel() for p in params]
        self._flat_grad = torch.zeros(sum(sizes))
        pieces = torch.split(self._flat_grad, sizes)
        self._grads = [g.view_as(p) for g, p in zip(pieces, params, strict=True)]

    @property
    def optimizer(self) -> torch.optim.Optimizer:
        """Built on first use: constructing a torch optimiser imports ``torch._dynamo``
        (about 70 MB and over a second), which a checkpoint refused on its weights, or a
        learner that never updates, should not pay."""
        if self._optimizer is None:
            self._optimizer = self._make_optimizer()
        return self._optimizer

    def _make_optimizer(self) -> torch.optim.Optimizer:
        c = self.config
        kwargs: dict = {"lr": self._learning_rate, "weight_decay": c.weight_decay}
        if c.optimizer == "sgd":
            kind, kwargs["momentum"] = torch.optim.SGD, c.momentum
        else:
            kind = torch.optim.Adam
        if c.fused_optimizer:
            try:
                return kind(self._online_params, fused=True, **kwargs)
            except (RuntimeError, TypeError, ValueError):  # no fused kernel in this torch
                pass
        return kind(self._online_params, **kwargs)

    # --- run-time knobs ------------------------------------------------------------------

    @property
    def learning_rate(self) -> float:
        if self._optimizer is None:
            return self._learning_rate
        return float(self._optimizer.param_groups[0]["lr"])

    @learning_rate.setter
    def learning_rate(self, value: float) -> None:
        value = check_value(PositiveFloat, value, "learning_rate")
        self._learning_rate = value
        for group in [] if self._optimizer is None else self._optimizer.param_groups:
            group["lr"] = value

    @property
    def current_epsilon(self) -> float:
        """The epsilon the next :meth:`act` uses: the override, else 1 in the random slots,
        else the schedule's."""
        if self.epsilon is not None:
            return self.epsilon
        if self.steps < self._random_slots:
            return 1.0
        return self.config.epsilon.value(self.steps - self._random_slots)

    # --- the state sequence mu(l) --------------------------------------------------------

    def _normalised(self, observation: np.ndarray) -> np.ndarray:
        """t(l) scaled to about [0, 1]: (observation + obs_offset) / obs_scale."""
        values = np.asarray(observation, np.float32)
        if values.shape != self._offset.shape:
            raise ValueError(f"observation of shape {values.shape}, expected {self._offset.shape}")
        t = (values + self._offset) * self._inv_scale
        if not np.isfinite(t).all():  # one NaN in the replay would poison every update
            raise ValueError(f"observation {observation} is not finite")
        return t

    def _write_sequence(self, image: np.ndarray, t: np.ndarray) -> None:
        """mu = (window, t) into ``image``, in place; the pad cells stay zero."""
        flat = image.reshape(-1)
        h = len(self._history)
        flat[:h] = self._history
        flat[h : h + len(t)] = t

    def _push_window(self, t: np.ndarray, action: int) -> None:
        """Drop the oldest (t, y) pair from the window and append (t(l), y(l))."""
        h = self._history
        if len(h):
            k = len(t) + 1
            h[:-k] = h[k:]
            h[-k:-1] = t
            h[-1] = action / self.n_actions

    def begin_episode(self) -> None:
        """Forget the (t, y) window (a new episode has no past); keep weights and replay."""
        self._history[:] = 0.0

    # --- acting --------------------------------------------------------------------------

    def act(self, observation: np.ndarray) -> int:
        """Random in the first slots, then epsilon-greedy; advances the step count."""
        epsilon = self.current_epsilon
        self.steps += 1
        if self._rng.random() < epsilon:
            return int(self._rng.integers(self.n_actions))
        return self.greedy(observation)

    @torch.no_grad()
    def greedy(self, observation: np.ndarray) -> int:
        """The action of highest Q-value for ``observation`` after the current window."""
        self._write_sequence(self._state, self._normalised(observation))
        if self._numpy is not None:
            return int(self._numpy.q_values(self._state.reshape(1, -1)).argmax())
        return int(self.online(self._state_input).argmax())

    @torch.no_grad()
    def q_values(self, observation: np.ndarray) -> np.ndarray:
        """Q-values of every action for ``observation`` after the current window."""
        self._write_sequence(self._state, self._normalised(observation))
        if self._numpy is not None:
            return self._numpy.q_values(self._state.reshape(1, -1))[0].copy()
        return self.online(self._state_input)[0].numpy().copy()

    # --- learning (the algorithm) --------------------------------------------------------

    def observe(
        self,
        observation: np.ndarray,
        action: int,
        reward: float,
        next_observation: np.ndarray,
        done: bool = False,
    ) -> float | None:
        """Store (mu, y, v, mu') and run C minibatch updates; returns their mean loss, or
        None while the replay holds fewer than ``learning_starts`` transitions."""
        if not 0 <= action < self.n_actions:
            raise ValueError(f"action {action} outside 0..{self.n_actions - 1}")
        t, t_next = self._normalised(observation), self._normalised(next_observation)
        self._write_sequence(self._state, t)  # mu(l)
        self._push_window(t, action)
        self._write_sequence(self._next_state, t_next)  # mu(l+1)
        scaled = reward / self.config.reward_scale
        self.replay.add(self._state, action, scaled, self._next_state, done)
        if len(self.replay) < self._learning_starts or self.config.updates_per_slot == 0:
            return None
        if self._target is not None and self._learn_slots % self.config.target_sync_interval == 0:
            with torch.no_grad():
                for target, online in zip(self._target_params, self._online_params, strict=True):
                    target.copy_(online)
        self._learn_slots += 1
        total = 0.0
        for _ in range(self.config.updates_per_slot):
            total += self._update()
        return total / self.config.updates_per_slot

    def _update(self) -> float:
        """One SGD step on eq. 9 over a uniformly sampled minibatch."""
        if self._numpy is not None:
            return self._numpy_update()
        batch = self.replay.sample(self.config.batch_size, self._rng)
        if self._matmul is not None:
            return self._matmul_update(batch)
        with torch.no_grad():
            next_q = self._bootstrap_net(batch.next_states).max(dim=1).values
            target = batch.rewards + self.config.gamma * (1.0 - batch.dones) * next_q
        q = self.online(batch.states).gather(1, batch.actions.unsqueeze(1)).squeeze(1)
        loss = self._loss(q, target)
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        if self.config.grad_clip_norm is not None:
            nn.utils.clip_grad_norm_(self._online_params, self.config.grad_clip_norm)
        self.optimizer.step()
        return loss.item()

    @torch.no_grad()
    def _matmul_update(self, batch: ReplayBatch) -> float:
        """:meth:`_update`'s step with the network as matrix products (:mod:`matmul_q`):
        the same targets, loss, gradient, clipping and optimiser step."""
        assert self._matmul is not None
        n = len(batch.actions)
        if self._matmul_target is None:  # one pass over mu and mu' with the same weights
            q_both, acts = self._matmul.forward(torch.cat((batch.states, batch.next_states)))
            q, next_q, acts = q_both[:n], q_both[n:].amax(dim=1), acts.head(n)
        else:
            q, acts = self._matmul.forward(batch.states)
            next_q = self._matmul_target.q_values(batch.next_states).amax(dim=1)
        target = batch.rewards + self.config.gamma * (1.0 - batch.dones) * next_q
        taken = batch.actions.unsqueeze(1)
        q_taken = q.gather(1, taken).squeeze(1)
        grad_taken = self._loss_gradient(q_taken - target).unsqueeze(1)
        self._matmul.backward(acts, torch.zeros_like(q).scatter_(1, taken, grad_taken), self._grads)
        for p, grad in zip(self._online_params, self._grads, strict=True):
            p.grad = grad  # (re)attach: survives a zero_grad(set_to_none=True) elsewhere
        if self.config.grad_clip_norm is not None:
            self._clip_flat_gradient(self.config.grad_clip_norm)
        self.optimizer.step()
        return self._loss(q_taken, target).item()

    def _numpy_update(self) -> float:
        """:meth:`_update`'s step in numpy (:class:`NumpyQNetwork`): the same draw,
        targets, loss, gradient, weight decay, clipping and plain SGD step."""
        assert self._numpy is not None
        c = self.config
        states, actions, rewards, next_states, dones = self.replay.sample_arrays(
            c.batch_size, self._rng
        )
        n = len(actions)
        net = self._numpy
        if self._numpy_target is None or (c.target_sync_interval == 1 and c.updates_per_slot == 1):
            q_both, acts = net.forward(np.concatenate((states, next_states)).reshape(2 * n, -1))
            q, next_q = q_both[:n], q_both[n:].max(axis=1)
            acts = _head(acts, n, net)
        else:
            q, acts = net.forward(states.reshape(n, -1))
            next_q = self._numpy_target.q_values(next_states.reshape(n, -1)).max(axis=1)
        target = rewards + np.float32(c.gamma) * (1.0 - dones) * next_q
        rows = np.arange(n)
        error = q[rows, actions] - target
        if c.loss == "mse":
            loss = float(np.mean(error * error))
            grad_taken = error * (2.0 / n)
        else:
            size = np.abs(error)
            loss = float(np.mean(np.where(size < 1.0, 0.5 * error * error, size - 0.5)))
            grad_taken = np.clip(error, -1.0, 1.0) / n
        grad_q = np.zeros_like(q)
        grad_q[rows, actions] = grad_taken
        grads = net.gradient(acts, grad_q)
        if c.weight_decay:
            for g, p in zip(grads, net.params, strict=True):
                g += c.weight_decay * p
        if c.grad_clip_norm is not None:
            norm = float(np.sqrt(sum(float(np.vdot(g, g)) for g in grads)))
            coefficient = c.grad_clip_norm / (norm + 1e-6)
            if coefficient < 1.0:
                for g in grads:
                    g *= coefficient
        step = np.float32(self.learning_rate)
        for p, g in zip(net.params, grads, strict=True):
            p -= step * g
        return loss

    def _loss_gradient(self, error: torch.Tensor) -> torch.Tensor:
        """d loss / d Q(mu, y) of the mean loss, given ``error`` = Q(mu, y) - target
        (overwritten): 2 error / n for mse, the error clamped to +-1 (delta 1) / n for
        huber, as torch's mse_loss and huber_loss backwards."""
        if self.config.loss == "mse":
            return error.mul_(2.0 / len(error))
        return error.clamp_(-1.0, 1.0).mul_(1.0 / len(error))

    def _clip_flat_gradient(self, max_norm: float) -> None:
        """``clip_grad_norm_`` on the flat gradient buffer: one norm and at most one scale
        (the same coefficient, max_norm / (norm + 1e-6) when below 1)."""
        norm = float(torch.linalg.vector_norm(self._flat_grad))
        coefficient = max_norm / (norm + 1e-6)
        if coefficient < 1.0:
            self._flat_grad.mul_(coefficient)

    def finite(self) -> bool:
        """Whether every weight is finite (False once an update has diverged)."""
        return all(bool(torch.isfinite(p).all()) for p in self._online_params)

    # --- memory --------------------------------------------------------------------------

    def memory_breakdown(self) -> dict[str, int]:
        """Bytes by part, from the real tensors and arrays. Optimiser state (momentum, Adam
        moments) exists only after the first update."""
        states = [] if self._optimizer is None else self._optimizer.state.values()
        optimizer_state = [v for s in states for v in s.values() if torch.is_tensor(v)]
        return {
            "parameters": _tensor_bytes([*self.online.parameters(), *self.online.buffers()]),
            "target_parameters": _tensor_bytes(self._target_params),
            "optimizer_state": _tensor_bytes(optimizer_state),
            "replay": self.replay.nbytes,
            "state_window": self._history.nbytes + self._state.nbytes + self._next_state.nbytes,
        }

    def memory_bytes(self) -> int:
        return sum(self.memory_breakdown().values())

    # --- checkpoints: a dict of tensors + JSON, loaded with weights_only=True ------------

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write weights, optimiser state, replay, window and run-time state, atomically."""
        runtime = {
            "steps": saved_count(self.steps),
            "learn_slots": saved_count(self._learn_slots),
            "epsilon": self.epsilon,
            "rng": self._rng.bit_generator.state,
        }
        checkpoint = {
            "format": CHECKPOINT_FORMAT,
            "format_version": FORMAT_VERSION,
            "config": self.config.model_dump_json(),
            "runtime": json.dumps(runtime),
            "online": self.online.state_dict(),
            "target": {} if self._target is None else self._target.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "replay": self.replay.state_dict(),
            "history": torch.from_numpy(self._history.copy()),
        }
        atomic_write(path, lambda handle: torch.save(checkpoint, handle))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> MADQRLLearner:
        """Read a checkpoint written by :meth:`save`; raise :class:`CheckpointError` for
        any file that is not one. Only tensors and plain containers are unpickled
        (``weights_only=True``), from a file whose members are all stored (so loading
        costs no more than its size); every tensor must have the shape the config gives
        it and finite values, and the optimiser settings must be the config's."""
        try:
            check_torch_file(path)
            data = torch.load(path, map_location="cpu", weights_only=True)
            check_tensor_storage(data)
            if not isinstance(data, dict):
                raise CheckpointError(f"{path} holds a {type(data).__name__}, not a checkpoint")
            check_header(data.get("format"), data.get("format_version"), CHECKPOINT_FORMAT)
            if sorted(data) != sorted(_CHECKPOINT_KEYS):
                raise CheckpointError(f"holds {sorted(data)}, expected {sorted(_CHECKPOINT_KEYS)}")
            if not isinstance(data["config"], str) or not isinstance(data["runtime"], str):
                raise CheckpointError("config and run-time state must be JSON texts")
            read_json_text(data["config"], "its config")
            learner = cls(MADQRLConfig.model_validate_json(data["config"]))
            runtime = check_runtime(read_json_text(data["runtime"], "runtime"), _RUNTIME)
            learner._restore(data, runtime)
        except (CheckpointError, InputFileError) as exc:
            raise unreadable("MADQRL", path, exc) from None
        except Exception as exc:
            raise unreadable("MADQRL", path, exc) from exc
        return learner

    def _restore(self, data: dict, runtime: dict) -> None:
        _check_tensors("online weights", data["online"], self.online.state_dict())
        self.online.load_state_dict(data["online"])
        if self._target is not None:
            _check_tensors("target weights", data["target"], self._target.state_dict())
            self._target.load_state_dict(data["target"])
        elif data["target"] != {}:
            raise CheckpointError("target weights, but the config has no target network")
        self._check_optimizer(data["optimizer"])
        self.optimizer.load_state_dict(data["optimizer"])
        self._check_replay(data["replay"])
        self.replay.load_state_dict(data["replay"])
        history = data["history"]
        if not torch.is_tensor(history) or history.dtype != torch.float32:
            raise CheckpointError("the (t, y) window is not a float32 tensor")
        if history.shape != self._history.shape:
            raise CheckpointError("the (t, y) window does not match the config")
        check_finite("the (t, y) window", history.numpy())
        self._history[:] = history.numpy()
        self.steps = runtime["steps"]
        self._learn_slots = runtime["learn_slots"]
        self.epsilon = runtime["epsilon"]
        self._rng.bit_generator.state = runtime["rng"]

    def _check_optimizer(self, state: object) -> None:
        """The optimiser state a run of this config writes: its settings (all but the
        step size, which a higher layer may tune) and one finite buffer of each
        parameter's shape per kind of state."""
        fresh = self.optimizer.state_dict()
        if not isinstance(state, dict) or sorted(state) != ["param_groups", "state"]:
            raise CheckpointError("the optimiser state is not an optimiser's")
        groups = state["param_groups"]
        if not isinstance(groups, list) or len(groups) != len(fresh["param_groups"]):
            raise CheckpointError("the optimiser's parameter groups do not match the config")
        for group, expected in zip(groups, fresh["param_groups"], strict=True):
            if not isinstance(group, dict) or sorted(group) != sorted(expected):
                raise CheckpointError("the optimiser's settings do not match the config")
            check_value(PositiveFloat, group["lr"], "optimiser learning rate")
            differ = [k for k in expected if k != "lr" and group[k] != expected[k]]
            if differ:
                raise CheckpointError(
                    f"the optimiser's {', '.join(differ)} differ from the config's"
                )
        buffers = state["state"]
        if not isinstance(buffers, dict):
            raise CheckpointError("the optimiser state is not an optimiser's")
        shapes = [tuple(p.shape) for p in self._online_params]
        for index, entry in buffers.items():
            if not isinstance(index, int) or not 0 <= index < len(shapes):
                raise CheckpointError(f"optimiser state for parameter {index!r}, which is none")
            if not isinstance(entry, dict) or not entry:
                raise CheckpointError("the optimiser state is not an optimiser's")
            for key, value in entry.items():
                if not torch.is_tensor(value):
                    raise CheckpointError(f"optimiser {key} is not a tensor")
                expected_shape = () if key == "step" else shapes[index]
                if tuple(value.shape) != expected_shape:
                    raise CheckpointError(
                        f"optimiser {key} of parameter {index} has shape {tuple(value.shape)}, "
                        f"expected {expected_shape}"
                    )
                check_finite(f"optimiser {key}", value.detach().numpy())

    def _check_replay(self, state: object) -> None:
        columns = ReplayMemory._COLUMNS
        if not isinstance(state, dict) or sorted(state) != sorted([*columns, "next", "added"]):
            raise CheckpointError("the replay memory is not a replay memory's")
        for key in ("next", "added"):
            if isinstance(state[key], bool) or not isinstance(state[key], int):
                raise CheckpointError(f"replay {key} is not a whole number")
        expected = {name: self.replay._tensors[name] for name in columns}
        check_rows("replay", {name: state[name] for name in columns}, self.replay.capacity)
        for name in columns:
            column = state[name]
            if not torch.is_tensor(column) or column.dtype != expected[name].dtype:
                raise CheckpointError(f"replay column {name!r} has the wrong dtype")
            if tuple(column.shape[1:]) != tuple(expected[name].shape[1:]) or column.ndim < 1:
                raise CheckpointError(f"replay column {name!r} has the wrong shape")
            check_finite(f"replay {name}", column.numpy())
        actions = state["actions"]
        if len(actions) and (int(actions.min()) < 0 or int(actions.max()) >= self.n_actions):
            raise CheckpointError(f"replay actions outside 0..{self.n_actions - 1}")
        if state["added"] < len(actions):
            raise CheckpointError("replay holds more transitions than were ever added")


def _check_tensors(what: str, found: object, expected: dict[str, torch.Tensor]) -> None:
    """``found`` is a state dict with ``expected``'s names, dtypes and shapes, all finite."""
    if not isinstance(found, dict) or sorted(found) != sorted(expected):
        raise CheckpointError(f"the {what} do not match the network the config describes")
    for name, tensor in expected.items():
        value = found[name]
        if not torch.is_tensor(value) or value.dtype != tensor.dtype:
            raise CheckpointError(f"{what}: {name} is not a {tensor.dtype} tensor")
        if value.shape != tensor.shape:
            raise CheckpointError(
                f"{what}: {name} has shape {tuple(value.shape)}, the config gives "
                f"{tuple(tensor.shape)}"
            )
        check_finite(f"{what}: {name}", value.detach().numpy())
