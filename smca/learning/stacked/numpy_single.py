"""The paper's single-experience step (batch 1, mse, plain SGD) for blocks of a stack's
networks: the single learner's own :class:`~smca.learning.madqrl.single_step.
SingleExperienceStep`, run on n networks at once.

Why not the stack's general step: at a batch of one the general step's time goes to
allocating its arrays and to products it need not make (the output layer's gradient is
one row, ``grad_q @ wo`` one scaled row); the single learner's step makes neither and
lives in buffers made once, so a stack of n networks takes it with a network axis in
front (:class:`~smca.learning.madqrl.single_step.StepWeights`). It is then the same
code as the single learner's, so each network's bits are its learner's, also once a
learner has diverged (where the general step's infinities spread otherwise).

Blocks of the stack's contiguous rows are stepped on views of the rows; a set of rows
that is not a block (the seeds that learn this slot) is gathered into buffers kept per
size, stepped, and written back.
"""

from __future__ import annotations

import numpy as np
import torch

from smca.learning.madqrl import q_network
from smca.learning.madqrl.single_step import SingleExperienceStep, StepWeights
from smca.learning.matmul_q import NumpyQNetwork
from smca.learning.stacked.layout import StackedParameters

F32 = np.float32


def single_experience(config) -> bool:
    """Whether a config's update is the single-experience step (as the learner's)."""
    return (
        config.batch_size == 1
        and config.loss == "mse"
        and not config.weight_decay
        and config.grad_clip_norm is None
    )


class SingleExperienceBlocks:
    """The single-experience steps of a numpy :class:`~smca.learning.stacked.
    StackedMADQRL`, one per block of rows (and per size of gathered rows), made once."""

    def __init__(self, stack) -> None:
        self.stack = stack
        c = stack.config
        self.structure = NumpyQNetwork(q_network(c), c.grid_side)
        self._blocks: dict[tuple[int, int], SingleExperienceStep] = {}
        self._gathered: dict[int, tuple] = {}

    def _step(self, online: StackedParameters, target: StackedParameters | None):
        stacked = self.stack._stack_target
        weights = StepWeights(online.numpy(), self.structure)
        bootstrap = (
            None if target is None or stacked else StepWeights(target.numpy(), self.structure)
        )
        return SingleExperienceStep(weights, bootstrap, stacked)

    def block(self, start: int, stop: int) -> SingleExperienceStep:
        """The step of rows ``start:stop``, on views of the stack's weights."""
        key = (start, stop)
        step = self._blocks.get(key)
        if step is None:
            stack = self.stack
            part = slice(start, stop)
            target = None if stack.target is None else stack.target.sub(part)
            step = self._blocks[key] = self._step(stack.online.sub(part), target)
        return step

    def gathered(self, n: int) -> tuple:
        """(online rows, target rows or None, step) of ``n`` gathered networks."""
        held = self._gathered.get(n)
        if held is None:
            stack = self.stack
            shapes = stack.online.shapes
            online = StackedParameters(shapes, (n,))
            target = None if stack.target is None else StackedParameters(shapes, (n,))
            held = self._gathered[n] = (online, target, self._step(online, target))
        return held

    def learn(self, seeds: np.ndarray, step: SingleExperienceStep) -> np.ndarray:
        """The slot's C updates of the networks of ``seeds`` (in ``step``'s rows, in
        order); the summed losses, as each learner sums its own."""
        stack = self.stack
        c, replay = stack.config, stack.replay
        gamma, lr = F32(c.gamma), F32(stack.learning_rate)
        nets = step._nets
        n = len(seeds)
        total = np.zeros(n)
        generators = [stack.rngs[i] for i in seeds.tolist()]
        sizes = replay.size[seeds].tolist()
        index = np.empty((n, 1), np.int64)
        for _ in range(c.updates_per_slot):
            # each learner's draw of one row: numpy's bounded draw of one value is the
            # same with and without a size (smca.learning.madqrl.backends), and cheaper
            for row, (rng, size) in enumerate(zip(generators, sizes, strict=True)):
                index[row, 0] = rng.integers(0, size)
            batch = replay.gather(seeds, index)
            states, actions, rewards, next_states, dones = (x[:, 0] for x in batch)
            q, next_q = step.q_pair(states.reshape(n, -1), next_states.reshape(n, -1))
            target = rewards + gamma * (1.0 - dones) * next_q
            error = q[nets, actions] - target
            step.step(actions, error * F32(2.0), lr)
            total += error * error
        return total

    def learn_rows(self, seeds: np.ndarray) -> np.ndarray:
        """:meth:`learn` for rows that are not a block: gathered, stepped, written back
        (targets synced already)."""
        stack = self.stack
        online, target, step = self.gathered(len(seeds))
        index = torch.as_tensor(seeds)
        with torch.no_grad():
            torch.index_select(stack.online.flat, 0, index, out=online.flat)
            if target is not None:
                torch.index_select(stack.target.flat, 0, index, out=target.flat)
            total = self.learn(seeds, step)
            stack.online.flat.index_copy_(0, index, online.flat)
        return total
