"""smca against Mesa 3 on the classic Fungus World: robot-cycles per second.

Both run the same rules and densities (``WorldConfig.scaled``) with reactive robots:
ours is the standard ``reactive`` mind hosted by ``run_minds`` on ``FungusWorld``,
decisions included, deciding in batch (numpy over robots) and, for honesty, robot by
robot; Mesa's is :mod:`benchmarks.mesa_classic`, written as Mesa's own examples are.
Robots start with a full 100 energy, so they turn hungry (<= 60) during the measured
cycles but none starves before it ends; only living robot-cycles are counted in both.
The clock runs from the end of the warm-up cycles to the end of the last cycle, so it
holds every cycle's perceiving, deciding and stepping and no one-off cost (building the
world or the model, compiling the batch plan, the final metrics). A round of a small
world runs ten such worlds one after the other (:func:`worlds_per_round`), so that it
lasts long enough to time. Every round runs in a fresh process (Mesa caches
neighbourhoods per cell, the batch path per run), the three implementations take turns
round after round so a busy machine slows all of them alike, and each reports the
median round.

    python -m benchmarks.vs_mesa [--rounds 3] [--warmup 10] [--cycles 30] [--seed 0]

Mesa is a benchmark-only dependency: ``pip install smca[bench]``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from collections.abc import Sequence
from time import perf_counter, process_time

import numpy as np
from rich.console import Console
from rich.table import Table

from fungus_world.classic import FungusWorld, WorldConfig

CASES: tuple[tuple[int, int], ...] = ((50, 100), (200, 1000))
"""(grid side, robots)."""
IMPLEMENTATIONS = ("mesa", "smca batch", "smca per-robot")
ROBOTS_PER_ROUND = 1000
"""Robots a round runs through (over several worlds when a world has fewer)."""
ENERGY = 100.0
"""Start energy and cap: hungry after 20 cycles, alive for at least 50."""


def benchmark_config(size: int, robots: int, cycles: int) -> WorldConfig:
    return WorldConfig.scaled(
        size,
        robots,
        energy_start=ENERGY,
        energy_cap=ENERGY,
        max_cycles=cycles,
        record_energy_trace=False,
    )


class ClockedWorld(FungusWorld):
    """The classic world, noting after each step the clocks and the robots that lived it."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.ticks: list[tuple[float, float, int]] = []

    def step_batch(self, moves, decision_cost=None, *, observe=True):
        living = int(np.count_nonzero(self.alive))
        result = super().step_batch(moves, decision_cost, observe=observe)
        self.ticks.append((perf_counter(), process_time(), living))
        return result


def steady(ticks: list[tuple[float, float, int]], warmup: int) -> tuple[int, float, float]:
    """Living robot-cycles, wall and CPU seconds from the end of cycle ``warmup`` to the
    end of the last cycle: every cycle's perceiving, deciding and stepping, and none of a
    run's one-off costs (building the world and the batch plan, the final metrics)."""
    (wall0, cpu0, _), (wall1, cpu1, _) = ticks[warmup - 1], ticks[-1]
    return sum(living for *_, living in ticks[warmup:]), wall1 - wall0, cpu1 - cpu0


def measure_smca(
    size: int, robots: int, warmup: int, cycles: int, seed: int, batch: bool
) -> tuple[int, float, float]:
    """Living robot-cycles, wall and CPU seconds of ``cycles`` cycles after ``warmup``
    cycles of one ``run_minds`` call."""
    from fungus_world.hosting import mind_seeds, run_minds
    from smca.minds import build_mind

    world = ClockedWorld(benchmark_config(size, robots, warmup + cycles), seed=seed)
    minds = [build_mind("reactive", seed=s) for s in mind_seeds(seed, robots)]
    run_minds(world, minds, batch=batch)
    return steady(world.ticks, warmup)


def measure_mesa(
    size: int, robots: int, warmup: int, cycles: int, seed: int
) -> tuple[int, float, float]:
    from benchmarks.mesa_classic import FungusModel

    model = FungusModel(benchmark_config(size, robots, warmup + cycles), seed=seed)
    ticks = []
    for _ in range(warmup + cycles):
        living = model.living
        model.step()
        ticks.append((perf_counter(), process_time(), living))
    return steady(ticks, warmup)


def measure(
    implementation: str, size: int, robots: int, warmup: int, cycles: int, seed: int
) -> tuple[int, float, float]:
    """Living robot-cycles, wall and CPU seconds of one round: :func:`worlds_per_round`
    worlds (seeds ``seed * 100 + j``) one after the other, their clocks summed."""
    total = [0, 0.0, 0.0]
    for j in range(worlds_per_round(robots)):
        world_seed = seed * 100 + j
        if implementation == "mesa":
            one = measure_mesa(size, robots, warmup, cycles, world_seed)
        else:
            batch = implementation == "smca batch"
            one = measure_smca(size, robots, warmup, cycles, world_seed, batch)
        total = [a + b for a, b in zip(total, one, strict=True)]
    return int(total[0]), total[1], total[2]


def worlds_per_round(robots: int) -> int:
    """Worlds measured in one round: enough for about :data:`ROBOTS_PER_ROUND` robots, so
    that a round of a small world lasts long enough to time (30 cycles of 100 batched
    robots take some 20 ms, where a busy machine's hiccups weigh as much as the work)."""
    return max(1, round(ROBOTS_PER_ROUND / robots))


def measure_in_subprocess(
    implementation: str, size: int, robots: int, warmup: int, cycles: int, seed: int
) -> tuple[float, float]:
    """Robot-cycles per wall second and per CPU second of one round, measured in a fresh
    interpreter."""
    args = [implementation, str(size), str(robots), str(warmup), str(cycles), str(seed)]
    command = [sys.executable, "-m", "benchmarks.vs_mesa", "--one", *args]
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"{implementation} round failed:\n{done.stderr.strip()}")
    robot_cycles, wall, cpu = json.loads(done.stdout.strip().splitlines()[-1])
    return robot_cycles / wall, robot_cycles / cpu


def mesa_missing() -> bool:
    try:
        import mesa  # noqa: F401
    except ImportError:
        return True
    return False


def main(argv: Sequence[str] | None = None) -> dict[str, float]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3, help="rounds per implementation")
    parser.add_argument("--warmup", type=int, default=10, help="cycles run before the clock")
    parser.add_argument("--cycles", type=int, default=30, help="cycles measured per round")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--one", nargs=6, metavar="ARG", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:  # a child process: one round, its result as JSON on stdout
        implementation, *numbers = args.one
        size, robots, warmup, cycles, seed = map(int, numbers)
        print(json.dumps(measure(implementation, size, robots, warmup, cycles, seed)))
        return {}

    console = Console()
    if mesa_missing():
        console.print("Mesa is not installed: pip install smca[bench]", markup=False)
        return {}
    if args.warmup < 1 or args.cycles < 1 or args.rounds < 1:
        parser.error("--warmup, --cycles and --rounds must be at least 1")
    if args.warmup + args.cycles > ENERGY / 2:
        parser.error(f"warmup + cycles must stay within {ENERGY / 2:.0f}, or robots starve")
    rates: dict[tuple[int, int, str], list[tuple[float, float]]] = {}
    for size, robots in CASES:  # no live spinner: its thread would compete with the rounds
        console.print(f"measuring {size}x{size} with {robots} robots ...", highlight=False)
        for round_ in range(args.rounds):
            for implementation in IMPLEMENTATIONS:
                rate = measure_in_subprocess(
                    implementation, size, robots, args.warmup, args.cycles, args.seed + round_
                )
                rates.setdefault((size, robots, implementation), []).append(rate)

    table = Table(
        title=f"Classic world, reactive robots: robot-cycles per second, median of "
        f"{args.rounds} rounds of {args.cycles} cycles after {args.warmup}"
    )
    for column in ("grid", "robots", "implementation"):
        table.add_column(column)
    for column in ("wall", "x Mesa", "CPU", "x Mesa "):
        table.add_column(column, justify="right")
    out: dict[str, float] = {}
    for size, robots in CASES:
        wall_mesa, cpu_mesa = _medians(rates[size, robots, "mesa"])
        for implementation in IMPLEMENTATIONS:
            wall, cpu = _medians(rates[size, robots, implementation])
            table.add_row(
                f"{size}x{size}",
                str(robots),
                implementation,
                f"{wall:,.0f}",
                f"{wall / wall_mesa:.1f}",
                f"{cpu:,.0f}",
                f"{cpu / cpu_mesa:.1f}",
            )
            key = f"{implementation.replace(' ', '_').replace('-', '_')}_{size}x{size}_{robots}"
            out[f"{key}_robot_cycles_per_s"] = wall
            out[f"{key}_robot_cycles_per_cpu_s"] = cpu
            if implementation != "mesa":
                out[f"{key}_vs_mesa"] = wall / wall_mesa
                out[f"{key}_vs_mesa_cpu"] = cpu / cpu_mesa
    console.print(table)
    console.print(
        "wall: robot-cycles per second of wall-clock time; CPU: per second of the measuring "
        "process's CPU time (steadier on a shared machine). x Mesa: ratio to Mesa, same run."
    )
    return out


def _medians(rounds: list[tuple[float, float]]) -> tuple[float, float]:
    return statistics.median(r[0] for r in rounds), statistics.median(r[1] for r in rounds)


if __name__ == "__main__":
    main()
