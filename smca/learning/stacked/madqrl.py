"""MADQRL for S seeds at once: S independent learners stepped as one computation.

A sweep runs the same learner config on many seeds. Each seed's slot is a forward pass
and C small SGD steps whose cost is mostly per call, so :class:`StackedMADQRL` keeps
the S networks as stacked weights (:mod:`~smca.learning.stacked.layout`) and makes one
batched forward and one batched backward per SGD step for all of them, while each seed
keeps what its own :class:`~smca.learning.madqrl.MADQRLLearner` would keep: its replay
memory E (a ring, or unbounded as Algorithm 1 has it, growing as its own would), step
count, epsilon schedule, (t, y) window, target weights, optimiser state and numpy
Generator, drawn in the same order.

Equality with the single learner (``tests/learning/test_stacked_madqrl.py``):

- the ``"numpy"`` backend (the paper preset's plain SGD, ``network_compute`` "numpy" or
  "auto") and ``"matmul"`` (the tuned preset) on a CPU: every seed's actions, weights,
  replay and draws are bit for bit those of its own learner. numpy's stacked ``matmul``
  makes, per network, the BLAS call the single learner makes
  (:mod:`~smca.learning.stacked.numpy_net`); in torch each network gets its own
  ``mm``/``addmm`` on operands laid out as the single learner's
  (:mod:`~smca.learning.stacked.torch_net`: MKL's batched products round otherwise), and
  everything element-wise runs once for the stack. The single ``"matmul"`` learner picks
  its greedy action through the nn modules, which round differently from the products:
  a seed whose two best Q-values lie within ``tie_tolerance`` of each other (relative)
  is decided by its own modules, so the decision is the single learner's.
- ``network_compute="modules"`` and any GPU: the batched products equal the modules'
  function and gradient to float32 rounding (relative 1e-6 a step), so weights agree to
  that rounding and drift apart slowly; decisions agree while no two Q-values are
  closer than the drift.

A seed that diverges (non-finite weights) goes on diverging exactly as its own learner
does: nothing here checks or repairs values the single learner would not.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
import torch.nn.functional as F

from smca.core.tunable import PositiveFloat, Probability, Tunable, check_value
from smca.learning.madqrl import MADQRLConfig, MADQRLLearner, q_network
from smca.learning.stacked import exchange
from smca.learning.stacked.device import resolve_device
from smca.learning.stacked.layout import StackedParameters, parameter_shapes
from smca.learning.stacked.numpy_net import StackedNumpyNetwork
from smca.learning.stacked.numpy_single import SingleExperienceBlocks, single_experience
from smca.learning.stacked.optim import StackedOptimizerState
from smca.learning.stacked.replay import StackedReplay
from smca.learning.stacked.seed_axis import active_seeds, explore, taken_actions
from smca.learning.stacked.torch_net import StackedTorchNetwork

NUMPY_BLOCK = 15
"""Most seeds the numpy backend steps as one block when the stack's ``chunk`` is None:
a seed's weights, target and gradient take about 0.9 MB, and past 15 seeds a block's C
steps outgrow the cache (the link's cost per seed-slot is lowest at 10-15 seeds,
``benchmarks.seed_batch --parts sizes``). Blocks change no number: each network's
operations are the same whatever networks share its call."""

TIE_TOLERANCE = 1e-3
"""Relative gap of the two best Q-values under which a matmul-config seed's greedy action
is taken from its own modules (far above the 1e-6 the two computations differ by)."""


def _same_but_seed(configs: Sequence[MADQRLConfig]) -> MADQRLConfig:
    first = configs[0].model_dump(exclude={"seed"})
    for i, config in enumerate(configs[1:], start=1):
        if config.model_dump(exclude={"seed"}) != first:
            raise ValueError(f"config {i} differs from config 0 in more than its seed")
    return configs[0]


class StackedMADQRL:
    """S MADQRL learners of one config (seeds apart), stepped together.

    Per slot: ``act(observations) -> actions`` and ``observe(observations, actions,
    rewards, next_observations)`` with the seed along axis 0 of every array; ``active``
    (a boolean mask) restricts a call to the seeds that decide this slot, the others
    keep their state untouched. :meth:`learner` reads seed i out as an ordinary
    :class:`MADQRLLearner` (to save, measure or continue alone); :meth:`from_learners`
    stacks existing ones (e.g. loaded from checkpoints).

    Run-time knobs, shared by the seeds: ``learning_rate`` and ``epsilon`` (a fixed
    epsilon, or None to follow the random slots and then the schedule).
    """

    epsilon = Tunable(Probability | None)

    def __init__(
        self,
        config: MADQRLConfig | Sequence[MADQRLConfig],
        seeds: Sequence[int] | None = None,
        device: str | torch.device = "cpu",
        tie_tolerance: float = TIE_TOLERANCE,
        chunk: int | None = None,
        products: str | None = None,
        backend: str | None = None,
    ) -> None:
        if isinstance(config, MADQRLConfig):
            if seeds is None:
                raise ValueError("give the seeds, or one config per seed")
            configs = [config.model_copy(update={"seed": int(s)}) for s in seeds]
            for c in configs:  # the seed field's own check
                MADQRLConfig.model_validate(c.model_dump())
        else:
            configs = list(config)
            if seeds is not None:
                raise ValueError("seeds come from the configs; give one or the other")
        if not configs:
            raise ValueError("a stack needs at least one seed")
        base = _same_but_seed(configs)
        if base.num_threads is not None:
            torch.set_num_threads(base.num_threads)
        self.configs = configs
        self.config = base
        self.seeds = [c.seed for c in configs]
        self.n_seeds = len(configs)
        self.n_actions = base.n_actions
        self.device = resolve_device(device)
        self.tie_tolerance = float(tie_tolerance)
        if chunk is not None and chunk < 1:
            raise ValueError(f"chunk must be >= 1 seeds, got {chunk}")
        self.chunk = chunk  # seeds per batched step (None: all)
        self.exact_fallbacks = 0  # greedy decisions taken from a seed's own modules
        self.epsilon = None
        c, s = base, self.n_seeds
        self.steps = np.zeros(s, np.int64)
        self.learn_slots = np.zeros(s, np.int64)
        self.rngs = [np.random.default_rng(cfg.seed) for cfg in configs]
        self._random_slots = c.window if c.random_slots is None else c.random_slots
        starts = c.batch_size if c.learning_starts is None else c.learning_starts
        self._learning_starts = max(starts, c.batch_size)
        self._learning_rate = c.effective_learning_rate
        self._loss = F.mse_loss if c.loss == "mse" else F.huber_loss

        shapes = parameter_shapes(c)
        self._has_target = c.target_sync_interval > 0
        self.weights = StackedParameters(shapes, (1 + self._has_target, s), self.device)
        self.online = self.weights.sub(0)
        self.target = self.weights.sub(1) if self._has_target else None
        self._grads = StackedParameters(shapes, (s,), self.device, aligned=False)
        if backend is None:  # numpy where the single learner computes in numpy
            backend = "numpy" if c.compute == "numpy" else "torch"
        if backend not in ("numpy", "torch"):
            raise ValueError(f"backend must be 'numpy' or 'torch', got {backend!r}")
        if backend == "numpy" and (c.compute != "numpy" or self.device.type != "cpu"):
            backend = "torch"  # numpy runs plain SGD on a CPU only
        self.backend = backend
        self._single: SingleExperienceBlocks | None = None
        if self.backend == "numpy":
            self._net = StackedNumpyNetwork(c)
        else:
            if products is None:  # exact on a CPU; batched kernels on a GPU
                products = "per_network" if self.device.type == "cpu" else "batched"
            self._net = StackedTorchNetwork(c, self.device, products)
        self.optimizer_state = (
            None if c.compute == "numpy" else StackedOptimizerState(c, shapes, s, self.device)
        )
        self._template = q_network(c).to(self.device).requires_grad_(False)
        self._names = [name for name, _ in self._template.named_parameters()]
        self._exact_modules = c.compute == "matmul" and self.device.type == "cpu"
        self._stack_target = not self._has_target or (
            c.target_sync_interval == 1 and c.updates_per_slot == 1
        )

        side, d = c.grid_side, c.observation_size
        self.history = np.zeros((s, (d + 1) * c.window), np.float32)
        self._offset = np.asarray(c.obs_offset, np.float32)
        self._inv_scale = 1.0 / np.asarray(c.obs_scale, np.float32)
        self.replay = StackedReplay(s, c.replay_capacity, (1, side, side))
        self._all = np.arange(s)
        self._init_weights()
        if self.backend == "numpy" and single_experience(c):
            self._single = SingleExperienceBlocks(self)  # the single learner's own step

    def _init_weights(self) -> None:
        """Each seed's initial weights, drawn as its own learner draws them."""
        with torch.no_grad():
            for i, config in enumerate(self.configs):
                with torch.random.fork_rng(devices=[]):
                    torch.manual_seed(config.seed)
                    net = q_network(config)
                for view, p in zip(self.online.row(i), net.parameters(), strict=True):
                    view.copy_(p)
            if self.target is not None:
                self.target.flat.copy_(self.online.flat)

    @classmethod
    def from_learners(
        cls, learners: Sequence[MADQRLLearner], device: str | torch.device = "cpu", **kw
    ) -> StackedMADQRL:
        """Stack existing learners (same config but for the seed), taking each one's
        whole state: weights, optimiser, replay, window, counts and generator."""
        stack = cls([learner.config for learner in learners], device=device, **kw)
        for i, learner in enumerate(learners):
            exchange.take_state(stack, i, learner)
        return stack

    def learner(self, seed_index: int) -> MADQRLLearner:
        """Seed ``seed_index``'s learner as an ordinary :class:`MADQRLLearner` holding its
        whole state (a copy: it and the stack go on independently)."""
        return exchange.give_state(self, seed_index)

    # --- run-time knobs ------------------------------------------------------------------

    @property
    def learning_rate(self) -> float:
        return self._learning_rate

    @learning_rate.setter
    def learning_rate(self, value: float) -> None:
        self._learning_rate = check_value(PositiveFloat, value, "learning_rate")

    def current_epsilon(self, seed_index: int) -> float:
        """The epsilon seed ``seed_index``'s next :meth:`act` uses."""
        if self.epsilon is not None:
            return self.epsilon
        steps = int(self.steps[seed_index])
        if steps < self._random_slots:
            return 1.0
        return self.config.epsilon.value(steps - self._random_slots)

    # --- the state sequence mu(l) --------------------------------------------------------

    def _seeds(self, active) -> np.ndarray:
        return active_seeds(active, self._all)

    def _normalised(self, observations, seeds: np.ndarray) -> np.ndarray:
        values = np.asarray(observations, np.float32)
        shape = (self.n_seeds, *self._offset.shape)
        if values.shape != shape:
            raise ValueError(f"observations of shape {values.shape}, expected {shape}")
        t = (values[seeds] + self._offset) * self._inv_scale
        bad = ~np.isfinite(t).all(axis=1)
        if bad.any():
            i = int(seeds[np.flatnonzero(bad)[0]])
            raise ValueError(f"observation {values[i]} of seed index {i} is not finite")
        return t

    def _sequence(self, seeds: np.ndarray, t: np.ndarray) -> np.ndarray:
        """mu = (window, t) of each seed, flat with its zero pad: (len(seeds), side^2)."""
        side = self.config.grid_side
        image = np.zeros((len(seeds), side * side), np.float32)
        h = self.history.shape[1]
        image[:, :h] = self.history[seeds]
        image[:, h : h + t.shape[1]] = t
        return image

    def _push_window(self, seeds: np.ndarray, t: np.ndarray, actions: np.ndarray) -> None:
        if not self.history.shape[1]:
            return
        k = t.shape[1] + 1
        h = self.history[seeds]
        h[:, :-k] = h[:, k:].copy()
        h[:, -k:-1] = t
        h[:, -1] = actions / self.n_actions
        self.history[seeds] = h

    def begin_episode(self, active=None) -> None:
        """Forget the (t, y) windows (a new episode has no past); keep weights and replay."""
        self.history[self._seeds(active)] = 0.0

    # --- acting --------------------------------------------------------------------------

    def act(self, observations, active=None) -> np.ndarray:
        """Each seed's action: random in its first slots, then epsilon-greedy, with its
        own generator; advances the step counts. Inactive seeds get -1."""
        seeds = self._seeds(active)
        t = self._normalised(observations, seeds)
        actions = np.full(self.n_seeds, -1, np.int64)
        epsilons = [self.current_epsilon(i) for i in seeds.tolist()]
        self.steps[seeds] += 1
        rows = explore(self.rngs, seeds.tolist(), epsilons, self.n_actions, actions)
        if len(rows):
            chosen = seeds[rows]
            actions[chosen] = self._greedy(chosen, self._sequence(chosen, t[rows]))
        return actions

    def greedy(self, observations, active=None) -> np.ndarray:
        """Each seed's action of highest Q-value after its window (no exploration)."""
        seeds = self._seeds(active)
        actions = np.full(self.n_seeds, -1, np.int64)
        image = self._sequence(seeds, self._normalised(observations, seeds))
        actions[seeds] = self._greedy(seeds, image)
        return actions

    @torch.no_grad()
    def q_values(self, observations, active=None) -> np.ndarray:
        """(S, n_actions) Q-values after each seed's window (NaN rows for inactive seeds)."""
        seeds = self._seeds(active)
        out = np.full((self.n_seeds, self.n_actions), np.nan, np.float32)
        image = self._sequence(seeds, self._normalised(observations, seeds))
        out[seeds] = self._q(seeds, image)
        return out

    @torch.no_grad()
    def _q(self, seeds: np.ndarray, image: np.ndarray) -> np.ndarray:
        full = len(seeds) == self.n_seeds
        if not full and 2 * len(seeds) > self.n_seeds:  # cheaper than copying their rows
            padded = np.zeros((self.n_seeds, image.shape[1]), np.float32)
            padded[seeds] = image
            return self._q(self._all, padded)[seeds]
        if self.backend == "numpy":
            params = self.online.numpy() if full else self.online.sub(seeds).numpy()
            # ``sub`` with an index array copies; the single forward reads the copy
            return self._net.forward(params, image[:, None, :])[0][:, 0]
        params = self.online.views if full else self._rows(self.online, seeds).views
        states = torch.from_numpy(image).to(self.device)[:, None, :]
        return self._net.forward(params, states)[0][:, 0].cpu().numpy()

    def _rows(self, stack: StackedParameters, seeds: np.ndarray) -> StackedParameters:
        index = torch.as_tensor(seeds, device=self.device)
        part = stack.flat[index]
        return StackedParameters(stack.shapes, (len(seeds),), data=part, aligned=stack.aligned)

    @torch.no_grad()
    def _greedy(self, seeds: np.ndarray, image: np.ndarray) -> np.ndarray:
        q = self._q(seeds, image)
        if self.backend == "numpy":
            return q.argmax(axis=1)
        actions = torch.from_numpy(q).argmax(dim=1).numpy()
        if self._exact_modules:
            top2 = np.sort(q, axis=1)[:, -2:] if q.shape[1] > 1 else np.concatenate([q, q], 1)
            gap = top2[:, 1] - top2[:, 0]
            close = ~(gap > self.tie_tolerance * (1.0 + np.abs(top2[:, 1])))
            if q.shape[1] == 1:
                close[:] = False
            for row in np.flatnonzero(close):
                actions[row] = self._module_greedy(int(seeds[row]), image[row])
                self.exact_fallbacks += 1
        return actions

    def _module_greedy(self, seed_index: int, image: np.ndarray) -> int:
        """Seed ``seed_index``'s greedy action through the nn modules, as its learner."""
        side = self.config.grid_side
        params = dict(zip(self._names, self.online.row(seed_index), strict=True))
        state = torch.from_numpy(image.reshape(1, 1, side, side)).to(self.device)
        q = torch.func.functional_call(self._template, params, (state,))
        return int(q.argmax())

    # --- learning ------------------------------------------------------------------------

    def observe(
        self,
        observations,
        actions,
        rewards,
        next_observations,
        dones=None,
        active=None,
    ) -> np.ndarray:
        """Store each seed's (mu, y, v, mu') and run its C minibatch updates; returns the
        mean loss per seed (NaN where its learner would return None)."""
        seeds = self._seeds(active)
        taken = taken_actions(actions, seeds, self.n_seeds, self.n_actions)
        t = self._normalised(observations, seeds)
        t_next = self._normalised(next_observations, seeds)
        state = self._sequence(seeds, t)  # mu(l)
        self._push_window(seeds, t, taken)
        next_state = self._sequence(seeds, t_next)  # mu(l+1)
        scaled = np.asarray(rewards)[seeds] / self.config.reward_scale
        done = np.zeros(len(seeds), np.float32) if dones is None else np.asarray(dones)[seeds]
        side = self.config.grid_side
        shape = (len(seeds), 1, side, side)
        self.replay.add(seeds, state.reshape(shape), taken, scaled, next_state.reshape(shape), done)
        losses = np.full(self.n_seeds, np.nan)
        c = self.config
        if c.updates_per_slot == 0:
            return losses
        learning = seeds[self.replay.size[seeds] >= self._learning_starts]
        if not len(learning):
            return losses
        due = np.zeros(len(learning), bool)
        if self.target is not None:
            due = self.learn_slots[learning] % c.target_sync_interval == 0
        self.learn_slots[learning] += 1
        losses[learning] = self._learn(learning, due) / c.updates_per_slot
        return losses

    def _learn(self, seeds: np.ndarray, due: np.ndarray) -> np.ndarray:
        """The slot's C updates of each seed in ``seeds`` (its target synced first where
        ``due``); returns the summed losses.

        All seeds: contiguous blocks of ``chunk`` seeds, each block synced and stepped C
        times on views of its rows before the next (its weights stay in cache over the C
        steps). Some seeds: their rows are gathered, stepped and written back."""
        if self._single is not None:
            return self._learn_single(seeds, due)
        c = self.config
        total = np.zeros(len(seeds))
        if len(seeds) == self.n_seeds:
            chunk = self._block() if self.chunk is None else self.chunk
            for start in range(0, self.n_seeds, chunk):
                part = slice(start, start + chunk)
                whole = chunk >= self.n_seeds
                self._sync(part, due[part])
                online = self.online if whole else self.online.sub(part)
                target = self.target
                if target is not None and not whole:
                    target = target.sub(part)
                both = self.weights if whole else None
                grads = self._grads if whole else self._grads.sub(part)
                block = seeds[part]
                for _ in range(c.updates_per_slot):
                    batch = self.replay.gather(
                        block, self.replay.draw(block, c.batch_size, self.rngs)
                    )
                    total[part] += self._step(block, batch, online, target, both, grads)
            return total
        self._sync(seeds, due)
        online = self._rows(self.online, seeds)
        target = None if self.target is None else self._rows(self.target, seeds)
        grads = StackedParameters(online.shapes, (len(seeds),), self.device, aligned=False)
        for _ in range(c.updates_per_slot):
            batch = self.replay.gather(seeds, self.replay.draw(seeds, c.batch_size, self.rngs))
            total += self._step(seeds, batch, online, target, None, grads)
        with torch.no_grad():
            self.online.flat[torch.as_tensor(seeds, device=self.device)] = online.flat
        return total

    def _learn_single(self, seeds: np.ndarray, due: np.ndarray) -> np.ndarray:
        """:meth:`_learn` through the single learner's batch-1 step: all seeds in blocks
        on views of their rows, some seeds gathered in blocks of at most the same size."""
        single = self._single
        total = np.zeros(len(seeds))
        if len(seeds) == self.n_seeds:
            chunk = self._block() if self.chunk is None else self.chunk
            for start in range(0, self.n_seeds, chunk):
                part = slice(start, min(start + chunk, self.n_seeds))
                self._sync(part, due[part])
                total[part] = single.learn(seeds[part], single.block(part.start, part.stop))
            return total
        self._sync(seeds, due)
        chunk = self._block_of(len(seeds)) if self.chunk is None else self.chunk
        for start in range(0, len(seeds), chunk):
            part = slice(start, start + chunk)
            total[part] = single.learn_rows(seeds[part])
        return total

    def _block(self) -> int:
        """Seeds per block when no ``chunk`` was given: all of them, or for the numpy
        backend equal blocks of at most :data:`NUMPY_BLOCK`."""
        return self._block_of(self.n_seeds)

    def _block_of(self, n: int) -> int:
        if self.backend != "numpy" or n <= NUMPY_BLOCK:
            return n
        blocks = -(-n // NUMPY_BLOCK)
        return -(-n // blocks)

    @torch.no_grad()
    def _sync(self, rows: slice | np.ndarray, due: np.ndarray) -> None:
        """Copy the online weights of ``rows`` (a block or index array) whose sync is
        ``due`` into their target rows."""
        if self.target is None or not due.any():
            return
        if isinstance(rows, slice) and due.all():
            self.target.flat[rows].copy_(self.online.flat[rows])
            return
        index = np.arange(self.n_seeds)[rows][due] if isinstance(rows, slice) else rows[due]
        index = torch.as_tensor(index, device=self.device)
        self.target.flat[index] = self.online.flat[index]

    def _step(self, seeds, batch, online, target, both, grads) -> np.ndarray:
        if self.backend == "numpy":
            from smca.learning.stacked.numpy_step import numpy_step

            return numpy_step(self, seeds, batch, online, target, both)
        from smca.learning.stacked.torch_step import torch_step

        return torch_step(self, seeds, batch, online, target, both, grads)

    def finite(self) -> np.ndarray:
        """Per seed: whether every weight is finite (False once an update diverged)."""
        return torch.isfinite(self.online.flat).all(dim=1).cpu().numpy()

    # --- memory --------------------------------------------------------------------------

    def memory_breakdown(self, seed_index: int) -> dict[str, int]:
        """Seed ``seed_index``'s bytes by part, as its own learner reports them."""
        c = self.config
        params = 4 * self.online.count
        optimizer = 0
        if self.optimizer_state is not None and self.learn_slots[seed_index] > 0:
            optimizer = self.optimizer_state.bytes_of(seed_index)
        side = c.grid_side
        return {
            "parameters": params,
            "target_parameters": params if self.target is not None else 0,
            "optimizer_state": optimizer,
            "replay": self.replay.nbytes(seed_index),
            "state_window": self.history[0].nbytes + 2 * 4 * side * side,
        }

    def memory_bytes(self, seed_index: int) -> int:
        return sum(self.memory_breakdown(seed_index).values())
