"""Many seeds as one batch: stacked learners against the same learners one by one.

Learners (the link's, both robots per seed): slots per CPU second of S = 30 seeds
stepped as :class:`~smca.learning.stacked.StackedMADQRL` /
:class:`~smca.learning.stacked.StackedTabularQ` against 30 separate learners of the same
configs stepped in a loop, on the same observations and rewards, for the link's paper
and tuned presets. ``link_madqrl_learner_speedup`` is the paper preset's ratio. The two
sides alternate for several rounds; the median ratio is reported.

The whole link (``link_madqrl_speedup``): seed-slots per CPU second of
:func:`~fungus_world.link.run_link_seeds` over S = 30 seeds of the MADQRL arm (paper
preset, E unbounded as Algorithm 1) against the same seeds' :class:`LinkScenario` run one
after the other, one iteration of T slots each, built outside the timer, the sides
alternating. Two regimes: ``late`` (epsilon at its floor, as after the first 10 of the
paper run's 100 iterations: every slot a greedy forward and C = 4 SGD steps) is the
headline; ``fresh`` is the paper preset's first iteration (epsilon 0.9, few forwards).

The paper experiment (``link_paper_estimate``): CPU seconds of one iteration (T = 100,
late regime) of every arm batched at S = 30, times the default run's 100 iterations:
total CPU seconds, and the wall on 2 cores with the seeds split in batches of 15 (the
largest job against half the total). An estimate: E grows over a real run (its doubling
copies are not in one iteration) and the first 10 iterations explore (cheaper).

Network backends (``--backends``): CPU seconds of one SGD step of S networks (forward
of mu on the online and mu' on the target weights, eq. 9's squared loss, backward,
plain SGD step) at S = 1, 5, 10, 30, for a batch of 1 (the paper) and of 32 (the tuned
preset), as: ``loop`` (S single matmul evaluators), ``numpy`` (the stacked numpy
network), ``per_network`` and ``bmm`` (the stacked torch network with each network's
own products or one batched product), ``grouped_conv`` (convolutions with groups = S
and batched linear layers, autograd) and ``vmap`` (``torch.func.vmap`` of
``torch.func.grad`` over ``functional_call``).

Classic worlds (``classic_worlds_speedup``): W = 10 fresh worlds of 50x50 with 100
robots of the standard ``reactive`` mind under the default rules, run until every robot
is dead, as one :func:`~fungus_world.classic.run_worlds` call against W ``run_minds``
calls one after the other; each side's clock holds the runs as ``benchmarks.vs_mesa``
clocks a whole run (compiling the batch plan, every cycle, telling the minds, the final
metrics), the worlds and minds built before it (``speedup_cpu_with_building_*`` adds
building them, which batching does not share). Each side of each round runs in a fresh
process, three sweeps of W worlds of other seeds (``--worlds-sweeps``: a sweep is about
0.1 CPU second batched, too short to time on a shared machine), and the sides take
turns; the ratio is the loop's CPU seconds over the batch's for the same worlds, median
over rounds.

Seed batch sizes (``sizes``): CPU milliseconds per world-run (one robot's life in its
world) of the ladder map's runs of all six minds in two of its conditions, on 30 seeds of
its development root with two training lives a run, in seed batches of K = 1, 5, 10, 20,
30 (``--sizes``), each K in a fresh process; the results must be the same at every K.
What the ``--seed-batch`` default of ``smca experiment ladder`` and ``ladder-map`` is
chosen from.

The link's seed batch sizes (``link-sizes``): CPU seconds per seed-slot of the link's
MADQRL and tabular arms (paper preset, ``late`` and ``fresh`` regimes) batched at K = 1,
5, 10, 15, 20, 30 seeds, the sizes taking turns in each round: what ``--seed-batch K``
saves per seed in ``smca experiment paper`` and ``confirm``.

The ladder map (``--ladder-map``): ``smca experiment ladder-map --seeds 30 --seed-batch
K --workers 2`` (K: ``--seed-batch``, default the sweeps' own) into a scratch folder, its
wall-clock seconds, the CPU seconds of it and its workers, and the sum of its runs'
seconds (the machine's load beside them).

``--json FILE`` writes the parts measured into FILE and keeps the parts already there
that were not measured this time (``--parts`` names them).

    python -m benchmarks.seed_batch [--parts learners link estimate backends worlds sizes
        link-sizes]
        [--seeds 30] [--slots 40] [--link-slots 40] [--rounds 3] [--worlds 10]
        [--sizes 1 5 10 20 30] [--ladder-map] [--seed-batch K] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import warnings
from collections.abc import Callable
from pathlib import Path
from time import perf_counter, process_time

if __package__ in (None, ""):  # run as a script: make the repository importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from benchmarks.output import earlier_figures, json_target, write_json

TARGET_SPEEDUP = 5.0
WORLDS_TARGET = 3.0
LADDER_MAP_TARGET_S = 600.0
PARTS = ("learners", "link", "estimate", "backends", "worlds", "sizes", "link-sizes")
DEFAULT_PARTS = PARTS[:-2]
"""What a plain run measures: the seed batch sizes take minutes of their own."""
BATCH_SIZES = (1, 5, 10, 15, 20, 30)
"""The seed batches K at which ``link-sizes`` measures the link's cost per seed-slot."""


def _observations(slots: int, seeds: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.stack(
        [np.column_stack([rng.uniform(-100, -40, seeds), rng.uniform(-10, 30, seeds)])]
        + [
            np.column_stack([rng.uniform(-100, -40, seeds), rng.uniform(-10, 30, seeds)])
            for _ in range(slots)
        ]
    )


def _link_configs(preset: str, kind: str, seeds: int):
    from fungus_world.link import LinkConfig
    from fungus_world.link.config import RING_E_LEARNING

    config = LinkConfig.preset(preset)
    if config.learning.madqrl.replay_capacity is None:
        # A stack keeps E as a ring: an unbounded E (the paper preset's) is bounded as it was
        # before it followed Algorithm 1, a ring of 2000, for the stacked and looped sides.
        config = LinkConfig.preset(preset, {"learning": RING_E_LEARNING})
    return {
        robot: [config.learner_config(robot, kind, 1000 + s) for s in range(seeds)]
        for robot in ("a", "b")
    }


def _stacked_run(stacks, obs: np.ndarray, start: int, slots: int) -> float:
    """CPU seconds of ``slots`` slots of the stacked learners (A and B) from ``start``."""
    begin = process_time()
    for k in range(start, start + slots):
        now, nxt = obs[k], obs[k + 1]
        for stack in stacks:
            actions = stack.act(now)
            stack.observe(now, actions, nxt[:, 1] - 0.1 * actions, nxt)
    return process_time() - begin


def _loop_run(learners, obs: np.ndarray, start: int, slots: int) -> float:
    """CPU seconds of the same slots with every seed's learners one by one."""
    begin = process_time()
    for k in range(start, start + slots):
        now, nxt = obs[k], obs[k + 1]
        for group in learners:
            for i, learner in enumerate(group):
                action = learner.act(now[i])
                learner.observe(now[i], action, float(nxt[i, 1] - 0.1 * action), nxt[i])
    return process_time() - begin


def learner_ratio(
    kind: str, preset: str, seeds: int, slots: int, rounds: int, warmup: int | None = None
) -> dict:
    """Stacked against looped learners of the link's ``kind`` (both robots)."""
    from smca.learning import make_learner

    if kind == "madqrl":
        from smca.learning.stacked import StackedMADQRL as Stack
    else:
        from smca.learning.stacked import StackedTabularQ as Stack
    configs = _link_configs(preset, kind, seeds)
    warm = warmup if warmup is not None else 40 if kind == "madqrl" else 200  # past 32
    obs = _observations(warm + rounds * slots + 1, seeds)
    stacks = [Stack(configs[robot]) for robot in ("a", "b")]
    loops = [[make_learner(c) for c in configs[robot]] for robot in ("a", "b")]
    _stacked_run(stacks, obs, 0, warm)
    _loop_run(loops, obs, 0, warm)
    ratios, stacked_rates, loop_rates = [], [], []
    for r in range(rounds):
        start = warm + r * slots
        order = (0, 1) if r % 2 == 0 else (1, 0)
        times = [0.0, 0.0]
        for side in order:
            run = _stacked_run if side == 0 else _loop_run
            times[side] = run(stacks if side == 0 else loops, obs, start, slots)
        stacked_rates.append(slots / times[0])
        loop_rates.append(slots / times[1])
        ratios.append(times[1] / times[0])
    return {
        "seeds": seeds,
        "slots_per_round": slots,
        "rounds": rounds,
        "stacked_slots_per_cpu_s": statistics.median(stacked_rates),
        "loop_slots_per_cpu_s": statistics.median(loop_rates),
        "speedup_median": statistics.median(ratios),
        "speedup_rounds": ratios,
    }


# --- the whole link ---------------------------------------------------------------------

LATE_EPSILON = {"start": 0.001, "end": 0.001, "decay_steps": 1}
"""The paper preset's epsilon floor from the first decision: the regime of 90% of its run."""


def _link_config(preset: str, slots: int, regime: str):
    from fungus_world.link import LinkConfig

    over: dict = {"slots": slots}
    if regime == "late":
        over["learning"] = {"transmitter_epsilon": LATE_EPSILON, "receiver_epsilon": LATE_EPSILON}
    return LinkConfig.preset(preset, over)


def _batch_iteration(config, arm: str, seeds: list[int], device: str = "cpu") -> float:
    """CPU seconds of one iteration of every seed batched (built outside the timer); on
    a GPU, wall seconds (the GPU's work is not this process's CPU time)."""
    from fungus_world.link import LinkSeeds

    batch = LinkSeeds(config, arm, seeds, device=device)
    clock = process_time if device == "cpu" else perf_counter
    begin = clock()
    batch.run_iteration()
    if device != "cpu":
        import torch

        torch.cuda.synchronize()
    return clock() - begin


def _loop_iteration(config, arm: str, seeds: list[int]) -> float:
    """CPU seconds of one iteration of every seed, one after the other."""
    from fungus_world.link import LinkScenario

    scenarios = [LinkScenario(config, arm, seed) for seed in seeds]
    begin = process_time()
    for scenario in scenarios:
        scenario.run_iteration()
    return process_time() - begin


def link_ratio(
    preset: str, seeds: int, slots: int, rounds: int, regime: str, device: str = "cpu"
) -> dict:
    """The MADQRL arm of S seeds batched against the per-seed loop, seed-slots / CPU s
    (``device`` "cuda": the batch's networks on the GPU, its wall seconds)."""
    config = _link_config(preset, slots, regime)
    ids = list(range(5000, 5000 + seeds))  # literal development seeds of this benchmark
    warm = _link_config(preset, 3, regime)
    _batch_iteration(warm, "madqrl", ids[:2], device)  # imports, warm-up
    _loop_iteration(warm, "madqrl", ids[:2])
    ratios, batch_rates, loop_rates = [], [], []
    work = seeds * slots
    for r in range(rounds):
        times = {}
        for side in ("batch", "loop") if r % 2 == 0 else ("loop", "batch"):
            if side == "batch":
                times[side] = _batch_iteration(config, "madqrl", ids, device)
            else:
                times[side] = _loop_iteration(config, "madqrl", ids)
        batch_rates.append(work / times["batch"])
        loop_rates.append(work / times["loop"])
        ratios.append(times["loop"] / times["batch"])
    return {
        "preset": preset,
        "regime": regime,
        "device": device,
        "seeds": seeds,
        "slots": slots,
        "rounds": rounds,
        "batch_seed_slots_per_cpu_s": statistics.median(batch_rates),
        "loop_seed_slots_per_cpu_s": statistics.median(loop_rates),
        "speedup_median": statistics.median(ratios),
        "speedup_rounds": ratios,
    }


def link_batch_sizes(
    sizes: tuple[int, ...], slots: int, rounds: int, arms: tuple[str, ...] = ("madqrl",)
) -> dict:
    """CPU seconds per seed-slot of one iteration of K seeds batched (paper preset), at
    each K of ``sizes``, in the ``late`` and ``fresh`` regimes; the sizes take turns in
    each round (reversed every other round) and the median over rounds is reported,
    with each K's cost relative to the largest K's."""
    ids = list(range(7000, 7000 + max(sizes)))  # literal development seeds of this part
    out: dict = {"sizes": list(sizes), "slots": slots, "rounds": rounds}
    for arm in arms:
        for regime in ("late", "fresh"):
            config = _link_config("paper", slots, regime)
            _batch_iteration(_link_config("paper", 3, regime), arm, ids[:2])  # warm-up
            samples: dict[int, list[float]] = {k: [] for k in sizes}
            for r in range(rounds):
                for k in sizes if r % 2 == 0 else tuple(reversed(sizes)):
                    samples[k].append(_batch_iteration(config, arm, ids[:k]) / (k * slots))
            per_slot = {k: statistics.median(v) for k, v in samples.items()}
            top = per_slot[max(sizes)]
            out[f"{arm}/{regime}"] = {
                "cpu_ms_per_seed_slot": {str(k): 1e3 * v for k, v in per_slot.items()},
                "over_largest": {str(k): v / top for k, v in per_slot.items()},
                "rounds_ms": {str(k): [1e3 * x for x in v] for k, v in samples.items()},
            }
            print(
                f"{arm} {regime}: ms per seed-slot",
                {k: round(1e3 * v, 3) for k, v in per_slot.items()},
                flush=True,
            )
    return out


def link_paper_estimate(seeds: int, batch: int = 15) -> dict:
    """The link's paper experiment at ``seeds`` seeds, from each arm's batched cost of one
    whole iteration (T = 100 slots, so that the oracle's per-iteration plan is counted
    per iteration) scaled to the run's 100 iterations."""
    from fungus_world.link import ARMS, LinkConfig

    slots = LinkConfig().slots
    config = _link_config("paper", slots, "late")
    ids = list(range(6000, 6000 + seeds))
    per_iteration = {arm: _batch_iteration(config, arm, ids) for arm in ARMS}
    total = {arm: cost * 100 for arm, cost in per_iteration.items()}  # 100 iterations
    largest = max(cost * batch / seeds for cost in total.values())
    five = [arm for arm in ARMS if arm != "oracle"]
    out = {
        "seeds": seeds,
        "measured_slots": slots,
        "cpu_s_per_seed_slot": {arm: c / (seeds * slots) for arm, c in per_iteration.items()},
        "run_cpu_s_by_arm": total,
        "seed_batch": batch,
    }
    for name, arms in (("six_arms", list(ARMS)), ("five_arms", five)):
        cpu = sum(total[arm] for arm in arms)
        out[name] = {"arms": arms, "cpu_s": cpu, "wall_s_2_cores": max(cpu / 2.0, largest)}
    return out


# --- network backends ------------------------------------------------------------------


def _backend_steps(config, seeds: int, batch: int) -> dict[str, Callable[[], None]]:
    """One SGD step of ``seeds`` networks for each backend, ready to time."""
    import torch
    import torch.nn.functional as F

    from smca.learning.madqrl import q_network
    from smca.learning.matmul_q import MatmulQNetwork
    from smca.learning.stacked.layout import StackedParameters, parameter_shapes
    from smca.learning.stacked.numpy_net import StackedNumpyNetwork
    from smca.learning.stacked.torch_net import StackedTorchNetwork

    side, n_actions, lr, gamma = config.grid_side, config.n_actions, 1e-3, 0.6
    shapes = parameter_shapes(config)
    nets = [q_network(config) for _ in range(seeds)]
    targets = [q_network(config).requires_grad_(False) for _ in range(seeds)]
    online = StackedParameters(shapes, (seeds,))
    target = StackedParameters(shapes, (seeds,))
    with torch.no_grad():
        for i in range(seeds):
            for v, p in zip(online.row(i), nets[i].parameters(), strict=True):
                v.copy_(p)
            for v, p in zip(target.row(i), targets[i].parameters(), strict=True):
                v.copy_(p)
    g = torch.Generator().manual_seed(0)
    states = torch.rand(seeds, batch, side * side, generator=g)
    next_states = torch.rand(seeds, batch, side * side, generator=g)
    actions = torch.randint(0, n_actions, (seeds, batch), generator=g)
    rewards = torch.rand(seeds, batch, generator=g)
    steps: dict[str, Callable[[], None]] = {}

    singles = [MatmulQNetwork(net, side) for net in nets]
    single_targets = [MatmulQNetwork(net, side) for net in targets]
    single_grads = [[torch.zeros_like(p) for p in net.parameters()] for net in nets]

    @torch.no_grad()
    def loop() -> None:
        for i in range(seeds):
            s = states[i].view(batch, 1, side, side)
            q, acts = singles[i].forward(s)
            nq = single_targets[i].q_values(next_states[i].view(batch, 1, side, side))
            y = rewards[i] + gamma * nq.amax(dim=1)
            taken = actions[i].unsqueeze(1)
            err = (q.gather(1, taken).squeeze(1) - y).mul_(2.0 / batch).unsqueeze(1)
            singles[i].backward(acts, torch.zeros_like(q).scatter_(1, taken, err), single_grads[i])
            torch._foreach_add_(list(nets[i].parameters()), single_grads[i], alpha=-lr)

    steps["loop"] = loop

    def torch_stacked(products: str) -> Callable[[], None]:
        net = StackedTorchNetwork(config, "cpu", products)
        grads = StackedParameters(shapes, (seeds,), aligned=False)

        @torch.no_grad()
        def step() -> None:
            q, acts = net.forward(online.views, states)
            nq = net.forward(target.views, next_states)[0].amax(dim=2)
            y = rewards + gamma * nq
            taken = actions.unsqueeze(2)
            err = (q.gather(2, taken).squeeze(2) - y).mul_(2.0 / batch).unsqueeze(2)
            net.backward(
                online.views, acts, torch.zeros_like(q).scatter_(2, taken, err), grads.views
            )
            online.flat[:, : grads.count].sub_(grads.flat[:, : grads.count], alpha=lr)

        return step

    steps["per_network"] = torch_stacked("per_network")
    steps["bmm"] = torch_stacked("batched")

    numpy_net = StackedNumpyNetwork(config)
    np_online, np_target = online.numpy(), target.numpy()
    np_states, np_next = states.numpy(), next_states.numpy()
    np_actions, np_rewards = actions.numpy(), rewards.numpy()
    rows, nets_index = np.arange(batch)[None, :], np.arange(seeds)[:, None]

    buffer = numpy_net.gradient_rows(shapes, seeds)

    def numpy_step() -> None:
        q, acts = numpy_net.forward(np_online, np_states)
        nq = numpy_net.forward(np_target, np_next)[0].max(axis=2)
        err = q[nets_index, rows, np_actions] - (np_rewards + np.float32(gamma) * nq)
        grad_q = np.zeros_like(q)
        grad_q[nets_index, rows, np_actions] = err * (2.0 / batch)
        grads = numpy_net.gradient(np_online, acts, grad_q, buffer.numpy())
        for p, gr in zip(np_online, grads, strict=True):
            p -= np.float32(lr) * gr

    steps["numpy"] = numpy_step

    # grouped convolutions (seeds as groups) and batched linear layers, autograd
    c1, c2 = config.conv1_channels, config.conv2_channels
    leaves = [v.detach().clone().requires_grad_(True) for v in online.views]
    target_views = target.views

    def grouped_forward(params, x):
        w1, b1, w2, b2, wf, bf, wo, bo = params
        image = x.view(seeds, batch, side, side).transpose(0, 1)  # (b, S, side, side)
        h = F.relu(
            F.conv2d(image, w1.reshape(seeds * c1, 1, *w1.shape[3:]), b1.reshape(-1), groups=seeds)
        )
        h = F.relu(
            F.conv2d(h, w2.reshape(seeds * c2, c1, *w2.shape[3:]), b2.reshape(-1), groups=seeds)
        )
        flat = h.view(batch, seeds, -1).transpose(0, 1)  # (S, b, C2 * P), channel-major
        h3 = F.relu(torch.baddbmm(bf.unsqueeze(1), flat, wf.transpose(1, 2)))
        return torch.baddbmm(bo.unsqueeze(1), h3, wo.transpose(1, 2))

    def grouped() -> None:
        with torch.no_grad():
            nq = grouped_forward(target_views, next_states).amax(dim=2)
            y = rewards + gamma * nq
        q = grouped_forward(leaves, states).gather(2, actions.unsqueeze(2)).squeeze(2)
        loss = F.mse_loss(q, y, reduction="none").mean(dim=1).sum()
        grads = torch.autograd.grad(loss, leaves)
        with torch.no_grad():
            torch._foreach_add_(leaves, list(grads), alpha=-lr)

    steps["grouped_conv"] = grouped

    template = q_network(config)
    names = [name for name, _ in template.named_parameters()]
    vm_params = {name: v.detach().clone() for name, v in zip(names, online.views, strict=True)}
    vm_target = dict(zip(names, target.views, strict=True))

    def td_loss(params, target_params, s, a, r, s2):
        q = torch.func.functional_call(template, params, (s.view(-1, 1, side, side),))
        nq = torch.func.functional_call(template, target_params, (s2.view(-1, 1, side, side),))
        y = r + gamma * nq.amax(dim=1).detach()
        return F.mse_loss(q.gather(1, a.unsqueeze(1)).squeeze(1), y)

    grad_fn = torch.func.vmap(torch.func.grad(td_loss))

    def vmapped() -> None:
        grads = grad_fn(vm_params, vm_target, states, actions, rewards, next_states)
        with torch.no_grad():
            for name in names:
                vm_params[name].sub_(grads[name], alpha=lr)

    steps["vmap"] = vmapped
    return steps


def backend_times(seed_counts: list[int], batches: list[int], repeats: int) -> dict:
    """Median CPU milliseconds of one SGD step of S networks, per backend."""
    from smca.learning import MADQRLConfig

    config = MADQRLConfig(n_actions=9)
    out: dict = {}
    for batch in batches:
        for seeds in seed_counts:
            steps = _backend_steps(config, seeds, batch)
            row = {}
            for name, step in steps.items():
                step()  # warm-up
                samples = []
                for _ in range(3):
                    begin = process_time()
                    for _ in range(repeats):
                        step()
                    samples.append((process_time() - begin) / repeats * 1e3)
                row[name] = statistics.median(samples)
            out[f"batch{batch}_S{seeds}"] = row
    return out


# --- classic worlds ----------------------------------------------------------------------


def worlds_round(
    side: str, size: int, robots: int, worlds: int, mind: str, seed: int, repeats: int = 1
) -> dict:
    """One side of a round, in this process: ``repeats`` sweeps of ``worlds`` fresh worlds
    (seeds ``seed * 100 + k * worlds + j`` in sweep ``k``) of the ``mind``, each as one
    batch (``"batched"``, what :func:`run_worlds` does) or one ``run_minds`` call after
    another (``"loop"``). ``cpu_s`` and ``wall_s`` clock the sweeps' runs as
    ``benchmarks.vs_mesa`` clocks a whole run (compiling the batch plan, every cycle,
    telling the minds, the metrics); ``*_building`` add building the worlds and the
    minds, which batching does not share. Several sweeps a round make it last long
    enough to time on a shared machine (one sweep of ten 50x50 worlds is about 0.1 CPU
    second batched). Robot-cycles are the sum of the robots' lives (the default rules
    revive no one). Worlds of other seeds run first, unclocked, both ways (two as one
    batch, one alone) whichever side this is, as a sweep's worker has run others before:
    imports and first compiles (numpy loads ``numpy.ma`` on a first ``np.unique``, say)
    are a process's, not a batch's. A sweep's minds and worlds are freed after its
    clocks, on both sides (freeing a thousand minds takes 7-10 ms)."""
    from fungus_world.classic import FungusWorld, WorldConfig, WorldsSimulation
    from fungus_world.classic.worlds import mind_seeds
    from fungus_world.hosting import run_minds
    from smca.minds import build_mind

    config = WorldConfig.scaled(size, robots)
    warm = [10**6 + 3 * seed + j for j in range(3)]  # imports and first compiles: a worker's
    warm_minds = [[build_mind(mind, seed=m) for m in mind_seeds(s, robots)] for s in warm]
    simulation = WorldsSimulation(
        [FungusWorld(config, seed=s) for s in warm[:2]], warm_minds[:2], record=False
    )
    simulation.run(None)
    simulation.end()
    run_minds(FungusWorld(config, seed=warm[2]), warm_minds[2])
    del simulation, warm_minds
    out = dict.fromkeys(("wall_s", "cpu_s", "wall_s_building", "cpu_s_building"), 0.0)
    lives = 0
    for k in range(repeats):
        seeds = [seed * 100 + k * worlds + j for j in range(worlds)]
        wall0, cpu0 = perf_counter(), process_time()
        stack = [FungusWorld(config, seed=s) for s in seeds]
        minds = [[build_mind(mind, seed=m) for m in mind_seeds(s, config.robots)] for s in seeds]
        wall1, cpu1 = perf_counter(), process_time()
        if side == "batched":  # as run_worlds: its simulation goes, the minds stay
            simulation = WorldsSimulation(stack, minds, record=False)
            metrics = simulation.run(None)
            simulation.end()
            del simulation
        else:
            metrics = [run_minds(world, own) for world, own in zip(stack, minds, strict=True)]
        wall2, cpu2 = perf_counter(), process_time()
        lives += sum(r.life_expectancy for m in metrics for r in m.robots)
        out["wall_s"] += wall2 - wall1
        out["cpu_s"] += cpu2 - cpu1
        out["wall_s_building"] += wall2 - wall0
        out["cpu_s_building"] += cpu2 - cpu0
        # Freed here, after both clocks, on both sides: else the batched side's next run
        # (its old simulation held them) and the loop's next building would free them.
        del stack, minds, metrics
    return {"robot_cycles": lives, **out}


def worlds_in_subprocess(side: str, *numbers: int | str, tree: Path | None = None) -> dict:
    """One side of a round of :func:`worlds_round` in a fresh process (``numbers``: its
    arguments after ``side``), run by the checkout ``tree`` (default: this one)."""
    command = [sys.executable, "-m", "benchmarks.seed_batch", "--one-worlds", side]
    command += [str(n) for n in numbers]
    env = None if tree is None else {**os.environ, "PYTHONPATH": "."}
    done = subprocess.run(command, cwd=tree, env=env, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        where = "" if tree is None else f"{tree}: "
        raise RuntimeError(f"{where}{side} round failed:\n{done.stderr.strip()}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def worlds_ratio(
    size: int, robots: int, worlds: int, mind: str, rounds: int, repeats: int = 1
) -> dict:
    """Batched worlds against the same worlds one at a time, rounds in fresh processes,
    ``repeats`` sweeps of ``worlds`` worlds a round."""
    sides: dict[str, list[dict]] = {"batched": [], "loop": []}
    for r in range(rounds):
        order = ("batched", "loop") if r % 2 == 0 else ("loop", "batched")
        for side in order:
            sides[side].append(worlds_in_subprocess(side, size, robots, worlds, mind, r, repeats))
    for b, lo in zip(sides["batched"], sides["loop"], strict=True):
        if b["robot_cycles"] != lo["robot_cycles"]:
            raise RuntimeError("the batched worlds lived other lives than the worlds alone")
    pairs = list(zip(sides["batched"], sides["loop"], strict=True))
    cpu = [lo["cpu_s"] / b["cpu_s"] for b, lo in pairs]
    wall = [lo["wall_s"] / b["wall_s"] for b, lo in pairs]
    building = [lo["cpu_s_building"] / b["cpu_s_building"] for b, lo in pairs]
    return {
        "size": size,
        "robots": robots,
        "worlds": worlds,
        "mind": mind,
        "rounds": rounds,
        "sweeps_per_round": repeats,
        "batched_robot_cycles_per_cpu_s": statistics.median(
            b["robot_cycles"] / b["cpu_s"] for b in sides["batched"]
        ),
        "loop_robot_cycles_per_cpu_s": statistics.median(
            lo["robot_cycles"] / lo["cpu_s"] for lo in sides["loop"]
        ),
        "speedup_cpu_median": statistics.median(cpu),
        "speedup_wall_median": statistics.median(wall),
        "speedup_cpu_rounds": cpu,
        "speedup_cpu_with_building_median": statistics.median(building),
        "speedup_cpu_with_building_rounds": building,
        "rounds_measured": sides,
    }


# --- seed batch sizes ---------------------------------------------------------------

SIZES_CONDITIONS = ("default", "patchy")
"""The ladder map's conditions the batch sizes are timed on: its default world and one
whose kinds grow in patches (the other respawn path)."""


def batch_size_round(size: int, seeds: int, train_episodes: int) -> dict:
    """One batch size, in this process: the ladder map's runs of every mind in
    :data:`SIZES_CONDITIONS` on ``seeds`` seeds of the map's development root, its
    lives cut to ``train_episodes`` training lives, run in seed batches of ``size`` as a
    sweep's worker runs them (1: ``run_one`` each). CPU seconds per world-run (a life
    of one robot in its world: ``train_episodes + 1`` per run of a mind that learns, 1
    otherwise) and a digest of the results, which must not depend on the size."""
    import hashlib

    from smca_experiments.executors import seed_batches
    from smca_experiments.ladder import BATCH_FUNCTION, run_one, run_seeds
    from smca_experiments.ladder_map import load_grid, map_specs
    from smca_experiments.specs import canonical_json

    from smca.minds import LADDER, build_mind, learns

    grid = load_grid()
    grid = grid.model_copy(
        update={"conditions": tuple(c for c in grid.conditions if c.name in SIZES_CONDITIONS)}
    )
    run_size = grid.full.model_copy(update={"seeds": seeds, "train_episodes": train_episodes})
    specs = map_specs(grid, run_size, LADDER, grid.root_seed)
    warm = map_specs(grid, grid.quick, LADDER, grid.root_seed + 1)  # imports, first compiles
    run_seeds(warm[:2])
    run_one(warm[0])
    if size == 1:
        tasks = [(spec,) for spec in specs]
    else:
        tasks = [task.specs for task in seed_batches(BATCH_FUNCTION, specs, size)]
    results: dict[str, object] = {}
    begin = process_time()
    for task in tasks:
        done = [run_one(task[0])] if size == 1 else run_seeds(task)
        results.update((spec.key, result) for spec, result in zip(task, done, strict=True))
    cpu = process_time() - begin
    learning = {name: learns(build_mind(name)) for name in LADDER}
    lives = sum(train_episodes + 1 if learning[s.config["mind"]] else 1 for s in specs)
    ordered = [results[spec.key] for spec in specs]
    return {
        "seed_batch": size,
        "runs": len(specs),
        "world_runs": lives,
        "cpu_s": cpu,
        "cpu_ms_per_world_run": cpu / lives * 1e3,
        "results_digest": hashlib.sha256(canonical_json(ordered).encode()).hexdigest(),
    }


def batch_sizes(sizes: list[int], seeds: int, train_episodes: int, rounds: int) -> dict:
    """:func:`batch_size_round` for each size, each in a fresh process, the sizes in
    turn ascending then descending over ``rounds`` rounds; the median per size."""
    measured: dict[int, list[dict]] = {size: [] for size in sizes}
    for r in range(rounds):
        for size in sizes if r % 2 == 0 else sizes[::-1]:
            command = [sys.executable, "-m", "benchmarks.seed_batch", "--one-size"]
            command += [str(size), str(seeds), str(train_episodes)]
            done = subprocess.run(command, capture_output=True, text=True, check=False)
            if done.returncode != 0:
                raise RuntimeError(f"seed batch {size} failed:\n{done.stderr.strip()[-2000:]}")
            measured[size].append(json.loads(done.stdout.strip().splitlines()[-1]))
    digests = {row["results_digest"] for rows in measured.values() for row in rows}
    if len(digests) != 1:
        raise RuntimeError("seed batches of different sizes gave different results")
    base = sizes[0]
    by_round = {  # each size against the first in the same round: the load drifts between
        str(size): [
            row["cpu_s"] / first["cpu_s"] for row, first in zip(rows, measured[base], strict=True)
        ]
        for size, rows in measured.items()
    }
    return {
        "conditions": list(SIZES_CONDITIONS),
        "seeds": seeds,
        "train_episodes": train_episodes,
        "rounds": rounds,
        "results_equal_across_sizes": True,
        "cpu_ms_per_world_run_median": {
            str(size): statistics.median(row["cpu_ms_per_world_run"] for row in rows)
            for size, rows in measured.items()
        },
        f"cpu_against_{base}_by_round": by_round,
        f"cpu_against_{base}_median": {k: statistics.median(v) for k, v in by_round.items()},
        "rounds_measured": {str(size): rows for size, rows in measured.items()},
    }


def ladder_map_wall(seeds: int, seed_batch: int | None, workers: int) -> dict:
    """Wall-clock seconds of the ladder map at ``seeds`` seeds (the grid's development
    root) into a scratch folder, and the CPU seconds of the command and its workers
    (``getrusage`` of this process's children, user and system)."""
    import resource

    def children_cpu() -> float:
        usage = resource.getrusage(resource.RUSAGE_CHILDREN)
        return usage.ru_utime + usage.ru_stime

    if seed_batch is None:
        from smca_experiments.specs import SEED_BATCH

        seed_batch = SEED_BATCH
    with tempfile.TemporaryDirectory(prefix="ladder_map_bench_") as scratch:
        out = Path(scratch) / "map"
        command = [sys.executable, "-m", "smca", "experiment", "ladder-map", "--seeds",
                   str(seeds), "--seed-batch", str(seed_batch), "--workers", str(workers),
                   "--out", str(out)]  # fmt: skip
        load_before, cpu, wall = os.getloadavg(), children_cpu(), perf_counter()
        done = subprocess.run(command, capture_output=True, text=True, check=False)
        wall, cpu = perf_counter() - wall, children_cpu() - cpu
        if done.returncode != 0:
            raise RuntimeError(f"the ladder map failed:\n{done.stderr.strip()[-2000:]}")
        summary = json.loads((out / "ladder_map.json").read_text())
        runs = len((out / "ladder_map_runs.jsonl").read_text().splitlines())
    return {
        "seeds": seeds,
        "seed_batch": seed_batch,
        "workers": workers,
        "runs": runs,
        "wall_s": wall,
        "cpu_s": cpu,
        "share_of_cores": cpu / wall / workers,
        "sum_of_run_seconds": summary["sum_of_run_seconds"],
        "target_wall_s": LADDER_MAP_TARGET_S,
        "load_before": load_before,
        "load_after": os.getloadavg(),
    }


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--parts", nargs="+", choices=PARTS, default=list(DEFAULT_PARTS), help="what to measure"
    )
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--slots", type=int, default=40, help="timed slots per round")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument(
        "--warmup", type=int, default=None, help="untimed slots first (default 40; tables 200)"
    )
    parser.add_argument("--link-slots", type=int, default=40, help="T of the link rounds")
    parser.add_argument("--no-backends", action="store_true", help="skip the backend table")
    parser.add_argument("--worlds", type=int, default=10, help="worlds batched (50x50, 100)")
    parser.add_argument("--worlds-mind", default="reactive", help="the worlds' standard mind")
    parser.add_argument(
        "--ladder-map", action="store_true", help="time the ladder map at --seeds seeds"
    )
    parser.add_argument(
        "--device",
        choices=("cpu", "cuda"),
        default="cpu",
        help="where the link part's batched networks run (cuda: its wall seconds)",
    )
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument(
        "--seed-batch", type=int, default=None, help="the ladder map's (default: its own)"
    )
    parser.add_argument(
        "--sizes", type=int, nargs="+", default=[1, 5, 10, 20, 30], help="seed batches timed"
    )
    parser.add_argument("--size-seeds", type=int, default=30, help="seeds of the sizes part")
    parser.add_argument("--size-train", type=int, default=2, help="training lives per run there")
    parser.add_argument(
        "--worlds-sweeps", type=int, default=3, help="sweeps of --worlds worlds a round"
    )
    parser.add_argument("--one-worlds", nargs=7, metavar="ARG", help=argparse.SUPPRESS)
    parser.add_argument("--one-size", nargs=3, type=int, metavar="ARG", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one_size:  # a child process: one seed batch size, as JSON on stdout
        print(json.dumps(batch_size_round(*args.one_size)))
        return {}
    if args.one_worlds:  # a child process: one side of one round, as JSON on stdout
        side, size, robots, worlds, mind, seed, sweeps = args.one_worlds
        numbers = int(size), int(robots), int(worlds), mind, int(seed), int(sweeps)
        print(json.dumps(worlds_round(side, *numbers)))
        return {}
    args.json = json_target(parser, args.json)
    if min(args.seeds, args.slots, args.rounds, args.worlds, args.worlds_sweeps) < 1:
        parser.error("--seeds, --slots, --rounds, --worlds and --worlds-sweeps must be at least 1")
    parts = set(args.parts) - ({"backends"} if args.no_backends else set())
    if args.device != "cpu":
        from smca.learning.stacked.device import resolve_device

        try:
            resolve_device(args.device)
        except ValueError as error:
            parser.error(f"--device {args.device}: {str(error).split(': ', 1)[-1]}")
    result = earlier_figures(parser, args.json)  # keep the parts not measured now
    if parts & {"learners", "link", "estimate", "backends", "link-sizes"}:
        result.update(_learners(args, parts))
    if "worlds" in parts:
        load = os.getloadavg()
        worlds = worlds_ratio(
            50, 100, args.worlds, args.worlds_mind, args.rounds, args.worlds_sweeps
        )
        worlds["load_before"], worlds["load_after"] = load, os.getloadavg()
        result["classic_worlds"] = worlds
        result["classic_worlds_speedup"] = worlds["speedup_cpu_median"]
        result["classic_worlds_target"] = WORLDS_TARGET
        print(f"classic worlds: {worlds['speedup_cpu_median']:.2f}x (CPU)", flush=True)
    if "sizes" in parts:
        load = os.getloadavg()
        sizes = batch_sizes(args.sizes, args.size_seeds, args.size_train, args.rounds)
        sizes["load_before"], sizes["load_after"] = load, os.getloadavg()
        result["seed_batch_sizes"] = sizes
        print("CPU ms per world-run by seed batch:", sizes["cpu_ms_per_world_run_median"])
    if args.ladder_map:
        result["ladder_map"] = ladder_map_wall(args.seeds, args.seed_batch, 2)
        print(f"ladder map: {result['ladder_map']['wall_s']:.0f} s wall", flush=True)
    write_json(args.json, result, indent=1)
    return result


def _learners(args: argparse.Namespace, parts: set[str]) -> dict:
    """The learner and backend parts."""
    import torch

    torch.set_num_threads(1)
    warnings.simplefilter("ignore", RuntimeWarning)  # a seed's learner may diverge
    result: dict = {
        "load_before": os.getloadavg(),
        "torch": torch.__version__,
        "numpy": np.__version__,
        "cpu_threads": torch.get_num_threads(),
    }
    if "learners" in parts:
        result["learners"] = {}
        for kind in ("madqrl", "qlearning-compact", "qlearning"):
            for preset in ("paper", "tuned"):
                slots = args.slots if kind == "madqrl" else 10 * args.slots
                key = f"{kind}/{preset}"
                result["learners"][key] = learner_ratio(
                    kind, preset, args.seeds, slots, args.rounds, args.warmup
                )
                print(f"{key}: {result['learners'][key]['speedup_median']:.2f}x", flush=True)
        paper = result["learners"]["madqrl/paper"]["speedup_median"]
        result["link_madqrl_learner_speedup"] = paper
    if "link" in parts:
        result["link"] = {}
        for regime in ("late", "fresh"):
            row = link_ratio("paper", args.seeds, args.link_slots, args.rounds, regime, args.device)
            result["link"][regime] = row
            print(f"link madqrl/paper {regime}: {row['speedup_median']:.2f}x", flush=True)
        result["link_madqrl_speedup"] = result["link"]["late"]["speedup_median"]
        result["link_madqrl_target"] = TARGET_SPEEDUP
    if "estimate" in parts:
        estimate = link_paper_estimate(args.seeds)
        result["link_paper_estimate"] = estimate
        walls = {k: round(estimate[k]["wall_s_2_cores"]) for k in ("six_arms", "five_arms")}
        print("link paper experiment, estimated wall s on 2 cores:", walls, flush=True)
    if "link-sizes" in parts:
        sizes = link_batch_sizes(BATCH_SIZES, args.link_slots, args.rounds, ("madqrl", "qlearning"))
        sizes["load_before"], sizes["load_after"] = result["load_before"], os.getloadavg()
        result["link_batch_sizes"] = sizes
    if "backends" in parts:
        result["backends_ms_per_step"] = backend_times([1, 5, 10, 30], [1, 32], repeats=5)
        for key, row in result["backends_ms_per_step"].items():
            print(key, {name: round(ms, 2) for name, ms in row.items()}, flush=True)
    result["load_after"] = os.getloadavg()
    return result


if __name__ == "__main__":
    main()
