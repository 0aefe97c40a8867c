"""The seed batch's classic worlds ratio of two or more checkouts of this project, their
rounds taking turns, so that a change is measured against the code before it on one
machine in one stretch of time (a shared machine's speed wanders by a third in an hour).

``python -m benchmarks.worlds_trees OLD NEW --rounds 12 --json FILE``: each round runs,
for each checkout in turn (the order reversed every other round), one batched sweep and
one looped side of ``benchmarks.seed_batch``'s classic worlds (``--one-worlds``: 3
sweeps of 10 worlds of 50x50 with 100 reactive robots, fresh processes), and the figure
is each checkout's median over rounds of loop CPU / batched CPU. The checkouts must live
the same lives: their robot-cycles are compared round by round.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

from benchmarks.output import json_target, write_json
from benchmarks.seed_batch import worlds_in_subprocess


def one_side(tree: Path, side: str, seed: int, worlds: int = 10, sweeps: int = 3) -> dict:
    return worlds_in_subprocess(side, 50, 100, worlds, "reactive", seed, sweeps, tree=tree)


def compare(trees: list[Path], rounds: int, worlds: int = 10, sweeps: int = 3) -> dict:
    measured = {str(t): {"batched": [], "loop": []} for t in trees}
    for r in range(rounds):
        for tree in trees if r % 2 == 0 else trees[::-1]:
            for side in ("batched", "loop") if r % 2 == 0 else ("loop", "batched"):
                measured[str(tree)][side].append(one_side(tree, side, r, worlds, sweeps))
    lives = {str(t): [b["robot_cycles"] for b in measured[str(t)]["batched"]] for t in trees}
    if len({tuple(v) for v in lives.values()}) != 1:
        raise RuntimeError("the checkouts' worlds lived other lives")
    out = {}
    for tree, sides in measured.items():
        ratios = [
            lo["cpu_s"] / b["cpu_s"] for b, lo in zip(sides["batched"], sides["loop"], strict=True)
        ]
        out[tree] = {
            "speedup_cpu_median": statistics.median(ratios),
            "speedup_cpu_rounds": ratios,
            "batched_cpu_s_median": statistics.median(b["cpu_s"] for b in sides["batched"]),
            "loop_cpu_s_median": statistics.median(lo["cpu_s"] for lo in sides["loop"]),
            "rounds_measured": sides,
        }
    return out


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.worlds_trees")
    parser.add_argument("trees", nargs="+", type=Path, help="checkouts of this project")
    parser.add_argument("--rounds", type=int, default=12)
    parser.add_argument("--worlds", type=int, default=10, help="worlds of a sweep")
    parser.add_argument("--sweeps", type=int, default=3, help="sweeps of a round's side")
    parser.add_argument("--json", type=Path, help="write every round and figure here")
    args = parser.parse_args(argv)
    if min(args.rounds, args.worlds, args.sweeps) < 1:
        parser.error("--rounds, --worlds and --sweeps must be at least 1")
    for tree in args.trees:
        if not (tree / "benchmarks" / "seed_batch.py").is_file():
            parser.error(f"{tree} is not a checkout of this project")
    target = json_target(parser, args.json)
    trees = [t.resolve() for t in args.trees]
    if len(set(trees)) != len(trees):
        parser.error("a checkout is named twice")
    result = compare(trees, args.rounds, args.worlds, args.sweeps)
    for tree, figures in result.items():
        rounds = ", ".join(f"{x:.2f}" for x in figures["speedup_cpu_rounds"])
        print(f"{tree}: {figures['speedup_cpu_median']:.2f}x (rounds {rounds})")
    write_json(
        target,
        {"command": " ".join(["python -m benchmarks.worlds_trees", *sys.argv[1:]]), **result},
    )
    return result


if __name__ == "__main__":
    main()
