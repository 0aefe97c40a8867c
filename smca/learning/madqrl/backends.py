"""The three ways a MADQRL learner runs eq. 9's update, one class each with one entry
point, :meth:`update` (one SGD step on a minibatch drawn from the learner's replay; the
mean loss back):

- :class:`ModulesUpdate`: the ``nn`` modules and autograd, the reference;
- :class:`MatmulUpdate`: the same network as matrix products with the gradient written
  out (:class:`~smca.learning.matmul_q.MatmulQNetwork`), about twice as fast on a CPU;
- :class:`NumpyUpdate`: numpy on the parameters' own memory (plain SGD only), several
  times faster at the paper's single-experience steps, and the learner acts through it.

All three draw the same minibatch from the same generator and compute the same targets,
loss, gradient, weight decay, clipping and step, to float rounding.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from smca.learning.madqrl.sgd_step import DirectSGDStep
from smca.learning.madqrl.single_step import SingleExperienceStep, single_network
from smca.learning.madqrl.state import LearnerState
from smca.learning.matmul_q import BufferedPasses, MatmulQNetwork, NumpyQNetwork


def _stacks(learner: LearnerState) -> bool:
    """Whether the bootstrap weights equal the online ones at update time (no target
    network, or one synced before each single update): one forward pass serves both."""
    c = learner.config
    return learner.target is None or (c.target_sync_interval == 1 and c.updates_per_slot == 1)


class ModulesUpdate:
    """The update through ``nn`` modules and autograd."""

    def __init__(self, learner: LearnerState) -> None:
        self.learner = learner
        self._loss = F.mse_loss if learner.config.loss == "mse" else F.huber_loss
        self._bootstrap = learner.online if learner.target is None else learner.target

    def update(self) -> float:
        learner, c = self.learner, self.learner.config
        batch = learner.replay.sample(c.batch_size, learner.rng)
        with torch.no_grad():
            next_q = self._bootstrap(batch.next_states).max(dim=1).values
            target = batch.rewards + c.gamma * (1.0 - batch.dones) * next_q
        q = learner.online(batch.states).gather(1, batch.actions.unsqueeze(1)).squeeze(1)
        loss = self._loss(q, target)
        optimizer = learner.optimizer
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        if c.grad_clip_norm is not None:
            nn.utils.clip_grad_norm_(learner.online_params, c.grad_clip_norm)
        optimizer.step()
        return loss.item()


class MatmulUpdate:
    """The update with the network as matrix products: the gradient lands in views of one
    flat buffer, so clipping is one norm and one scale.

    The minibatch is read straight from the replay's numpy columns into one
    preallocated input (the rows of mu, then those of mu') and gathered into the network's patch
    order in one pass;
    the targets and the loss gradient on the few Q-values in numpy (the same float32
    operations, in the same order, as torch's on them), so the torch calls left are the
    network's own and the loss."""

    def __init__(self, learner: LearnerState) -> None:
        self.learner = learner
        c = learner.config
        self._loss = torch._C._nn.mse_loss if c.loss == "mse" else torch._C._nn.huber_loss
        self._loss_args = () if c.loss == "mse" else (1.0,)  # huber's delta
        self._mean = torch.nn._reduction.get_enum("mean")
        self.net = MatmulQNetwork(learner.online, c.grid_side)  # params in online_params order
        self.target = None if _stacks(learner) else MatmulQNetwork(learner.target, c.grid_side)
        params = learner.online_params
        sizes = [p.numel() for p in params]
        self.flat_grad = torch.zeros(sum(sizes))
        pieces = torch.split(self.flat_grad, sizes)
        self.grads = [g.view_as(p) for g, p in zip(pieces, params, strict=True)]
        self._step = DirectSGDStep(params, self.grads)
        stacked = self.target is None
        self._passes = BufferedPasses(self.net, c.batch_size) if stacked else None
        n = c.batch_size
        self._pixel_index = torch.from_numpy(self.net.pixel_index)
        self._images = np.empty((2 * n, c.grid_side * c.grid_side), np.float32)  # mu, mu'
        self._images_t = torch.from_numpy(self._images)
        self._image_halves = (self._images[:n], self._images[n:])
        self._pixels_t = torch.empty(2 * n, len(self._pixel_index))
        self._rows = np.arange(n)
        self._grad_q = np.zeros((n, c.n_actions), np.float32)
        self._grad_q_t = torch.from_numpy(self._grad_q)
        self._gamma = np.float32(c.gamma)  # torch multiplies a float32 tensor in float32
        scale = 2.0 if c.loss == "mse" else 1.0
        self._grad_scale = np.float32(scale / n)

    def _read(self, rows: np.ndarray, columns: dict[str, np.ndarray]) -> None:
        """The states and next states at ``rows``, as the network's input pixels, into
        :attr:`_pixels_t` (the rows of mu, then those of mu')."""
        states, following = columns["states"], columns["next_states"]
        mu, mu_next = self._image_halves
        np.take(states.reshape(len(states), -1), rows, axis=0, out=mu, mode="clip")
        np.take(following.reshape(len(states), -1), rows, axis=0, out=mu_next, mode="clip")
        torch.index_select(self._images_t, 1, self._pixel_index, out=self._pixels_t)

    @torch.no_grad()
    def update(self) -> float:
        learner, c = self.learner, self.learner.config
        replay = learner.replay
        rows = replay.sample_index(c.batch_size, learner.rng)  # the draw of replay.sample
        n = len(rows)
        columns = replay.arrays
        self._read(rows, columns)
        passes = self._passes
        if passes is not None:  # one pass over mu and mu' with the same weights
            q_all = passes.forward(self._pixels_t).numpy()
            q, next_q = q_all[:n], q_all[n:].max(axis=1)
        else:
            q_t, acts = self.net.forward_pixels_in_no_grad(self._pixels_t[:n])
            q = q_t.numpy()
            following = self.target.forward_pixels_in_no_grad(self._pixels_t[n:])[0]
            next_q = following.numpy().max(axis=1)
        not_done = 1.0 - columns["dones"][rows]
        target = columns["rewards"][rows] + self._gamma * not_done * next_q
        actions = columns["actions"][rows]
        q_taken = q[self._rows, actions]
        grad_q = self._grad_q
        grad_q[self._rows, actions] = self._loss_gradient(q_taken - target)
        if passes is not None:
            passes.backward(self._grad_q_t, self.grads)
        else:
            self.net.backward_in_no_grad(acts, self._grad_q_t, self.grads)
        grad_q[self._rows, actions] = 0.0
        if c.grad_clip_norm is not None:
            self._clip(c.grad_clip_norm)
        self._step.step(learner.optimizer)
        q_taken_t, target_t = torch.from_numpy(q_taken), torch.from_numpy(target)
        return self._loss(q_taken_t, target_t, self._mean, *self._loss_args).item()

    def _loss_gradient(self, error: np.ndarray) -> np.ndarray:
        """d loss / d Q(mu, y) of the mean loss, given ``error`` = Q(mu, y) - target
        (overwritten): 2 error / n for mse, the error clamped to +-1 (delta 1) / n for
        huber, as torch's mse_loss and huber_loss backwards."""
        if self.learner.config.loss != "mse":  # clamp: max then min, as np.clip and torch
            np.maximum(error, -1.0, out=error)
            np.minimum(error, 1.0, out=error)
        error *= self._grad_scale
        return error

    def _clip(self, max_norm: float) -> None:
        """``clip_grad_norm_`` on the flat gradient buffer: one norm and at most one scale
        (the same coefficient, max_norm / (norm + 1e-6) when below 1)."""
        norm = float(torch.linalg.vector_norm(self.flat_grad))
        coefficient = max_norm / (norm + 1e-6)
        if coefficient < 1.0:
            self.flat_grad.mul_(coefficient)


def _head(acts: tuple[np.ndarray, ...], n: int, net: NumpyQNetwork) -> tuple[np.ndarray, ...]:
    """The numpy activations of the first ``n`` samples of a stacked forward pass."""
    patches, h1, w2, h2, flat, h3 = acts
    rows = n * net.p
    taps = h1.shape[0] // h2.shape[0]
    return (patches[: rows * taps], h1[: rows * taps], w2, h2[:rows], flat[:n], h3[:n])


class NumpyUpdate:
    """The update in numpy on the parameters' memory (plain SGD); the learner's Q-values
    come from :attr:`net` too."""

    def __init__(self, learner: LearnerState) -> None:
        self.learner = learner
        side = learner.config.grid_side
        c = learner.config
        self.net = NumpyQNetwork(learner.online, side)
        self.target = None if learner.target is None else NumpyQNetwork(learner.target, side)
        self._stack = self.target is None or _stacks(learner)
        single = c.batch_size == 1 and c.loss == "mse" and not c.weight_decay
        self._single = (
            SingleExperienceStep(
                single_network(self.net),
                None if self.target is None else single_network(self.target),
                self._stack,
            )
            if single and c.grad_clip_norm is None
            else None
        )
        self._taken = np.zeros(1, np.int64)  # the sampled action, as the step takes it

    def update(self) -> float:
        learner, c = self.learner, self.learner.config
        if self._single is not None:
            return self._single_update()
        states, actions, rewards, next_states, dones = learner.replay.sample_arrays(
            c.batch_size, learner.rng
        )
        n = len(actions)
        net = self.net
        if self._stack:
            q_both, acts = net.forward(np.concatenate((states, next_states)).reshape(2 * n, -1))
            q, next_q = q_both[:n], q_both[n:].max(axis=1)
            acts = _head(acts, n, net)
        else:
            q, acts = net.forward(states.reshape(n, -1))
            next_q = self.target.q_values(next_states.reshape(n, -1)).max(axis=1)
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
        step = np.float32(learner.learning_rate)
        for p, g in zip(net.params, grads, strict=True):
            p -= step * g
        return loss

    def _single_update(self) -> float:
        """:meth:`update` at a batch of one (mse, plain SGD, no decay or clipping), as
        :class:`~smca.learning.madqrl.single_step.SingleExperienceStep`: every float
        operation of the general step, in buffers, on numpy scalars where it has one
        element."""
        learner = self.learner
        replay = learner.replay
        # the draw of sample_index(1, rng): numpy's bounded draw of one value is the same
        # with and without a size, and cheaper without
        row = int(learner.rng.integers(0, len(replay)))
        state, action, reward, next_state, done = replay.transition(row)
        q, next_q = self._single.q_pair(state.reshape(1, -1), next_state.reshape(1, -1))
        target = reward + np.float32(learner.config.gamma) * (1.0 - done) * next_q[0]
        error = q[0, action] - target
        taken = self._taken
        taken[0] = action
        self._single.step(taken, (error * np.float32(2.0))[None], np.float32(learner.learning_rate))
        return float(error * error)


BACKENDS = {"modules": ModulesUpdate, "matmul": MatmulUpdate, "numpy": NumpyUpdate}
"""network_compute -> the update class."""
