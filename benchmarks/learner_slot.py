"""Learner overhead: smca's learners against plain loops doing the same work.

MADQRL: slots per second of ``MADQRLLearner`` (one ``act`` + ``observe`` with one
minibatch update of 32 on a pre-filled replay) against a plain torch loop written here:
same CNN, batch, optimiser, gradient clipping and target sync, no state window, and the
same way of computing the update (the config's ``network_compute``: by default
:class:`~smca.learning.matmul_q.MatmulQNetwork`, called directly), so that the ratio is
the learner's overhead. A second row sets the learner against the plain loop with the nn
modules and autograd, the straightforward computation, for the speed-up. Tabular:
steps per second of ``TabularQLearner`` (``act`` + ``observe``) against a plain numpy
loop with the same quantisation, epsilon-greedy choice and Q update. The two sides of
each pair run back to back, in alternating order, for several rounds in one process; the
reported ratio is the median over rounds of learner rate / plain rate (targets: MADQRL
>= 0.9, tabular >= 0.8).

    python -m benchmarks.learner_slot [--rounds 21] [--slots 60] [--steps 5000] [--json FILE]
"""

from __future__ import annotations

import argparse
import statistics
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from time import perf_counter

if __package__ in (None, ""):  # run as a script: make the repository importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np
import torch
import torch.nn.functional as F
from rich.console import Console
from rich.table import Table

from benchmarks.output import json_target, write_json
from smca.learning import (
    EpsilonSchedule,
    MADQRLConfig,
    MADQRLLearner,
    StateQuantiser,
    TabularQConfig,
    TabularQLearner,
)
from smca.learning.madqrl import q_network
from smca.learning.matmul_q import MatmulQNetwork

N_ACTIONS = 9  # stay + 8 moves
MADQRL_TARGET = 0.9
TABULAR_TARGET = 0.8


def radio_observations(n: int, seed: int) -> np.ndarray:
    """``n`` plausible [RSSI dBm, SINR dB] slot observations."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-100, -40, n), rng.uniform(-10, 30, n)])


# --- MADQRL ------------------------------------------------------------------------------


def madqrl_learner_loop(config: MADQRLConfig, observations: np.ndarray) -> Callable[[int], float]:
    """A learner with a full replay; the returned function times ``slots`` slots."""
    learner = MADQRLLearner(config)
    images = np.random.default_rng(config.seed).random((2, *learner.replay.state_shape))
    for i in range(config.replay_capacity):  # pre-fill without updates
        learner.replay.add(images[0], i % N_ACTIONS, 1.0, images[1], False)
    learner.epsilon = 0.0  # always the forward pass: the dearer branch of act
    rows, rewards = list(observations), observations[:, 1].tolist()
    cursor = [0]

    def run(slots: int) -> float:
        start = perf_counter()
        for _ in range(slots):
            i = cursor[0] = (cursor[0] + 1) % (len(rows) - 1)
            action = learner.act(rows[i])
            learner.observe(rows[i], action, rewards[i + 1], rows[i + 1])
        return slots / (perf_counter() - start)

    return run


def madqrl_plain_loop(
    config: MADQRLConfig, observations: np.ndarray, compute: str | None = None
) -> Callable[[int], float]:
    """The same slot as a plain torch loop over ready-made state images.

    ``compute`` (default: the config's ``network_compute``) picks how the update
    evaluates the CNN: "modules", the nn layers and autograd; "matmul",
    :class:`MatmulQNetwork` called directly, one pass over s and s' (the target is
    synced every slot) and the hand-written gradient in a flat buffer.
    """
    torch.manual_seed(config.seed)
    online, target = q_network(config), q_network(config)
    params, target_params = list(online.parameters()), list(target.parameters())
    opt = torch.optim.SGD(
        params,
        lr=config.effective_learning_rate,
        momentum=config.momentum,
        weight_decay=config.weight_decay,
        fused=config.fused_optimizer,
    )
    side, cap, batch = config.grid_side, config.replay_capacity, config.batch_size
    images = list(torch.rand(len(observations), 1, 1, side, side))
    rewards = observations[:, 1].tolist()
    states, next_states = torch.rand(cap, 1, side, side), torch.rand(cap, 1, side, side)
    actions = torch.randint(0, N_ACTIONS, (cap,))
    replay_rewards, dones = torch.ones(cap), torch.zeros(cap)
    rng = np.random.default_rng(config.seed)
    cursor = [0, 0]

    def autograd_update(s, a, r, s2, d) -> float:
        with torch.no_grad():
            y = r + config.gamma * (1.0 - d) * target(s2).max(dim=1).values
        q = online(s).gather(1, a.unsqueeze(1)).squeeze(1)
        loss = F.mse_loss(q, y)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(params, config.grad_clip_norm)
        opt.step()
        return loss.item()

    if (compute or config.network_compute) == "modules":
        update = autograd_update
    else:
        update = _plain_matmul_update(config, online, opt)

    def run(slots: int) -> float:
        start = perf_counter()
        for _ in range(slots):
            i = cursor[0] = (cursor[0] + 1) % (len(images) - 1)
            with torch.no_grad():
                action = int(online(images[i]).argmax())
            j = cursor[1] = (cursor[1] + 1) % cap
            states[j], actions[j], replay_rewards[j] = images[i][0], action, rewards[i + 1]
            next_states[j], dones[j] = images[i + 1][0], 0.0
            with torch.no_grad():
                for t, p in zip(target_params, params, strict=True):
                    t.copy_(p)
            index = torch.from_numpy(rng.integers(0, cap, size=batch))
            update(
                states[index],
                actions[index],
                replay_rewards[index],
                next_states[index],
                dones[index],
            )
        return slots / (perf_counter() - start)

    return run


def _plain_matmul_update(
    config: MADQRLConfig, online: torch.nn.Sequential, opt: torch.optim.Optimizer
) -> Callable[..., float]:
    """The update of :func:`madqrl_plain_loop` through :class:`MatmulQNetwork`: the
    gradient lands in views of one flat buffer, clipped with one norm."""
    matmul, params = MatmulQNetwork(online, config.grid_side), list(online.parameters())
    batch = config.batch_size
    sizes = [p.numel() for p in params]
    flat_grad = torch.zeros(sum(sizes))
    grads = [g.view_as(p) for g, p in zip(torch.split(flat_grad, sizes), params, strict=True)]
    for p, g in zip(params, grads, strict=True):
        p.grad = g

    @torch.no_grad()
    def update(s, a, r, s2, d) -> float:
        q_both, acts = matmul.forward(torch.cat((s, s2)))  # target == online: synced
        y = r + config.gamma * (1.0 - d) * q_both[batch:].amax(dim=1)
        q = q_both[:batch].gather(1, a.unsqueeze(1)).squeeze(1)
        grad_q = torch.zeros(batch, q_both.shape[1]).scatter_(
            1, a.unsqueeze(1), ((q - y) * (2.0 / batch)).unsqueeze(1)
        )
        matmul.backward(acts.head(batch), grad_q, grads)
        norm = float(flat_grad.norm())
        if norm + 1e-6 > config.grad_clip_norm:
            flat_grad.mul_(config.grad_clip_norm / (norm + 1e-6))
        opt.step()
        return F.mse_loss(q, y).item()

    return update


# --- tabular -----------------------------------------------------------------------------


def tabular_config() -> TabularQConfig:
    quantiser = StateQuantiser(low=[-100.0, -10.0], high=[-40.0, 30.0], bins=[31, 21])
    return TabularQConfig(n_actions=N_ACTIONS, quantiser=quantiser)


def tabular_learner_loop(
    config: TabularQConfig, observations: np.ndarray
) -> Callable[[int], float]:
    learner = TabularQLearner(config)
    rows, rewards = list(observations), observations[:, 1].tolist()
    cursor = [0]

    def run(steps: int) -> float:
        start = perf_counter()
        for _ in range(steps):
            i = cursor[0] = (cursor[0] + 1) % (len(rows) - 1)
            action = learner.act(rows[i])
            learner.observe(rows[i], action, rewards[i + 1], rows[i + 1])
        return steps / (perf_counter() - start)

    return run


def tabular_plain_loop(config: TabularQConfig, observations: np.ndarray) -> Callable[[int], float]:
    """Plain numpy Q-learning: the same per-step work, inlined, carrying s' to the next
    step instead of quantising it twice."""
    qz = config.quantiser
    low, high, bins = qz.low, qz.high, qz.bins
    per_unit = [n / (hi - lo) for lo, hi, n in zip(low, high, bins, strict=True)]
    strides = [bins[1], 1]
    q = np.zeros((qz.n_states, config.n_actions), np.float32)
    rng = np.random.default_rng(config.seed)
    schedule: EpsilonSchedule = config.epsilon
    alpha, gamma, n_actions = config.alpha, config.gamma, config.n_actions
    rows, rewards = list(observations), observations[:, 1].tolist()
    cursor, step = [0], [0]

    def quantise(o: np.ndarray) -> int:
        flat = 0
        for x, lo, hi, pu, n, st in zip(
            o.tolist(), low, high, per_unit, bins, strides, strict=True
        ):
            flat += (0 if x <= lo else n - 1 if x >= hi else min(int((x - lo) * pu), n - 1)) * st
        return flat

    def run(steps: int) -> float:
        start = perf_counter()
        s = quantise(rows[(cursor[0] + 1) % (len(rows) - 1)])
        for _ in range(steps):
            i = cursor[0] = (cursor[0] + 1) % (len(rows) - 1)
            epsilon = schedule.start + (schedule.end - schedule.start) * min(
                1.0, step[0] / schedule.decay_steps
            )
            step[0] += 1
            if rng.random() < epsilon:
                a = int(rng.integers(n_actions))
            else:
                row = q[s].tolist()
                top = max(row)
                if row.count(top) == 1:
                    a = row.index(top)
                else:
                    ties = [k for k, v in enumerate(row) if v == top]
                    a = ties[int(rng.integers(len(ties)))]
            s2 = quantise(rows[i + 1])
            q[s, a] += alpha * (rewards[i + 1] + gamma * max(q[s2].tolist()) - float(q[s, a]))
            s = s2
        return steps / (perf_counter() - start)

    return run


# --- driver ------------------------------------------------------------------------------


def compare(
    learner: Callable[[int], float], plain: Callable[[int], float], n: int, rounds: int
) -> dict[str, float | list[float]]:
    """Interleaved rounds of both, ``n`` slots or steps each; rates are per second.

    ``ratio`` is the median over rounds of learner rate / plain rate (each round's pair
    ran back to back, so shared load on the machine mostly cancels); ``ratio_best`` is
    the best learner rate over the best plain rate, the least noisy estimate on a busy
    machine.
    """
    learner(max(n // 4, 1))  # warm up both
    plain(max(n // 4, 1))
    ratios, learner_rates, plain_rates = [], [], []
    for r in range(rounds):
        if r % 2:
            p, lr = plain(n), learner(n)
        else:
            lr, p = learner(n), plain(n)
        learner_rates.append(lr)
        plain_rates.append(p)
        ratios.append(lr / p)
    return {
        "learner_per_s": statistics.median(learner_rates),
        "plain_per_s": statistics.median(plain_rates),
        "ratio": statistics.median(ratios),
        "ratio_best": max(learner_rates) / max(plain_rates),
        "ratios": ratios,
    }


def main(argv: Sequence[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=21, help="interleaved rounds per pair")
    parser.add_argument("--slots", type=int, default=60, help="MADQRL slots per round")
    parser.add_argument("--steps", type=int, default=5000, help="tabular steps per round")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path, help="also write the results to this file")
    args = parser.parse_args(argv)
    args.json = json_target(parser, args.json)

    torch.set_num_threads(1)
    observations = radio_observations(4096, args.seed)
    madqrl = MADQRLConfig(n_actions=N_ACTIONS, seed=args.seed)
    tabular = tabular_config()
    results = {
        "madqrl": compare(
            madqrl_learner_loop(madqrl, observations),
            madqrl_plain_loop(madqrl, observations),
            args.slots,
            args.rounds,
        )
        | {"target": MADQRL_TARGET, "unit": "slots/s"},
        "madqrl_vs_autograd": compare(
            madqrl_learner_loop(madqrl, observations),
            madqrl_plain_loop(madqrl, observations, compute="modules"),
            args.slots,
            args.rounds,
        )
        | {"target": None, "unit": "slots/s"},
        "tabular": compare(
            tabular_learner_loop(tabular, observations),
            tabular_plain_loop(tabular, observations),
            args.steps,
            args.rounds,
        )
        | {"target": TABULAR_TARGET, "unit": "steps/s"},
    }

    table = Table(title=f"Learner overhead, {args.rounds} interleaved rounds")
    for column in ("per second", "smca", "plain loop", "median ratio", "best/best", "target"):
        table.add_column(column, justify="left" if column == "per second" else "right")
    rows = (
        ("madqrl", "MADQRL slots"),
        ("madqrl_vs_autograd", "MADQRL vs autograd"),
        ("tabular", "tabular steps"),
    )
    for name, label in rows:
        res = results[name]
        table.add_row(
            label,
            f"{res['learner_per_s']:,.0f}",
            f"{res['plain_per_s']:,.0f}",
            f"{res['ratio']:.3f}",
            f"{res['ratio_best']:.3f}",
            "" if res["target"] is None else f">= {res['target']}",
        )
    Console().print(table)
    write_json(args.json, results)
    return results


if __name__ == "__main__":
    main()
