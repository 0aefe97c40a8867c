"""``smca run classic``: minds in the classic Fungus World, with summary, trace and live view."""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.console import Console

from smca.cli.shell import (
    WORLDS,
    InputError,
    non_negative_int,
    positive_float,
    positive_int,
    save_all,
    seed,
)
from smca.cli.summary import summary_table
from smca.core import AgentError, Mind, MindError
from smca.core.agent import check_kind_names
from smca.core.errors import printable
from smca.files import check_distinct_paths, check_output_path
from smca.mindconfig import check_agent_types, load_mind_spec
from smca.minds import LADDER, build_mind

if TYPE_CHECKING:
    from fungus_world.classic import FungusWorld, WorldConfig


DEFAULT_MIND = "reactive"


def add_parser(worlds: Any) -> None:
    classic = worlds.add_parser("classic", help=WORLDS["classic"])
    classic.add_argument(
        "--mind", choices=LADDER, help=f"which mind each robot runs (default: {DEFAULT_MIND})"
    )
    classic.add_argument(
        "--mind-config", metavar="FILE", help="a mind described in TOML/JSON (instead of --mind)"
    )
    classic.add_argument("--cycles", type=non_negative_int, default=500, help="cycles to run")
    classic.add_argument("--seed", type=seed, default=0, help="seed of the world and the minds")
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


def chosen_mind(args: argparse.Namespace) -> None:
    """Refuse ``--mind`` beside ``--mind-config`` (one would be ignored); fill the default."""
    if args.mind is not None and args.mind_config:
        raise InputError("--mind and --mind-config both choose the mind; give one of them")
    if args.mind is None and not args.mind_config:
        args.mind = DEFAULT_MIND


def world_config(args: argparse.Namespace) -> WorldConfig:
    from fungus_world.classic import WorldConfig

    config = WorldConfig.from_file(args.config) if args.config else WorldConfig()
    if args.robots is not None:
        config = config.updated(robots=args.robots)
    return config


def classic_minds(args: argparse.Namespace, robots: int) -> list[Mind]:
    from fungus_world.hosting import mind_seeds

    seeds = mind_seeds(args.seed, robots)
    if args.mind_config:
        spec = load_mind_spec(args.mind_config)
        try:
            check_agent_types(spec)  # every agent class found before anything is built
            return [spec.build(seed=seed) for seed in seeds]
        except MindError as error:
            raise MindError(f"{args.mind_config}: {error}") from None
    return [build_mind(args.mind, seed=seed) for seed in seeds]


def mind_label(args: argparse.Namespace) -> str:
    return (
        printable(f"{Path(args.mind_config).stem} (from {args.mind_config})")
        if args.mind_config
        else args.mind
    )


def run_classic(args: argparse.Namespace, console: Console) -> int:
    from smca_experiments.report import write_json

    from fungus_world.classic import FungusWorld, render_rich
    from fungus_world.hosting import run_minds
    from smca.checkpoint import load_minds, save_minds

    chosen_mind(args)
    if args.save:
        check_output_path(args.save, "checkpoint")
    if args.json:
        check_output_path(args.json, "JSON summary")
    check_distinct_paths(
        {"--save": args.save, "--json": args.json},
        {"--config": args.config, "--mind-config": args.mind_config, "--load": args.load},
    )
    config = world_config(args)
    minds = classic_minds(args, config.robots)
    if args.load:
        load_minds(minds, args.load)
    world = FungusWorld(config, seed=args.seed)
    try:
        check_kind_names(minds[0].agents(), world.legend)
    except MindError as error:
        raise MindError(f"{args.mind_config or args.mind}: {error}") from None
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
            hooks.append(text_snapshots(console, world, args.every, args.cycles))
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
    summary = metrics.summary()
    summary["wall_seconds"] = round(elapsed, 3)
    title = f"classic world, {mind_label(args)} mind, seed {args.seed}"
    console.print(summary_table(title, summary))
    payload = {"world": "classic", "mind": mind_label(args), "seed": args.seed}
    writes = []
    if args.save:
        writes.append((args.save, lambda: save_minds(minds, args.save)))
    if args.json:
        writes.append(
            (args.json, lambda: write_json(Path(args.json), {**payload, "summary": summary}))
        )
    save_all(writes)
    return 0


def trace_printer(console: Console, robots: int) -> Callable[..., None]:
    def show(world: FungusWorld, minds: Sequence[Mind], result: Any) -> None:
        for robot, mind in enumerate(minds):
            if mind.last_trace is not None and mind.last_trace.cycle == result.cycle - 1:
                prefix = f"robot {robot} " if robots > 1 else ""
                console.print(
                    "\n".join(map(printable, f"{prefix}{mind.last_trace}".split("\n"))),
                    markup=False,
                    highlight=False,
                    soft_wrap=True,
                )

    return show


def live_updater(live: Any, delay: float) -> Callable[..., None]:
    from fungus_world.classic import render_rich

    def update(world: FungusWorld, minds: Sequence[Mind], result: Any) -> None:
        trace = minds[0].last_trace
        line = None
        if trace is not None and trace.dominant is not None:
            line = str(trace.dominant)
        live.update(render_rich(world, line), refresh=True)
        if delay:
            time.sleep(delay)

    return update


def text_snapshots(
    console: Console, world: FungusWorld, every: int, last: int
) -> Callable[..., None]:
    """Plain-text grids for a ``--live`` run without a terminal: the world as it starts
    (drawn now), then every ``every`` cycles and the last cycle."""
    from fungus_world.classic import render_text

    def draw(cycle: int) -> None:
        console.print(f"cycle {cycle}", markup=False, highlight=False)
        console.print(render_text(world), markup=False, highlight=False)

    def snapshot(world: FungusWorld, minds: Sequence[Mind], result: Any) -> None:
        if result.cycle % every == 0 or result.cycle >= last or result.done:
            draw(result.cycle)

    draw(world.cycle)
    return snapshot
