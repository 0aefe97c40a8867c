"""Where a whole run's CPU time goes: the parts of ``run_minds`` on fresh default worlds.

The whole-run figure of :mod:`benchmarks.vs_mesa` (fresh worlds under the default rules
until every robot is dead) is lower than its steady figure (every robot alive, every
cycle after a warm-up). This splits one whole run as ``run_minds`` does it into its
parts, timed in CPU seconds of this process: compiling the batch plan (``Simulation``),
the cycles grouped by how many robots were still alive, and the end (telling the minds,
the final metrics). Building the world and the minds is outside, as in ``vs_mesa``.

    python -m benchmarks.whole_run_parts [--size 50] [--robots 100] [--worlds 10]
                                         [--mind reactive] [--json FILE]
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from time import process_time

from rich.console import Console
from rich.table import Table

from benchmarks.output import json_target, write_json
from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import Simulation, mind_seeds
from smca.minds import build_mind

BANDS = ((1, 10), (11, 25), (26, 50), (51, 75), (76, 99), (100, 10**9))
"""Living robots per cycle, grouped (the last band: every robot of 100, or more)."""


def band_of(living: int) -> str:
    for low, high in BANDS:
        if low <= living <= high:
            return f"{low}-{high}" if high < 10**9 else f"{low}+"
    raise ValueError(living)


def measure(size: int, robots: int, worlds: int, mind: str, seed: int = 0) -> dict:
    """CPU seconds and living robot-cycles of each part, summed over ``worlds`` runs."""
    parts: dict[str, list[float]] = {"plan": [0.0, 0], "end and metrics": [0.0, 0]}
    for j in range(worlds):
        world = FungusWorld(WorldConfig.scaled(size, robots), seed=seed * 100 + j)
        minds = [build_mind(mind, seed=s) for s in mind_seeds(seed * 100 + j, robots)]
        start = process_time()
        simulation = Simulation(world, minds, record=False)
        parts["plan"][0] += process_time() - start
        while not simulation.done:
            living = int(world.alive.sum())
            start = process_time()
            simulation.step()
            part = parts.setdefault(f"cycles, {band_of(living)} alive", [0.0, 0])
            part[0] += process_time() - start
            part[1] += living
        start = process_time()
        simulation.end()
        world.metrics.summary()
        parts["end and metrics"][0] += process_time() - start
    return {name: {"cpu_s": cpu, "robot_cycles": rc} for name, (cpu, rc) in parts.items()}


def main(argv: Sequence[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=50)
    parser.add_argument("--robots", type=int, default=100)
    parser.add_argument("--worlds", type=int, default=10)
    parser.add_argument("--mind", default="reactive")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path, help="write the parts here")
    args = parser.parse_args(argv)
    args.json = json_target(parser, args.json)
    if args.worlds < 1 or args.robots < 1:
        parser.error("--worlds and --robots must be at least 1")
    parts = measure(args.size, args.robots, args.worlds, args.mind, args.seed)
    total_cpu = sum(p["cpu_s"] for p in parts.values())
    total_rc = sum(p["robot_cycles"] for p in parts.values())
    table = Table(
        title=f"{args.worlds} whole runs, {args.size}x{args.size} with {args.robots} robots, "
        f"{args.mind} mind: CPU by part"
    )
    for column in ("part", "CPU ms", "share", "robot-cycles", "robot-cycles per CPU s"):
        table.add_column(column, justify="left" if column == "part" else "right")
    labels = [band_of(low) for low, _ in BANDS]
    cycle_parts = [
        f"cycles, {label} alive" for label in labels if f"cycles, {label} alive" in parts
    ]
    for name in ["plan", *cycle_parts, "end and metrics"]:
        cpu, rc = parts[name]["cpu_s"], parts[name]["robot_cycles"]
        table.add_row(
            name,
            f"{cpu * 1e3:,.1f}",
            f"{cpu / total_cpu:.0%}",
            f"{rc:,}" if rc else "",
            f"{rc / cpu:,.0f}" if rc and cpu else "",
        )
    table.add_row("whole runs", f"{total_cpu * 1e3:,.1f}", "100%", f"{total_rc:,}", "")
    Console().print(table)
    out = {
        "settings": vars(args) | {"json": None},
        "parts": parts,
        "robot_cycles_per_cpu_s": total_rc / total_cpu,
    }
    Console().print(f"whole runs: {total_rc / total_cpu:,.0f} robot-cycles per CPU second")
    write_json(args.json, out, indent=1)
    return out


if __name__ == "__main__":
    main()
