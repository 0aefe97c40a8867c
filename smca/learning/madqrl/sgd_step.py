"""A fused ``torch.optim.SGD``'s step as its one kernel call.

Why: at MADQRL's sizes the fused SGD kernel takes a few tens of microseconds, and
``optimizer.step()`` spends several times that in Python around it (the profiler's
record_function, the hooks, gathering the parameters with gradients, grouping them by
device and dtype). :class:`DirectSGDStep` calls ``torch._fused_sgd_`` with the arguments
``step()`` would pass (the same kernel, the same tensors, the same floats) and keeps the
momentum buffers in the optimiser's own state, so ``state_dict``, checkpoints,
``param_groups[0]["lr"]`` and a ``load_state_dict`` work as before. Whenever the
optimiser is not one it can stand in for (another kind, several groups, step hooks,
AMP's grad scaling, a tensor learning rate), it attaches the gradients and calls
``step()``.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch.optim import optimizer as torch_optimizer

_FUSED_SGD = getattr(torch, "_fused_sgd_", None)
"""The fused SGD kernel ``torch.optim.SGD(fused=True)`` calls; ``None`` in a torch
without it (every step then goes through ``step()``)."""


def _no_hooks(optimizer: torch.optim.Optimizer) -> bool:
    try:
        return not (
            optimizer._optimizer_step_pre_hooks
            or optimizer._optimizer_step_post_hooks
            or torch_optimizer._global_optimizer_pre_hooks
            or torch_optimizer._global_optimizer_post_hooks
        )
    except AttributeError:  # a torch that keeps its hooks elsewhere: let step() run them
        return False


class DirectSGDStep:
    """``optimizer.step()`` on ``params`` with gradients ``grads`` (one per parameter,
    in order), for an optimiser that may be rebuilt or reloaded between calls."""

    def __init__(self, params: Sequence[torch.nn.Parameter], grads: Sequence[torch.Tensor]):
        self.params = list(params)
        self.grads = list(grads)
        self._group: dict | None = None  # the param group last checked to be one we run

    def _direct(self, optimizer: torch.optim.Optimizer) -> dict | None:
        """The param group to step directly, or None where ``step()`` must run."""
        groups = optimizer.param_groups
        if len(groups) == 1 and groups[0] is self._group:
            return self._group if _no_hooks(optimizer) else None
        self._group = None
        if _FUSED_SGD is None or type(optimizer) is not torch.optim.SGD or len(groups) != 1:
            return None
        group = groups[0]
        same = len(group["params"]) == len(self.params) and all(
            p is q for p, q in zip(group["params"], self.params, strict=True)
        )
        if not (same and group.get("fused")) or group.get("differentiable", True):
            return None
        if getattr(optimizer, "grad_scale", None) is not None:
            return None
        if getattr(optimizer, "found_inf", None) is not None:
            return None
        self._group = group
        return group if _no_hooks(optimizer) else None

    def step(self, optimizer: torch.optim.Optimizer) -> None:
        group = self._direct(optimizer)
        lr = None if group is None else group["lr"]
        if group is None or isinstance(lr, torch.Tensor):
            self._step_through(optimizer)
            return
        momentum = group["momentum"]
        buffers: list[torch.Tensor] = []
        first = False
        if momentum != 0:
            state = optimizer.state
            held = [state[p].get("momentum_buffer") for p in self.params]
            first = all(b is None for b in held)
            if not first and any(b is None for b in held):
                self._step_through(optimizer)  # a partial state: step() says what it makes of it
                return
            buffers = [torch.empty_like(g) for g in self.grads] if first else held
        _FUSED_SGD(
            self.params,
            self.grads,
            buffers,
            weight_decay=group["weight_decay"],
            momentum=momentum,
            lr=lr,
            dampening=group["dampening"],
            nesterov=group["nesterov"],
            maximize=group["maximize"],
            is_first_step=first,
            grad_scale=None,
            found_inf=None,
        )
        if first:
            for p, buffer in zip(self.params, buffers, strict=True):
                optimizer.state[p]["momentum_buffer"] = buffer

    def _step_through(self, optimizer: torch.optim.Optimizer) -> None:
        for p, grad in zip(self.params, self.grads, strict=True):
            p.grad = grad  # (re)attach: survives a zero_grad(set_to_none=True) elsewhere
        optimizer.step()
