"""The field learner's batch-1 SGD step on n stacked networks: milliseconds per network.

What stacking the field's MADQRL learners can save is bounded by the single-experience
step (:class:`~smca.learning.madqrl.single_step.SingleExperienceStep`) itself: this times
its forward passes (``q_pair``: mu on the online weights, mu' on the target) and its
SGD step on n = 1, 2, 4, 10, 15 networks of the field transmitter's config, per network,
the sizes taking turns over ``--rounds`` rounds (median reported). n = 1 is the single
learner's own step.

    python -m benchmarks.stacked_step [--sizes 1,2,4,10,15] [--steps 400] [--rounds 3]
                                      [--json FILE]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections.abc import Sequence
from pathlib import Path

from benchmarks.output import json_target, write_json


def step_of(n: int):
    import numpy as np
    import torch

    from fungus_world.field import FieldConfig
    from smca.learning.madqrl import q_network
    from smca.learning.madqrl.single_step import SingleExperienceStep, StepWeights
    from smca.learning.matmul_q import NumpyQNetwork
    from smca.learning.stacked.layout import StackedParameters, parameter_shapes

    config = FieldConfig().resolved_minds.learning.learner_config("madqrl", "transmitter", 50, 1)
    structure = NumpyQNetwork(q_network(config), config.grid_side)
    online = StackedParameters(parameter_shapes(config), (n,))
    target = StackedParameters(parameter_shapes(config), (n,))
    with torch.no_grad():
        online.flat.uniform_(-0.05, 0.05, generator=torch.Generator().manual_seed(n))
        target.flat.copy_(online.flat)
    step = SingleExperienceStep(
        StepWeights(online.numpy(), structure), StepWeights(target.numpy(), structure), False
    )
    rng = np.random.default_rng(0)
    side = config.grid_side**2
    states = rng.random((n, side)).astype(np.float32)
    next_states = rng.random((n, side)).astype(np.float32)
    actions = rng.integers(0, config.n_actions, n)
    return step, states, next_states, actions


def time_size(n: int, steps: int) -> tuple[float, float]:
    """(forward ms, step ms) per network of ``steps`` calls on n networks."""
    import numpy as np

    step, states, next_states, actions = step_of(n)
    nets = np.arange(n)
    lr = np.float32(1e-4)
    for _ in range(20):
        q, next_q = step.q_pair(states, next_states)
        step.step(actions, (q[nets, actions] - next_q) * np.float32(2e-3), lr)
    started = time.process_time()
    for _ in range(steps):
        q, next_q = step.q_pair(states, next_states)
    forward = (time.process_time() - started) / steps / n * 1e3
    grad = (q[nets, actions] - next_q) * np.float32(2e-3)
    started = time.process_time()
    for _ in range(steps):
        step.step(actions, grad, lr)
    return forward, (time.process_time() - started) / steps / n * 1e3


def main(argv: Sequence[str] | None = None) -> dict:
    import torch

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1,2,4,10,15")
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    args.json = json_target(parser, args.json)
    sizes = [int(x) for x in args.sizes.split(",") if x]
    if not sizes or min(sizes) < 1 or args.steps < 1 or args.rounds < 1:
        parser.error("sizes, --steps and --rounds must be >= 1")
    torch.set_num_threads(1)
    load_before = list(os.getloadavg())
    runs: dict[int, list[tuple[float, float]]] = {n: [] for n in sizes}
    for _ in range(args.rounds):
        for n in sizes:
            runs[n].append(time_size(n, args.steps))
    result = {
        "sizes": {
            str(n): {
                "forward_ms_per_network": statistics.median(f for f, _ in runs[n]),
                "step_ms_per_network": statistics.median(s for _, s in runs[n]),
                "total_ms_per_network": statistics.median(f + s for f, s in runs[n]),
            }
            for n in sizes
        },
        "steps": args.steps,
        "rounds": args.rounds,
        "load_before": load_before,
        "load_after": list(os.getloadavg()),
    }
    for n, figures in result["sizes"].items():
        print(
            f"n = {n:>2}: forward {figures['forward_ms_per_network']:.4f} ms, step "
            f"{figures['step_ms_per_network']:.4f} ms, together "
            f"{figures['total_ms_per_network']:.4f} ms a network"
        )
    write_json(args.json, result)
    return result


if __name__ == "__main__":
    main()
