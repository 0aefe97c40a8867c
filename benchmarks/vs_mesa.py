"""smca against Mesa 3 on the classic Fungus World: robot-cycles per second.

Both run the same rules and densities (``WorldConfig.scaled``) with reactive robots:
ours is the standard ``reactive`` mind hosted by ``run_minds`` on ``FungusWorld``,
decisions included, deciding in batch (numpy over robots), in batch with one agent class
of a user's own that has no batch twin (:class:`Abstain`, first in the reactive layer,
asked robot by robot every cycle), in batch with the same agent written rows-first
(:class:`RowsAbstain`, which needs no twin), and robot by robot; Mesa's is
:mod:`benchmarks.mesa_classic`, written as Mesa's own examples are.

Two figures per case:

- **steady**: robots start with a full 100 energy, so they turn hungry (<= 60) during the
  measured cycles but none starves before it ends. The clock runs from the end of the
  warm-up cycles to the end of the last cycle, so it holds every cycle's perceiving,
  deciding and stepping and no one-off cost.
- **whole run**: fresh worlds under the default rules (energy 50 of 100) run until every
  robot is dead (or ``max_cycles``). Building the world (and the minds, or Mesa's model)
  is outside the clock; everything ``run_minds`` does is inside: compiling the batch
  plan, every cycle down to the last robot, telling the minds the run is over, the
  final metrics.

Only living robot-cycles are counted. A round of a small world runs several worlds one
after the other (:func:`worlds_per_round`), so that it lasts long enough to time. Every
round runs in a fresh process (Mesa caches neighbourhoods per cell, smca kernel plans per
run), the implementations take turns round after round so a busy machine slows all of
them alike, and each reports the median round.

    python -m benchmarks.vs_mesa [--rounds 3] [--warmup 10] [--cycles 30] [--seed 0]
                                 [--json FILE]

``--json`` writes every round's rates (wall and CPU) beside the medians and ratios, so a
published table can be traced to one run.

Mesa is a benchmark-only dependency: ``pip install smca[bench]``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from time import perf_counter, process_time

import numpy as np
from rich.console import Console
from rich.table import Table

from benchmarks.output import json_target, write_json
from fungus_world.classic import FungusWorld, WorldConfig
from smca.batch import RowsAgent
from smca.core import Layer, Mind
from smca.reactive import ReactiveAgent, reactive_agents
from smca.reflexive import reflexive_agents

CASES: tuple[tuple[int, int], ...] = ((50, 100), (200, 1000))
"""(grid side, robots)."""
IMPLEMENTATIONS = (
    "mesa",
    "smca batch",
    "smca batch + user agent",
    "smca batch + rows agent",
    "smca per-robot",
)
FIGURES = ("steady", "whole run")
ROBOTS_PER_ROUND = 1000
"""Robots a round runs through (over several worlds when a world has fewer)."""
ENERGY = 100.0
"""Start energy and cap of the steady figure: hungry after 20 cycles, alive for 50."""


class Abstain(ReactiveAgent):
    """A user's agent without a batch twin: it looks at nothing and abstains."""

    def propose(self, percept, state):
        return None


class RowsAbstain(RowsAgent):
    """The same user's agent written rows-first (:class:`smca.batch.RowsAgent`), which
    needs no twin: it looks at nothing and decides no row."""

    level = "reactive"

    def propose_rows(self, batch, rows, state):
        return None


def user_agent_mind(seed, agent: type = Abstain) -> Mind:
    """The standard reactive mind with a user's agent (:class:`Abstain`) first in its
    reactive layer."""
    layers = [
        Layer("reflexive", reflexive_agents()),
        Layer("reactive", [agent(), *reactive_agents()]),
    ]
    return Mind(layers, name="reactive + user agent", seed=seed)


def benchmark_config(size: int, robots: int, cycles: int) -> WorldConfig:
    return WorldConfig.scaled(
        size,
        robots,
        energy_start=ENERGY,
        energy_cap=ENERGY,
        max_cycles=cycles,
        record_energy_trace=False,
    )


def whole_run_config(size: int, robots: int) -> WorldConfig:
    """The default rules at the default density, robots left to starve."""
    return WorldConfig.scaled(size, robots)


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


def smca_minds(implementation: str, robots: int, seed: int) -> list[Mind]:
    from fungus_world.hosting import mind_seeds
    from smca.minds import build_mind

    seeds = mind_seeds(seed, robots)
    if implementation == "smca batch + user agent":
        return [user_agent_mind(s) for s in seeds]
    if implementation == "smca batch + rows agent":
        return [user_agent_mind(s, RowsAbstain) for s in seeds]
    return [build_mind("reactive", seed=s) for s in seeds]


def measure_smca(
    implementation: str, size: int, robots: int, warmup: int, cycles: int, seed: int
) -> tuple[int, float, float]:
    """Living robot-cycles, wall and CPU seconds of ``cycles`` cycles after ``warmup``
    cycles of one ``run_minds`` call."""
    from fungus_world.hosting import run_minds

    world = ClockedWorld(benchmark_config(size, robots, warmup + cycles), seed=seed)
    minds = smca_minds(implementation, robots, seed)
    run_minds(world, minds, batch=implementation != "smca per-robot")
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


def whole_smca(implementation: str, size: int, robots: int, seed: int) -> tuple[int, float, float]:
    """Living robot-cycles, wall and CPU seconds of one ``run_minds`` call on a fresh
    world, from the call to its return."""
    from fungus_world.hosting import run_minds

    world = ClockedWorld(whole_run_config(size, robots), seed=seed)
    minds = smca_minds(implementation, robots, seed)
    wall, cpu = perf_counter(), process_time()
    run_minds(world, minds, batch=implementation != "smca per-robot")
    wall, cpu = perf_counter() - wall, process_time() - cpu
    return sum(living for *_, living in world.ticks), wall, cpu


def whole_mesa(size: int, robots: int, seed: int) -> tuple[int, float, float]:
    """Living robot-cycles, wall and CPU seconds of Mesa's model stepped until every
    robot is dead (or ``max_cycles``)."""
    from benchmarks.mesa_classic import FungusModel

    model = FungusModel(whole_run_config(size, robots), seed=seed)
    robot_cycles, steps = 0, 0
    wall, cpu = perf_counter(), process_time()
    while model.living and steps < model.config.max_cycles:
        robot_cycles += model.living
        model.step()
        steps += 1
    return robot_cycles, perf_counter() - wall, process_time() - cpu


def measure(
    figure: str,
    implementation: str,
    size: int,
    robots: int,
    warmup: int,
    cycles: int,
    seed: int,
) -> tuple[int, float, float]:
    """Living robot-cycles, wall and CPU seconds of one round: :func:`worlds_per_round`
    worlds (seeds ``seed * 100 + j``) one after the other, their clocks summed."""
    total = [0, 0.0, 0.0]
    for j in range(worlds_per_round(robots)):
        world_seed = seed * 100 + j
        if figure == "whole run":
            one = (
                whole_mesa(size, robots, world_seed)
                if implementation == "mesa"
                else whole_smca(implementation, size, robots, world_seed)
            )
        elif implementation == "mesa":
            one = measure_mesa(size, robots, warmup, cycles, world_seed)
        else:
            one = measure_smca(implementation, size, robots, warmup, cycles, world_seed)
        total = [a + b for a, b in zip(total, one, strict=True)]
    return int(total[0]), total[1], total[2]


def worlds_per_round(robots: int) -> int:
    """Worlds measured in one round: enough for about :data:`ROBOTS_PER_ROUND` robots, so
    that a round of a small world lasts long enough to time (30 cycles of 100 batched
    robots take some 20 ms, where a busy machine's hiccups weigh as much as the work)."""
    return max(1, round(ROBOTS_PER_ROUND / robots))


def measure_in_subprocess(
    figure: str,
    implementation: str,
    size: int,
    robots: int,
    warmup: int,
    cycles: int,
    seed: int,
) -> tuple[float, float]:
    """Robot-cycles per wall second and per CPU second of one round, measured in a fresh
    interpreter."""
    args = [figure, implementation, str(size), str(robots), str(warmup), str(cycles), str(seed)]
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


def main(argv: Sequence[str] | None = None) -> dict[str, float | list[float]]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3, help="rounds per implementation")
    parser.add_argument("--warmup", type=int, default=10, help="cycles run before the clock")
    parser.add_argument("--cycles", type=int, default=30, help="cycles measured per round")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--figures", nargs="+", choices=FIGURES, default=list(FIGURES), help="what to measure"
    )
    parser.add_argument("--json", type=Path, help="write every round and figure here")
    parser.add_argument("--one", nargs=7, metavar="ARG", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:  # a child process: one round, its result as JSON on stdout
        figure, implementation, *numbers = args.one
        size, robots, warmup, cycles, seed = map(int, numbers)
        print(json.dumps(measure(figure, implementation, size, robots, warmup, cycles, seed)))
        return {}
    args.json = json_target(parser, args.json)

    console = Console()
    if mesa_missing():
        console.print("Mesa is not installed: pip install smca[bench]", markup=False)
        return {}
    if args.warmup < 1 or args.cycles < 1 or args.rounds < 1:
        parser.error("--warmup, --cycles and --rounds must be at least 1")
    if args.warmup + args.cycles > ENERGY / 2:
        parser.error(f"warmup + cycles must stay within {ENERGY / 2:.0f}, or robots starve")
    rates: dict[tuple[str, int, int, str], list[tuple[float, float]]] = {}
    for figure in args.figures:
        for size, robots in CASES:  # no live spinner: its thread would compete with the rounds
            console.print(f"measuring {figure}, {size}x{size} with {robots} robots ...")
            for round_ in range(args.rounds):
                for implementation in IMPLEMENTATIONS:
                    rate = measure_in_subprocess(
                        figure,
                        implementation,
                        size,
                        robots,
                        args.warmup,
                        args.cycles,
                        args.seed + round_,
                    )
                    rates.setdefault((figure, size, robots, implementation), []).append(rate)
    out: dict[str, float | list[float]] = {}
    for figure in args.figures:
        console.print(_table(figure, rates, args, out))
    write_json(args.json, _record(rates, args, out), indent=1)
    console.print(
        "wall: robot-cycles per second of wall-clock time; CPU: per second of the measuring "
        "process's CPU time (steadier on a shared machine). x Mesa, x batch: ratios to Mesa "
        "and to smca batch, same run. Rounds: the range over rounds of the wall ratio to Mesa."
    )
    return out


def _table(figure: str, rates: dict, args: argparse.Namespace, out: dict) -> Table:
    what = (
        f"{args.cycles} cycles after {args.warmup}"
        if figure == "steady"
        else "fresh worlds until every robot is dead"
    )
    table = Table(
        title=f"Classic world, reactive robots, {figure}: robot-cycles per second, median "
        f"of {args.rounds} rounds of {what}"
    )
    for column in ("grid", "robots", "implementation"):
        table.add_column(column)
    for column in ("wall", "x Mesa", "rounds", "CPU", "x Mesa ", "x batch"):
        table.add_column(column, justify="right")
    prefix = "" if figure == "steady" else "whole_"
    for size, robots in CASES:
        mesa_rounds = rates[figure, size, robots, "mesa"]
        wall_mesa, cpu_mesa = _medians(mesa_rounds)
        batch_rounds = rates[figure, size, robots, "smca batch"]
        _, cpu_batch = _medians(batch_rounds)
        for implementation in IMPLEMENTATIONS:
            mine = rates[figure, size, robots, implementation]
            wall, cpu = _medians(mine)
            per_round = [m[0] / b[0] for m, b in zip(mine, mesa_rounds, strict=True)]
            table.add_row(
                f"{size}x{size}",
                str(robots),
                implementation,
                f"{wall:,.0f}",
                f"{wall / wall_mesa:.1f}",
                f"{min(per_round):.1f}-{max(per_round):.1f}",
                f"{cpu:,.0f}",
                f"{cpu / cpu_mesa:.1f}",
                "" if implementation == "mesa" else f"{cpu / cpu_batch:.2f}",
            )
            name = implementation.replace(" + ", "_").replace(" ", "_").replace("-", "_")
            key = f"{prefix}{name}_{size}x{size}_{robots}"
            out[f"{key}_robot_cycles_per_s"] = wall
            out[f"{key}_robot_cycles_per_cpu_s"] = cpu
            if implementation != "mesa":
                out[f"{key}_vs_mesa"] = wall / wall_mesa
                out[f"{key}_vs_mesa_cpu"] = cpu / cpu_mesa
                out[f"{key}_vs_batch_cpu"] = cpu / cpu_batch
                out[f"{key}_vs_mesa_cpu_rounds"] = _ratios(mine, mesa_rounds)
                out[f"{key}_vs_batch_cpu_rounds"] = _ratios(mine, batch_rounds)
    return table


def _record(rates: dict, args: argparse.Namespace, out: dict) -> dict:
    """Settings, every round's (wall, CPU) rates per case, and the medians and ratios."""
    return {
        "settings": {
            "rounds": args.rounds,
            "warmup": args.warmup,
            "cycles": args.cycles,
            "seed": args.seed,
            "worlds_per_round": {str(robots): worlds_per_round(robots) for _, robots in CASES},
        },
        "rounds": [
            {
                "figure": figure,
                "grid": size,
                "robots": robots,
                "implementation": implementation,
                "robot_cycles_per_s": [round(wall) for wall, _ in values],
                "robot_cycles_per_cpu_s": [round(cpu) for _, cpu in values],
            }
            for (figure, size, robots, implementation), values in rates.items()
        ],
        "figures": out,
    }


def _ratios(mine: list[tuple[float, float]], baseline: list[tuple[float, float]]) -> list:
    """CPU-rate ratios round by round (the rounds of one case run back to back)."""
    return [round(m[1] / b[1], 3) for m, b in zip(mine, baseline, strict=True)]


def _medians(rounds: list[tuple[float, float]]) -> tuple[float, float]:
    return statistics.median(r[0] for r in rounds), statistics.median(r[1] for r in rounds)


if __name__ == "__main__":
    main()
