"""What holding Python's cyclic collector off for each cycle (:mod:`smca.collector`) saves,
in a process that has imported torch and in one that has not.

Two cases. ``worlds``: a sweep of ten fresh 50x50 worlds of 100 standard reactive robots
run as one :class:`~fungus_world.classic.WorldsSimulation` until the last robot dies, as
the batched side of :func:`benchmarks.seed_batch.worlds_round` runs it (worlds of other
seeds first, unclocked; the worlds and minds built outside the clock, freed after it).
``per-robot``: one 200x200 world of 1000 reactive robots decided robot by robot
(``batch=False``), 15 cycles after 2.
The hosts hold the collector off for each cycle (``paused``); the baseline is the same
run with that pause taken out of both hosts (``unpaused``; a decision that asks agents
robot by robot inside a batch still holds it off itself). Each side of each round runs in
a fresh process, the sides alternating, so the objects the collector walks are the
process's own: about 200,000 once torch is imported.

    python -m benchmarks.collector [--rounds 5] [--sweeps 5] [--json FILE]

Prints, per case and setting, the CPU milliseconds of a sweep (or a cycle) each way and
their ratio (unpaused over paused: the speedup of the pause), medians over rounds.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import statistics
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from time import process_time

from benchmarks.output import json_target, write_json

SIDES = ("paused", "unpaused")
SETTINGS = ("without torch", "with torch")
CASES = ("worlds", "per-robot")
WORLDS = (10, 50, 100)
"""A sweep: worlds, grid side, robots a world."""
PER_ROBOT = (200, 1000)
"""The world decided robot by robot: grid side, robots."""
PER_ROBOT_CYCLES = 15


def clocked(case: str, side: str, torch_loaded: bool, count: int) -> float:
    """CPU seconds of ``count`` sweeps (``worlds``: the batched side of
    :func:`benchmarks.seed_batch.worlds_round`, after its unclocked worlds) or of
    :data:`PER_ROBOT_CYCLES` cycles (``per-robot``), in this process."""
    if torch_loaded:
        import torch  # noqa: F401  (its objects are what the collector walks)
    import fungus_world.classic.worlds as worlds_module
    import fungus_world.hosting as hosting
    from fungus_world.classic import FungusWorld, WorldConfig
    from fungus_world.classic.worlds import mind_seeds
    from smca.minds import build_mind

    if side == "unpaused":
        hosting.collector_paused = contextlib.nullcontext
        worlds_module.collector_paused = contextlib.nullcontext
    if case == "per-robot":
        config = WorldConfig.scaled(*PER_ROBOT)
        minds = [build_mind("reactive", seed=m) for m in mind_seeds(3, config.robots)]
        simulation = hosting.Simulation(
            FungusWorld(config, seed=3), minds, batch=False, record=False
        )
        simulation.step()
        simulation.step()
        begin = process_time()
        for _ in range(PER_ROBOT_CYCLES):
            simulation.step()
        return process_time() - begin
    from benchmarks.seed_batch import worlds_round  # its batched side: the same sweeps

    worlds, side_cells, robots = WORLDS
    return worlds_round("batched", side_cells, robots, worlds, "reactive", 90, count)["cpu_s"]


def _in_subprocess(case: str, side: str, torch_loaded: bool, count: int) -> float:
    command = [sys.executable, "-m", "benchmarks.collector", "--one", case, side]
    done = subprocess.run(
        [*command, str(int(torch_loaded)), str(count)],
        capture_output=True,
        text=True,
        check=True,
        timeout=600,
    )
    return float(json.loads(done.stdout)["cpu_s"])


def main(argv: Sequence[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--sweeps", type=int, default=5, help="sweeps clocked a process")
    parser.add_argument("--json", type=Path, help="write every round here")
    parser.add_argument("--one", nargs=4, metavar="ARG", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:  # a child process: one side, as JSON on stdout
        case, side, torch_loaded, count = args.one
        print(json.dumps({"cpu_s": clocked(case, side, torch_loaded == "1", int(count))}))
        return {}
    args.json = json_target(parser, args.json)
    if args.rounds < 1 or args.sweeps < 1:
        parser.error("--rounds and --sweeps must be at least 1")
    out: dict = {"settings": {"rounds": args.rounds, "sweeps": args.sweeps}, "cases": {}}
    for case in CASES:
        per = args.sweeps if case == "worlds" else PER_ROBOT_CYCLES
        unit = "sweep" if case == "worlds" else "cycle"
        for setting in SETTINGS:
            torch_loaded = setting == "with torch"
            rounds = []
            for r in range(args.rounds):
                order = SIDES if r % 2 == 0 else SIDES[::-1]
                ms = {
                    each: 1e3 * _in_subprocess(case, each, torch_loaded, args.sweeps)
                    for each in order
                }
                rounds.append({side: ms[side] / per for side in SIDES})
            ratios = [row["unpaused"] / row["paused"] for row in rounds]
            row = {
                f"rounds_ms_per_{unit}": rounds,
                "paused_ms": statistics.median(row["paused"] for row in rounds),
                "unpaused_ms": statistics.median(row["unpaused"] for row in rounds),
                "ratios": [round(x, 3) for x in ratios],
                "median_ratio": round(statistics.median(ratios), 3),
            }
            out["cases"][f"{case}, {setting}"] = row
            print(
                f"{case}, {setting}: {row['paused_ms']:.0f} ms a {unit} paused, "
                f"{row['unpaused_ms']:.0f} unpaused: {row['median_ratio']:.2f}x (median of "
                f"{args.rounds}, {min(ratios):.2f}-{max(ratios):.2f})",
                flush=True,
            )
    write_json(args.json, out, indent=1)
    return out


if __name__ == "__main__":
    main()
