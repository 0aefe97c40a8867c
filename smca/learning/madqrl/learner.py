"""The learner of Algorithm 1: acting on the state sequence mu(l), storing transitions,
and running C updates a slot through one of :mod:`~smca.learning.madqrl.backends`.

A robot's slot observation t(l) is a d-vector (d = 2: [RSSI dBm, SINR dB] of the last
slot). The learner keeps a window of its last W (t, y) pairs and feeds the state sequence

    mu(l) = {t(l-W), y(l-W), ..., t(l-1), y(l-1), t(l)}          ((d+1)W + d values)

normalised, zero-padded and reshaped to a side x side image (W = 11, d = 2: 35 values,
one pad, 6 x 6), to a small CNN whose outputs are the Q-values of the actions. The first
W slots act at random (the paper's steps 5-6), then epsilon-greedy. Each slot it stores
(mu, y, v, mu') in the replay memory E and takes C minibatch SGD steps on eq. 9,

    (v + beta * max_y' Q(mu', y'; theta(l-1)) - Q(mu, y; theta(l)))^2,

bootstrapping from theta(l-1), the previous slot's weights, held as a target network
synced every ``target_sync_interval`` slots (1 = the paper).

What a slot does to the learner is one function of (its state, the slot's reading):
:meth:`MADQRLLearner.act` then :meth:`MADQRLLearner.observe`, with no other input.
"""

from __future__ import annotations

import copy
import os

import numpy as np
import torch
from torch import nn

from smca.core.tunable import PositiveFloat, Probability, Tunable, check_value
from smca.learning.madqrl import checkpoint
from smca.learning.madqrl.backends import BACKENDS, NumpyUpdate
from smca.learning.madqrl.config import MADQRLConfig
from smca.learning.madqrl.network import ModuleKernels, q_network, tensor_bytes
from smca.learning.protocol import action_error
from smca.learning.replay import ReplayMemory


class MADQRLLearner:
    """Algorithm 1 of the paper as a :class:`~smca.learning.protocol.Learner`.

    Run-time knobs a metacognition layer may set: ``learning_rate`` (the optimiser's step
    size) and ``epsilon`` (a fixed epsilon, or None to follow the random slots and then
    the schedule), checked as the config checks them.
    """

    CHECKPOINT_MEMBERS = staticmethod(checkpoint.MEMBER_NAMES)
    """Which members a checkpoint may hold (refused before they are copied)."""

    epsilon = Tunable(Probability | None)

    def __init__(self, config: MADQRLConfig) -> None:
        if config.num_threads is not None:
            torch.set_num_threads(config.num_threads)
        self.config = config
        self.n_actions = config.n_actions
        self.epsilon: float | None = None
        self.steps = 0  # act() calls
        self.learn_slots = 0  # slots that ran updates
        self.rng = np.random.default_rng(config.seed)
        self._random_slots = config.window if config.random_slots is None else config.random_slots
        starts = config.batch_size if config.learning_starts is None else config.learning_starts
        self._learning_starts = max(starts, config.batch_size)

        # Weights from a torch RNG of our own, leaving the global one untouched.
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(config.seed)
            self.online = q_network(config)
        self.target: nn.Module | None = None
        if config.target_sync_interval > 0:
            self.target = copy.deepcopy(self.online).requires_grad_(False)
        self.online_params = list(self.online.parameters())
        self._target_params = [] if self.target is None else list(self.target.parameters())
        self._learning_rate = config.effective_learning_rate
        self._optimizer: torch.optim.Optimizer | None = None  # see the optimizer property
        self.backend = BACKENDS[config.compute](self)
        self._numpy = self.backend.net if isinstance(self.backend, NumpyUpdate) else None
        self._forward = ModuleKernels(self.online)  # the modules' forward, without their calls

        # Preallocated buffers: the (t, y) window and the two state images of a slot.
        side, d = config.grid_side, config.observation_size
        self.history = np.zeros((d + 1) * config.window, np.float32)
        self._state = np.zeros((1, side, side), np.float32)  # mu(l), written in place
        self._next_state = np.zeros((1, side, side), np.float32)  # mu(l+1)
        self._state_input = torch.from_numpy(self._state).unsqueeze(0)  # shares memory
        self._offset = np.asarray(config.obs_offset, np.float32)
        self._inv_scale = 1.0 / np.asarray(config.obs_scale, np.float32)
        self.replay = ReplayMemory(config.replay_capacity, (1, side, side))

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
                return kind(self.online_params, fused=True, **kwargs)
            except (RuntimeError, TypeError, ValueError):  # no fused kernel in this torch
                pass
        return kind(self.online_params, **kwargs)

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
        h = len(self.history)
        flat[:h] = self.history
        flat[h : h + len(t)] = t

    def _push_window(self, t: np.ndarray, action: int) -> None:
        """Drop the oldest (t, y) pair from the window and append (t(l), y(l))."""
        h = self.history
        if len(h):
            k = len(t) + 1
            h[:-k] = h[k:]
            h[-k:-1] = t
            h[-1] = action / self.n_actions

    def begin_episode(self) -> None:
        """Forget the (t, y) window (a new episode has no past); keep weights and replay."""
        self.history[:] = 0.0

    # --- acting --------------------------------------------------------------------------

    def act(self, observation: np.ndarray) -> int:
        """Random in the first slots, then epsilon-greedy; advances the step count."""
        epsilon = self.current_epsilon
        self.steps += 1
        if self.rng.random() < epsilon:
            return int(self.rng.integers(self.n_actions))
        return self.greedy(observation)

    def greedy(self, observation: np.ndarray) -> int:
        """The action of highest Q-value for ``observation`` after the current window
        (no autograd context needed: the kernels read the weights detached)."""
        self._write_sequence(self._state, self._normalised(observation))
        if self._numpy is not None:
            return int(self._numpy.q_values(self._state.reshape(1, -1)).argmax())
        return int(self._forward(self._state_input).argmax())

    def q_values(self, observation: np.ndarray) -> np.ndarray:
        """Q-values of every action for ``observation`` after the current window."""
        self._write_sequence(self._state, self._normalised(observation))
        if self._numpy is not None:
            return self._numpy.q_values(self._state.reshape(1, -1))[0].copy()
        return self._forward(self._state_input)[0].numpy().copy()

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
            raise action_error(action, self.n_actions)
        t, t_next = self._normalised(observation), self._normalised(next_observation)
        self._write_sequence(self._state, t)  # mu(l)
        self._push_window(t, action)
        self._write_sequence(self._next_state, t_next)  # mu(l+1)
        scaled = reward / self.config.reward_scale
        self.replay.add(self._state, action, scaled, self._next_state, done)
        if len(self.replay) < self._learning_starts or self.config.updates_per_slot == 0:
            return None
        if self.target is not None and self.learn_slots % self.config.target_sync_interval == 0:
            self._sync_target()
        self.learn_slots += 1
        total = 0.0
        update = self.backend.update
        for _ in range(self.config.updates_per_slot):
            total += update()
        return total / self.config.updates_per_slot

    def _sync_target(self) -> None:
        """theta(l-1) <- theta(l): copy the online weights into the target network
        (through the numpy views where the numpy backend has them: a copy without
        torch.s per-call cost; else one foreach copy)."""
        backend = self.backend
        if isinstance(backend, NumpyUpdate) and backend.target is not None:
            for target, online in zip(backend.target.params, backend.net.params, strict=True):
                np.copyto(target, online)
            return
        with torch.no_grad():
            torch._foreach_copy_(self._target_params, self.online_params)

    def finite(self) -> bool:
        """Whether every weight is finite (False once an update has diverged)."""
        return all(bool(torch.isfinite(p).all()) for p in self.online_params)

    # --- memory --------------------------------------------------------------------------

    def memory_breakdown(self) -> dict[str, int]:
        """Bytes by part, from the real tensors and arrays. Optimiser state (momentum, Adam
        moments) exists only after the first update; an unbounded replay counts the
        transitions it holds."""
        states = [] if self._optimizer is None else self._optimizer.state.values()
        optimizer_state = [v for s in states for v in s.values() if torch.is_tensor(v)]
        return {
            "parameters": tensor_bytes([*self.online.parameters(), *self.online.buffers()]),
            "target_parameters": tensor_bytes(self._target_params),
            "optimizer_state": tensor_bytes(optimizer_state),
            "replay": self.replay.nbytes,
            "state_window": self.history.nbytes + self._state.nbytes + self._next_state.nbytes,
        }

    def memory_bytes(self) -> int:
        return sum(self.memory_breakdown().values())

    # --- checkpoints (smca.learning.madqrl.checkpoint) -----------------------------------

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write weights, optimiser state, replay, window and run-time state, atomically."""
        checkpoint.save(self, path)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> MADQRLLearner:
        """Read a checkpoint written by :meth:`save` (see
        :func:`smca.learning.madqrl.checkpoint.load`)."""
        return checkpoint.load(cls, path)
