"""Throughput of the classic world's step: robot-cycles per second.

First the whole loop on the default 20x20 world with one reactive robot (its mind's
decision and the world's step, episode after episode). Then, on big grids, only the
world's step is timed; the policy that chooses the actions runs outside the
clock. Robots get energy enough never to die, so every cycle moves every robot. The
step should cost O(robots), so robot-cycles/s should stay flat as the grid grows.

    python -m benchmarks.world_step [--cycles 200] [--seed 0]
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from time import perf_counter

import numpy as np
from rich.console import Console
from rich.table import Table

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import run_minds
from smca.core.action import Action, Move
from smca.minds import build_mind

Policy = Callable[[FungusWorld, np.random.Generator], "Sequence[Action] | np.ndarray"]
"""Chooses the next actions: a list of :class:`Action` (for ``step``) or an array of
move codes (for ``step_batch``)."""

ACTIONS = tuple(Action(move) for move in Move)
SIZES = (100, 200, 400)
ROBOTS = (100, 1000)


def random_moves(world: FungusWorld, rng: np.random.Generator) -> np.ndarray:
    """Uniform random move codes for all robots, drawn in one call."""
    return rng.integers(0, len(ACTIONS), size=world.n_robots)


def random_actions(world: FungusWorld, rng: np.random.Generator) -> list[Action]:
    """The same draw as :func:`random_moves`, as one :class:`Action` per robot."""
    return [ACTIONS[code] for code in random_moves(world, rng).tolist()]


def benchmark_config(size: int, robots: int, cycles: int) -> WorldConfig:
    """A default-density world of ``size`` x ``size`` whose robots outlive ``cycles``."""
    plenty = 1e12
    return WorldConfig.scaled(
        size, robots, max_cycles=cycles, energy_start=plenty, energy_cap=plenty
    )


def robot_cycles_per_second(
    size: int,
    robots: int,
    cycles: int,
    policy: Policy = random_actions,
    *,
    observe: bool = False,
    seed: int = 0,
) -> float:
    """Living robot-cycles per second of world step time (``observe``: percepts included)."""
    world = FungusWorld(benchmark_config(size, robots, cycles), seed=seed)
    rng = np.random.default_rng(seed)
    elapsed = 0.0
    robot_cycles = 0
    while not world.done:
        chosen = policy(world, rng)
        living = world.n_robots - int((~world.alive).sum())
        start = perf_counter()
        if isinstance(chosen, np.ndarray):
            world.step_batch(chosen, observe=observe)
        else:
            world.step(chosen, observe=observe)
        elapsed += perf_counter() - start
        robot_cycles += living
    return robot_cycles / elapsed


def default_world_cycles_per_second(cycles: int, mind: str = "reactive", seed: int = 0) -> float:
    """Cycles per second of the default world with one robot run by the standard ``mind``,
    decision included, over as many episodes as it takes to run ``cycles`` cycles."""
    world = FungusWorld(WorldConfig(), seed=seed)
    robot_mind = build_mind(mind, seed=seed)
    done = 0
    start = perf_counter()
    while done < cycles:
        world.reset()
        robot_mind.reset()
        run_minds(world, [robot_mind], cycles - done)
        done += world.cycle
    return done / (perf_counter() - start)


CASES: dict[str, tuple[Policy, bool]] = {
    # step(list of Action) | step_batch(move codes) | step(...) and every robot's Percept
    "step": (random_actions, False),
    "step_batch": (random_moves, False),
    "step+percepts": (random_actions, True),
}


def main(argv: Sequence[str] | None = None) -> dict[str, float]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    console = Console()

    default = default_world_cycles_per_second(max(args.cycles, 1) * 10, seed=args.seed)
    console.print(
        f"default 20x20 world, one reactive robot (decision + step): {default:,.0f} cycles/s"
    )

    results = {
        (size, robots, name): robot_cycles_per_second(
            size, robots, args.cycles, policy, observe=observe, seed=args.seed
        )
        for size in SIZES
        for robots in ROBOTS
        for name, (policy, observe) in CASES.items()
    }
    table = Table(title=f"Classic world step, robot-cycles/s ({args.cycles} cycles per case)")
    table.add_column("grid")
    table.add_column("robots", justify="right")
    for name in CASES:
        table.add_column(name, justify="right")
        table.add_column("ratio", justify="right")
    for size in SIZES:
        for robots in ROBOTS:
            row = [f"{size}x{size}", str(robots)]
            for name in CASES:
                value = results[size, robots, name]
                smallest = results[SIZES[0], ROBOTS[0], name]
                row += [f"{value:,.0f}", f"{value / smallest:.2f}"]
            table.add_row(*row)
    console.print(table)
    console.print(f"ratio: each case / the {SIZES[0]}x{SIZES[0]}, {ROBOTS[0]}-robot case")
    out = {"default_world_reactive_cycles_per_s": default}
    for (size, robots, name), value in results.items():
        out[f"{name}_{size}x{size}_{robots}_robot_cycles_per_s"] = value
    return out


if __name__ == "__main__":
    main()
