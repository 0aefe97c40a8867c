"""Moving one seed's whole state between a stack and an ordinary learner.

The one place that knows how a :class:`~smca.learning.madqrl.MADQRLLearner` keeps its
state (weights, target, optimiser, replay, window, counts, generator), so that a stack
of S seeds can hand any seed out as a learner to save, measure or run alone, and take
learners in (e.g. loaded from checkpoints) to run them together.
"""

from __future__ import annotations

import torch

from smca.learning.madqrl import MADQRLLearner


def give_state(stack, i: int) -> MADQRLLearner:
    """Seed ``i`` of ``stack`` as a new learner holding a copy of its state."""
    learner = MADQRLLearner(stack.configs[i])
    with torch.no_grad():
        for p, v in zip(learner.online_params, stack.online.row(i), strict=True):
            p.copy_(v.cpu())
        if stack.target is not None:
            for p, v in zip(learner._target_params, stack.target.row(i), strict=True):
                p.copy_(v.cpu())
    if stack.learning_rate != learner.learning_rate:
        learner.learning_rate = stack.learning_rate
    state = stack.optimizer_state
    if state is not None and stack.learn_slots[i] > 0:
        optimizer = learner.optimizer  # its learner has built it by its first update
        entries = state.state_of(i)
        if entries is not None:
            for p, entry in zip(learner.online_params, entries, strict=True):
                if entry:
                    optimizer.state[p] = {k: v.cpu() for k, v in entry.items()}
    stack.replay.export(i, learner.replay)
    learner.history[:] = stack.history[i]
    learner.steps = int(stack.steps[i])
    learner.learn_slots = int(stack.learn_slots[i])
    learner.epsilon = stack.epsilon
    learner.rng.bit_generator.state = stack.rngs[i].bit_generator.state
    return learner


def take_state(stack, i: int, learner: MADQRLLearner) -> None:
    """Make seed ``i`` of ``stack`` continue from ``learner``'s state."""
    if learner.config != stack.configs[i]:
        raise ValueError(f"learner {i} has another config than the stack's seed {i}")
    device = stack.device
    with torch.no_grad():
        for v, p in zip(stack.online.row(i), learner.online_params, strict=True):
            v.copy_(p.detach().to(device))
        if stack.target is not None:
            for v, p in zip(stack.target.row(i), learner._target_params, strict=True):
                v.copy_(p.detach().to(device))
    if stack.optimizer_state is not None:
        optimizer = learner._optimizer
        entries = None
        if optimizer is not None:
            entries = [
                {k: v.to(device) for k, v in optimizer.state.get(p, {}).items()}
                for p in learner.online_params
            ]
        stack.optimizer_state.load(i, entries)
    if i == 0:
        stack.learning_rate = learner.learning_rate
    elif learner.learning_rate != stack.learning_rate:
        raise ValueError("the learners' learning rates differ; a stack shares one")
    stack.replay.load(i, learner.replay)
    stack.history[i] = learner.history
    stack.steps[i] = learner.steps
    stack.learn_slots[i] = learner.learn_slots
    if i == 0:
        stack.epsilon = learner.epsilon
    elif learner.epsilon != stack.epsilon:
        raise ValueError("the learners' epsilon overrides differ; a stack shares one")
    stack.rngs[i].bit_generator.state = learner.rng.bit_generator.state
