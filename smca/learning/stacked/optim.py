"""The single learner's optimiser step, applied to many networks in one call.

:class:`~smca.learning.madqrl.MADQRLLearner` steps a ``torch.optim`` SGD or Adam over
its eight parameter tensors. Here the same functional step (``torch.optim.sgd.sgd`` /
``torch.optim.adam.adam``, with the settings such an optimiser would have) runs over the
eight tensors of every network at once: a list of per-network views of the stacked
rows. Each tensor is processed as the single optimiser processes it (same length, same
kernel), so each network's step is bit for bit its own learner's.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import Tensor
from torch.optim.adam import adam as adam_step
from torch.optim.sgd import sgd as sgd_step

from smca.learning.madqrl import MADQRLConfig
from smca.learning.stacked.layout import StackedParameters


def optimizer_defaults(config: MADQRLConfig, device: torch.device) -> tuple[str, dict]:
    """(kind, settings) of the optimiser a single learner of ``config`` builds: the same
    constructor call, on a dummy tensor, so that a torch without a fused kernel falls
    back here exactly as it does there."""
    kwargs: dict = {"lr": config.effective_learning_rate, "weight_decay": config.weight_decay}
    if config.optimizer == "sgd":
        kind, kwargs["momentum"] = torch.optim.SGD, config.momentum
    else:
        kind = torch.optim.Adam
    dummy = [torch.zeros(1, device=device, requires_grad=True)]
    optimizer = None
    if config.fused_optimizer:
        try:
            optimizer = kind(dummy, fused=True, **kwargs)
        except (RuntimeError, TypeError, ValueError):
            optimizer = None
    if optimizer is None:
        optimizer = kind(dummy, **kwargs)
    return config.optimizer, dict(optimizer.defaults)


class StackedOptimizerState:
    """The optimiser state of S networks: SGD momentum buffers, or Adam's two moments
    and step counts, as stacked rows beside the weights; ``started[s]`` tells whether
    network s has taken a step (its single optimiser has state only from then on)."""

    def __init__(self, config: MADQRLConfig, shapes, seeds: int, device: torch.device) -> None:
        self.kind, self.defaults = optimizer_defaults(config, device)
        self.shapes = shapes
        self.started = torch.zeros(seeds, dtype=torch.bool)
        self.momentum: StackedParameters | None = None
        self.exp_avg: StackedParameters | None = None
        self.exp_avg_sq: StackedParameters | None = None
        self.steps: Tensor | None = None
        if self.kind == "sgd" and self.defaults["momentum"] != 0:
            self.momentum = StackedParameters(shapes, (seeds,), device)
        elif self.kind == "adam":
            if self.defaults.get("amsgrad"):
                raise ValueError("amsgrad is not a MADQRL setting")
            self.exp_avg = StackedParameters(shapes, (seeds,), device)
            self.exp_avg_sq = StackedParameters(shapes, (seeds,), device)
            self.steps = torch.zeros((seeds, len(shapes)), dtype=torch.float32, device=device)

    def step(
        self,
        seeds: Sequence[int],
        params: StackedParameters,
        grads: StackedParameters,
        learning_rate: float,
    ) -> None:
        """One optimiser step of each network in ``seeds``; ``params`` and ``grads`` hold
        those networks in that order (rows 0..len(seeds)-1)."""
        d = self.defaults
        n = len(seeds)
        p_list = [view[i] for i in range(n) for view in params.views]
        g_list = [view[i] for i in range(n) for view in grads.views]
        if self.kind == "adam":
            m_list = [view[s] for s in seeds for view in self.exp_avg.views]
            v_list = [view[s] for s in seeds for view in self.exp_avg_sq.views]
            t_list = [self.steps[s, k] for s in seeds for k in range(len(self.shapes))]
            beta1, beta2 = d["betas"]
            adam_step(
                p_list,
                g_list,
                m_list,
                v_list,
                [],
                t_list,
                foreach=d.get("foreach"),
                capturable=d.get("capturable", False),
                differentiable=d.get("differentiable", False),
                fused=d.get("fused"),
                decoupled_weight_decay=d.get("decoupled_weight_decay", False),
                amsgrad=False,
                beta1=beta1,
                beta2=beta2,
                lr=learning_rate,
                weight_decay=d["weight_decay"],
                eps=d["eps"],
                maximize=d.get("maximize", False),
            )
        else:
            self._sgd(seeds, p_list, g_list, learning_rate)
        self.started[list(seeds)] = True

    def _sgd(self, seeds, p_list, g_list, learning_rate: float) -> None:
        d = self.defaults
        kwargs = {
            "weight_decay": d["weight_decay"],
            "momentum": d["momentum"],
            "lr": learning_rate,
            "dampening": d.get("dampening", 0.0),
            "nesterov": d.get("nesterov", False),
            "maximize": d.get("maximize", False),
            "foreach": d.get("foreach"),
            "fused": d.get("fused"),
        }
        count = len(self.shapes)
        if self.momentum is None:
            sgd_step(p_list, g_list, [None] * len(p_list), **kwargs)
            return
        # A network's first step starts its buffers from its gradient: run the networks
        # that have buffers and those that have none as two calls, as each alone would.
        for first in (False, True):
            rows = [i for i, s in enumerate(seeds) if bool(self.started[s]) != first]
            if not rows:
                continue
            params = [p_list[i * count + k] for i in rows for k in range(count)]
            grads = [g_list[i * count + k] for i in rows for k in range(count)]
            buffers = (
                [None] * len(params)
                if first
                else [view[seeds[i]] for i in rows for view in self.momentum.views]
            )
            sgd_step(params, grads, buffers, **kwargs)
            if first:
                for j, i in enumerate(rows):
                    for k, view in enumerate(self.momentum.views):
                        view[seeds[i]].copy_(buffers[j * count + k])

    def state_of(self, seed: int) -> list[dict[str, Tensor]] | None:
        """The per-parameter state a single optimiser of network ``seed`` would hold
        (None before its first step)."""
        if not bool(self.started[seed]):
            return None
        if self.kind == "adam":
            return [
                {
                    "step": self.steps[seed, k].clone(),
                    "exp_avg": self.exp_avg.views[k][seed].clone(),
                    "exp_avg_sq": self.exp_avg_sq.views[k][seed].clone(),
                }
                for k in range(len(self.shapes))
            ]
        if self.momentum is None:
            return [{} for _ in self.shapes]
        return [{"momentum_buffer": view[seed].clone()} for view in self.momentum.views]

    def load(self, seed: int, states: list[dict[str, Tensor]] | None) -> None:
        """Set network ``seed``'s state from a single optimiser's (None: not started)."""
        if states is None or not any(states):  # no step yet (plain SGD never has state)
            self.started[seed] = False
            return
        for k, entry in enumerate(states):
            if self.kind == "adam":
                self.steps[seed, k] = entry["step"]
                self.exp_avg.views[k][seed].copy_(entry["exp_avg"])
                self.exp_avg_sq.views[k][seed].copy_(entry["exp_avg_sq"])
            elif self.momentum is not None:
                self.momentum.views[k][seed].copy_(entry["momentum_buffer"])
        self.started[seed] = True

    def bytes_of(self, seed: int) -> int:
        """Bytes of the tensors of :meth:`state_of`, as ``memory_breakdown`` counts them."""
        states = self.state_of(seed) or []
        return sum(t.numel() * t.element_size() for s in states for t in s.values())
