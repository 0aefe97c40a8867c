"""MADQRL training slots per second against Stable-Baselines3 DQN, same network and task.

Both learn B's moves on ``RadioLinkEnv`` (control="receiver"), one env step and one
minibatch update of 32 per slot (SB3: train_freq 1, gradient_steps 1), with the same
CNN (conv 20@3x3, conv 40@2x2, FC 180, linear Q), the same optimiser (SGD, lr 0.01,
momentum 0.9, weight decay 5e-7), Huber loss, gradient clipping at norm 10, a target
network synced every slot and a replay of 2000. SB3 reads the env's 35-value MADQRL-order
window (zero-padded to 6x6 by its features extractor); MADQRL reads the last slot's two
values and builds the same window itself. MADQRL runs twice: as configured by default
(updates as plain matrix products with the gradient written out,
``network_compute="matmul"``) and with ``network_compute="modules"`` (nn modules and
autograd, as SB3 computes). Each learner runs in a fresh process (torch on one thread),
taking turns, and the median of the rounds is reported. Each side's clock starts once it
is built, optimiser included: SB3's DQN builds its optimiser in its constructor, and
MADQRL's is built on first use (a torch optimiser's construction imports
``torch._dynamo``, over a second on this machine), so the benchmark builds it first.

    python -m benchmarks.vs_sb3 [--slots 1500] [--rounds 3]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
from collections.abc import Sequence
from time import perf_counter

from benchmarks.output import json_target, write_json

W = 11
LR = 0.01
SYNC = 1


SB3_TARGET = 3.0
"""MADQRL's training slots/s over SB3 DQN's on the same network, the figure to reach."""


def _madqrl(slots: int, seed: int, compute: str = "matmul") -> float:
    import torch

    torch.set_num_threads(1)
    from fungus_world.envs.radio_link import RadioLinkEnv
    from smca.learning import MADQRLConfig, MADQRLLearner

    env = RadioLinkEnv(control="receiver", window=0)
    learner = MADQRLLearner(
        MADQRLConfig(
            n_actions=int(env.action_space.n),
            obs_offset=[0.0, 0.0],
            obs_scale=[1.0, 1.0],
            window=W,
            learning_rate=LR,
            loss="huber",
            target_sync_interval=SYNC,
            replay_capacity=2000,
            batch_size=32,
            network_compute=compute,
            seed=seed,
        )
    )
    _ = learner.optimizer  # built before the clock, as SB3's DQN builds its own in __init__
    obs, _ = env.reset(seed=seed)
    start = perf_counter()
    for _ in range(slots):
        action = learner.act(obs)
        nxt, reward, terminated, truncated, _ = env.step(action)
        learner.observe(obs, action, float(reward), nxt, terminated)
        if terminated or truncated:
            nxt, _ = env.reset()
            learner.begin_episode()
        obs = nxt
    return slots / (perf_counter() - start)


def _sb3(slots: int, seed: int) -> float:
    import torch
    from stable_baselines3 import DQN
    from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
    from torch import nn

    torch.set_num_threads(1)
    from fungus_world.envs.radio_link import RadioLinkEnv

    class SixBySix(BaseFeaturesExtractor):
        """MADQRL's two conv layers over the window zero-padded to 6x6."""

        def __init__(self, observation_space) -> None:
            super().__init__(observation_space, features_dim=40 * 3 * 3)
            self.pad = 36 - observation_space.shape[0]
            self.net = nn.Sequential(
                nn.Conv2d(1, 20, 3), nn.ReLU(), nn.Conv2d(20, 40, 2), nn.ReLU(), nn.Flatten()
            )

        def forward(self, obs):
            padded = nn.functional.pad(obs, (0, self.pad))
            return self.net(padded.view(-1, 1, 6, 6))

    env = RadioLinkEnv(control="receiver", window=W)
    model = DQN(
        "MlpPolicy",
        env,
        learning_rate=LR,
        buffer_size=2000,
        learning_starts=32,
        batch_size=32,
        gamma=0.6,
        train_freq=1,
        gradient_steps=1,
        target_update_interval=SYNC,
        exploration_fraction=0.2,
        max_grad_norm=10.0,
        policy_kwargs={
            "features_extractor_class": SixBySix,
            "net_arch": [180],
            "optimizer_class": torch.optim.SGD,
            "optimizer_kwargs": {"momentum": 0.9, "weight_decay": 5e-7},
        },
        seed=seed,
        device="cpu",
        verbose=0,
    )
    start = perf_counter()
    model.learn(total_timesteps=slots)
    return slots / (perf_counter() - start)


def _madqrl_modules(slots: int, seed: int) -> float:
    return _madqrl(slots, seed, compute="modules")


RUNNERS = {"madqrl": _madqrl, "madqrl_modules": _madqrl_modules, "sb3": _sb3}
LABELS = {
    "madqrl": "MADQRLLearner",
    "madqrl_modules": "MADQRLLearner (modules)",
    "sb3": "SB3 DQN",
}


def _fresh(name: str, slots: int, seed: int) -> float:
    code = f"import sys, benchmarks.vs_sb3 as b; print(b.RUNNERS[{name!r}]({slots}, {seed}))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(done.stdout.strip().splitlines()[-1])


def main(argv: Sequence[str] | None = None) -> dict[str, float]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--slots", type=int, default=1500)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", metavar="FILE")
    args = parser.parse_args(argv)
    args.json = json_target(parser, args.json)
    try:
        import stable_baselines3  # noqa: F401
    except ImportError:
        raise SystemExit(
            "this benchmark needs Stable-Baselines3: pip install smca[bench]"
        ) from None
    rates: dict[str, list[float]] = {name: [] for name in RUNNERS}
    for round_ in range(args.rounds):
        order = list(RUNNERS) if round_ % 2 == 0 else list(reversed(RUNNERS))
        for name in order:
            rates[name].append(_fresh(name, args.slots, args.seed + round_))
    median = {name: statistics.median(values) for name, values in rates.items()}
    ours, theirs = median["madqrl"], median["sb3"]
    result = {
        "madqrl_slots_per_s": ours,
        "madqrl_modules_slots_per_s": median["madqrl_modules"],
        "sb3_dqn_slots_per_s": theirs,
        "madqrl_over_sb3": ours / theirs,
        "madqrl_modules_over_sb3": median["madqrl_modules"] / theirs,
    }
    from rich.console import Console
    from rich.table import Table

    table = Table(
        title=f"training slots/s on RadioLinkEnv ({args.slots} slots, median of "
        f"{args.rounds} fresh processes each)"
    )
    table.add_column("learner")
    table.add_column("slots/s", justify="right")
    table.add_column("rounds", justify="right")
    for name, label in LABELS.items():
        table.add_row(label, f"{median[name]:,.0f}", ", ".join(f"{r:,.0f}" for r in rates[name]))
    console = Console()
    console.print(table)
    console.print(
        f"MADQRL / SB3 = {result['madqrl_over_sb3']:.2f} (target >= {SB3_TARGET:g}); with the nn "
        f"modules and autograd: {result['madqrl_modules_over_sb3']:.2f}"
    )
    write_json(args.json, result)
    return result


if __name__ == "__main__":
    main()
