"""A user's agent without a twin against the standard batch mind, cycle by cycle in one
process: the ratio of their speeds with the machine's noise shared.

``vs_mesa`` times each implementation in a fresh process, one after the other; on a busy
machine two rounds a minute apart differ by a third, as much as the change to measure.
Here the two minds of :mod:`benchmarks.vs_mesa` (the standard ``reactive`` mind, and the
same mind with :class:`~benchmarks.vs_mesa.Abstain` first in its reactive layer) run on
twin worlds of one seed side by side, their cycles alternating (which goes first
alternates too), each cycle timed on its own: whatever slows the machine slows both
within milliseconds. The figure is the steady one of ``vs_mesa`` (robots start with 100
energy; 30 cycles timed after 10; a small world runs several worlds a round).

    python -m benchmarks.user_agent [--rounds 5] [--seed 0] [--json FILE]

Each round: batch mind's and user-agent mind's time per robot-cycle and their ratio
(batch time over user-agent time: the user agent's speed as a fraction of the batch
mind's). The median and range over rounds are printed per case.
"""

from __future__ import annotations

import argparse
import statistics
from collections.abc import Sequence
from pathlib import Path
from time import perf_counter

from benchmarks.output import json_target, write_json
from benchmarks.vs_mesa import CASES, ENERGY, benchmark_config, smca_minds, worlds_per_round

PAIR = ("smca batch", "smca batch + user agent")


def paired_round(
    size: int,
    robots: int,
    seed: int,
    warmup: int = 10,
    cycles: int = 30,
    worlds: int | None = None,
) -> tuple[float, float]:
    """Seconds per living robot-cycle of the batch mind and the user-agent mind, their
    cycles alternating, over ``worlds`` worlds (default :func:`worlds_per_round`; seeds
    ``seed * 100 + j``). The user's agent abstains, so both worlds must end alike."""
    from fungus_world.classic import FungusWorld
    from fungus_world.hosting import Simulation

    spent = dict.fromkeys(PAIR, 0.0)
    lived = dict.fromkeys(PAIR, 0)
    for j in range(worlds_per_round(robots) if worlds is None else worlds):
        world_seed = seed * 100 + j
        simulations = {
            name: Simulation(
                FungusWorld(benchmark_config(size, robots, warmup + cycles), seed=world_seed),
                smca_minds(name, robots, world_seed),
                batch=True,
                record=False,
            )
            for name in PAIR
        }
        for cycle in range(warmup + cycles):
            for name in PAIR if cycle % 2 else PAIR[::-1]:
                simulation = simulations[name]
                living = int(simulation.world.alive.sum())
                start = perf_counter()
                simulation.step()
                if cycle >= warmup:
                    spent[name] += perf_counter() - start
                    lived[name] += living
        batch, user = (simulations[name].world for name in PAIR)
        alike = (batch.positions == user.positions).all()
        if not alike or batch.metrics.summary() != user.metrics.summary():
            raise RuntimeError(f"world {world_seed}: the two minds moved differently")
    batch, user = (spent[name] / lived[name] for name in PAIR)
    return batch, user


def main(argv: Sequence[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--warmup", type=int, default=10, help="cycles run before the clock")
    parser.add_argument("--cycles", type=int, default=30, help="cycles timed per world")
    parser.add_argument("--json", type=Path, help="write every round here")
    args = parser.parse_args(argv)
    args.json = json_target(parser, args.json)
    if args.rounds < 1 or args.warmup < 1 or args.cycles < 1:
        parser.error("--rounds, --warmup and --cycles must be at least 1")
    if args.warmup + args.cycles > ENERGY / 2:
        parser.error(f"warmup + cycles must stay within {ENERGY / 2:.0f}, or robots starve")
    settings = {"rounds": args.rounds, "seed": args.seed, "warmup": args.warmup}
    out: dict = {"settings": {**settings, "cycles": args.cycles}, "cases": []}
    for size, robots in CASES:
        rounds = []
        for round_ in range(args.rounds):
            seed = args.seed + round_
            batch, user = paired_round(size, robots, seed, args.warmup, args.cycles)
            rounds.append({"batch_us": batch * 1e6, "user_agent_us": user * 1e6})
            print(
                f"{size}x{size}, {robots} robots, round {round_}: batch {batch * 1e6:.2f} us, "
                f"user agent {user * 1e6:.2f} us a robot-cycle, ratio {batch / user:.3f}",
                flush=True,
            )
        ratios = [r["batch_us"] / r["user_agent_us"] for r in rounds]
        case = {
            "grid": size,
            "robots": robots,
            "rounds": rounds,
            "ratios": [round(r, 3) for r in ratios],
            "median_ratio": round(statistics.median(ratios), 3),
        }
        out["cases"].append(case)
        print(
            f"{size}x{size}, {robots} robots: the user agent at {case['median_ratio']:.3f}x "
            f"the batch mind (median of {args.rounds}, {min(ratios):.3f}-{max(ratios):.3f})"
        )
    write_json(args.json, out, indent=1)
    return out


if __name__ == "__main__":
    main()
