"""``smca run classic``: minds in the classic Fungus World, with summary, trace and live view."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.console import Console
from smca_experiments.formatting import show

from smca.cli.shell import (
    WORLDS,
    InputError,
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
DEFAULT_DELAY = 0.05
DEFAULT_SNAPSHOT_EVERY = 50


def add_parser(worlds: Any) -> None:
    classic = worlds.add_parser("classic", help=WORLDS["classic"])
    classic.add_argument(
        "--mind", choices=LADDER, help=f"which mind each robot runs (default: {DEFAULT_MIND})"
    )
    classic.add_argument(
        "--mind-config", metavar="FILE", help="a mind described in TOML/JSON (instead of --mind)"
    )
    classic.add_argument(
        "--cycles",
        type=positive_int,
        help="cycles to run; the world's max_cycles becomes N, above or below it (default: "
        "the world config's max_cycles, 500 in the default world)",
    )
    classic.add_argument("--seed", type=seed, default=0, help="seed of the world and the minds")
    classic.add_argument(
        "--robots", type=positive_int, help="number of robots (default: the config's)"
    )
    classic.add_argument("--config", metavar="FILE", help="world config (TOML or JSON)")
    classic.add_argument("--live", action="store_true", help="animate the grid in the terminal")
    classic.add_argument(
        "--delay",
        type=positive_float,
        help=f"with --live: seconds between frames in a terminal (default: {DEFAULT_DELAY})",
    )
    classic.add_argument(
        "--every",
        type=positive_int,
        help="with --live or --record: cycles between frames (default: every cycle in a "
        f"terminal and a recording, {DEFAULT_SNAPSHOT_EVERY} for text snapshots when --live "
        "has no terminal)",
    )
    classic.add_argument(
        "--record",
        metavar="FILE",
        help="write the grid the live view draws as an animation: FILE.gif, or FILE.mp4 where "
        "ffmpeg is installed (a frame every --every cycles)",
    )
    classic.add_argument("--trace", action="store_true", help="print each cycle's decision trace")
    classic.add_argument("--json", metavar="FILE", help="also write the summary as JSON")
    classic.add_argument("--load", metavar="FILE", help="start the minds from a checkpoint")
    classic.add_argument("--save", metavar="FILE", help="save what the minds learned")
    classic.set_defaults(handler=run_classic)


def refuse_inert_flags(args: argparse.Namespace) -> None:
    """Refuse flags that only act beside another that is missing (they would be ignored)."""
    if args.every is not None and not (args.live or getattr(args, "record", None)):
        raise InputError("--every sets the cycles between frames of --live or --record; give one")
    if args.delay is not None and not args.live:
        raise InputError("--delay sets the seconds between --live frames; give --live")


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
    if args.cycles is not None and args.cycles != config.max_cycles:
        config = config.updated(max_cycles=args.cycles)  # the run's limit is the world's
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

    refuse_inert_flags(args)
    chosen_mind(args)
    if args.save:
        check_output_path(args.save, "checkpoint")
    if args.json:
        check_output_path(args.json, "JSON summary")
    if args.record:
        check_output_path(args.record, "recording")
    check_distinct_paths(
        {"--save": args.save, "--json": args.json, "--record": args.record},
        {"--config": args.config, "--mind-config": args.mind_config, "--load": args.load},
    )
    config = world_config(args)
    if args.record:
        from fungus_world.classic.recording import check_recording, frame_shape

        frames = config.max_cycles // (args.every or 1) + 2
        check_recording(args.record, frame_shape(config.rows, config.cols), frames)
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
            hooks.append(live_updater(live, args.delay, args.every or 1, config.max_cycles))
        else:
            every = args.every or DEFAULT_SNAPSHOT_EVERY
            hooks.append(text_snapshots(console, world, every, config.max_cycles))
    recording = None
    if args.record:
        from fungus_world.classic.recording import Recording

        recording = Recording(args.record, world)
        hooks.append(frame_recorder(recording, world, args.every or 1, config.max_cycles))
    on_cycle = (lambda *a: [hook(*a) for hook in hooks]) if hooks else None
    started = time.perf_counter()
    try:
        if live is not None:
            with live:
                metrics = run_minds(world, minds, on_cycle=on_cycle)
        else:
            metrics = run_minds(world, minds, on_cycle=on_cycle)
    except AgentError as error:
        partial = getattr(error, "partial_metrics", None)
        if partial is not None:
            title = f"classic / {mind_label(args)} (stopped early)"
            show(console, summary_table(title, partial.summary()))
        raise
    finally:
        if recording is not None and sys.exc_info()[0] is not None:
            recording.discard()  # a run that stopped leaves no half-written video behind
    elapsed = time.perf_counter() - started
    summary = metrics.summary()
    summary["wall_seconds"] = round(elapsed, 3)
    title = f"classic world, {mind_label(args)} mind, seed {args.seed}"
    show(console, summary_table(title, summary))
    payload = {"world": "classic", "mind": mind_label(args), "seed": args.seed}
    writes = []
    if args.save:
        writes.append((args.save, lambda: save_minds(minds, args.save)))
    if args.json:
        writes.append(
            (args.json, lambda: write_json(Path(args.json), {**payload, "summary": summary}))
        )
    if recording is not None:
        writes.append((args.record, recording.save))
    save_all(writes)
    if recording is not None:
        console.print(f"wrote {recording.count} frames to {args.record}", markup=False)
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


def live_updater(live: Any, delay: float | None, every: int, last: int) -> Callable[..., None]:
    """Redraw the live view every ``every`` cycles (and at the last), then wait ``delay``."""
    from fungus_world.classic import render_rich

    delay = DEFAULT_DELAY if delay is None else delay

    def update(world: FungusWorld, minds: Sequence[Mind], result: Any) -> None:
        if not (result.cycle % every == 0 or result.cycle >= last or result.done):
            return
        trace = minds[0].last_trace
        line = None
        if trace is not None and trace.dominant is not None:
            line = str(trace.dominant)
        live.update(render_rich(world, line), refresh=True)
        if delay:
            time.sleep(delay)

    return update


def dominant_line(minds: Sequence[Mind]) -> str | None:
    """What the first robot's dominating agent chose last cycle (the live view's subtitle)."""
    trace = minds[0].last_trace if minds else None
    if trace is None or trace.dominant is None:
        return None
    return str(trace.dominant)


def frame_recorder(
    recording: Any, world: FungusWorld, every: int, last: int
) -> Callable[..., None]:
    """Frames of a ``--record`` run: the world as it starts (captured now), then every
    ``every`` cycles and the last cycle."""

    def capture(world: FungusWorld, minds: Sequence[Mind], result: Any) -> None:
        if result.cycle % every == 0 or result.cycle >= last or result.done:
            recording.capture(world, dominant_line(minds))

    recording.capture(world)
    return capture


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
