"""``smca run classic``: minds in the classic Fungus World, with summary, trace and live view."""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from rich.console import Console

from experiments.report import write_json
from fungus_world.classic import FungusWorld, WorldConfig, render_rich, render_text
from fungus_world.hosting import mind_seeds, run_minds
from smca.checkpoint import load_minds, save_minds
from smca.cli.shell import (
    WORLDS,
    non_negative_int,
    positive_float,
    positive_int,
    summary_table,
)
from smca.core import AgentError, Mind, MindError
from smca.mindconfig import load_mind_spec
from smca.minds import LADDER, build_mind


def add_parser(worlds: Any) -> None:
    classic = worlds.add_parser("classic", help=WORLDS["classic"])
    classic.add_argument(
        "--mind", choices=LADDER, default="reactive", help="which mind each robot runs"
    )
    classic.add_argument(
        "--mind-config", metavar="FILE", help="a mind described in TOML/JSON (instead of --mind)"
    )
    classic.add_argument(
        "--cycles", type=non_negative_int, default=500, help="cycles to run (default 500)"
    )
    classic.add_argument("--seed", type=int, default=0, help="seed of the world and the minds")
    classic.add_argument(
        "--robots", type=positive_int, help="number of robots (default: the config's)"
    )
    classic.add_argument("--config", metavar="FILE", help="world config (TOML or JSON)")
    classic.add_argument("--live", action="store_true", help="animate the grid in the terminal")
    classic.add_argument(
        "--delay", type=positive_float, default=0.05, help="seconds between live frames"
    )
    classic.add_argument(
        "--every",
        type=positive_int,
        default=50,
        help="cycles between text snapshots when --live has no terminal",
    )
    classic.add_argument("--trace", action="store_true", help="print each cycle's decision trace")
    classic.add_argument("--json", metavar="FILE", help="also write the summary as JSON")
    classic.add_argument("--load", metavar="FILE", help="start the minds from a checkpoint")
    classic.add_argument("--save", metavar="FILE", help="save what the minds learned")
    classic.set_defaults(handler=run_classic)


def world_config(args: argparse.Namespace) -> WorldConfig:
    config = WorldConfig.from_file(args.config) if args.config else WorldConfig()
    if args.robots is not None:
        config = config.updated(robots=args.robots)
    return config


def classic_minds(args: argparse.Namespace, robots: int) -> list[Mind]:
    seeds = mind_seeds(args.seed, robots)
    if args.mind_config:
        spec = load_mind_spec(args.mind_config)
        try:
            return [spec.build(seed=seed) for seed in seeds]
        except MindError as error:
            raise MindError(f"{args.mind_config}: {error}") from None
    return [build_mind(args.mind, seed=seed) for seed in seeds]


def mind_label(args: argparse.Namespace) -> str:
    return (
        f"{Path(args.mind_config).stem} (from {args.mind_config})"
        if args.mind_config
        else args.mind
    )


def run_classic(args: argparse.Namespace, console: Console) -> int:
    config = world_config(args)
    world = FungusWorld(config, seed=args.seed)
    minds = classic_minds(args, config.robots)
    if args.load:
        load_minds(minds, args.load)
    hooks: list[Callable[..., None]] = []
    if args.trace:
        hooks.append(trace_printer(console, config.robots))
    live = None
    if args.live:
        if console.is_terminal:
            from rich.live import Live

            live = Live(render_rich(world), console=console, auto_refresh=False)
            hooks.append(live_updater(live, args.delay))
        else:
            hooks.append(text_snapshots(console, args.every))
    on_cycle = (lambda *a: [hook(*a) for hook in hooks]) if hooks else None
    started = time.perf_counter()
    try:
        if live is not None:
            with live:
                metrics = run_minds(world, minds, args.cycles, on_cycle=on_cycle)
        else:
            metrics = run_minds(world, minds, args.cycles, on_cycle=on_cycle)
    except AgentError as error:
        partial = getattr(error, "partial_metrics", None)
        if partial is not None:
            title = f"classic / {mind_label(args)} (stopped early)"
            console.print(summary_table(title, partial.summary()))
        raise
    elapsed = time.perf_counter() - started
    if args.save:
        save_minds(minds, args.save)
    summary = metrics.summary()
    summary["wall_seconds"] = round(elapsed, 3)
    title = f"classic world, {mind_label(args)} mind, seed {args.seed}"
    console.print(summary_table(title, summary))
    if args.json:
        payload = {"world": "classic", "mind": mind_label(args), "seed": args.seed}
        write_json(Path(args.json), {**payload, "summary": summary})
    return 0


def trace_printer(console: Console, robots: int) -> Callable[..., None]:
    def show(world: FungusWorld, minds: Sequence[Mind], result: Any) -> None:
        for robot, mind in enumerate(minds):
            if mind.last_trace is not None and mind.last_trace.cycle == result.cycle - 1:
                prefix = f"robot {robot} " if robots > 1 else ""
                console.print(
                    f"{prefix}{mind.last_trace}", markup=False, highlight=False, soft_wrap=True
                )

    return show


def live_updater(live: Any, delay: float) -> Callable[..., None]:
    def update(world: FungusWorld, minds: Sequence[Mind], result: Any) -> None:
        trace = minds[0].last_trace
        line = None
        if trace is not None and trace.dominant is not None:
            line = str(trace.dominant)
        live.update(render_rich(world, line), refresh=True)
        if delay:
            time.sleep(delay)

    return update


def text_snapshots(console: Console, every: int) -> Callable[..., None]:
    def snapshot(world: FungusWorld, minds: Sequence[Mind], result: Any) -> None:
        if result.cycle % every == 0 or result.done:
            console.print(f"cycle {result.cycle}", markup=False, highlight=False)
            console.print(render_text(world), markup=False, highlight=False)

    return snapshot
