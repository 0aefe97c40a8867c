"""The ``smca`` command: the application shell that composes minds, worlds and experiments.

This is the one module of ``smca`` that imports ``fungus_world`` and ``experiments``.
Every bad input ends in one line on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from rich.console import Console
from rich.table import Table

from experiments.report import atomic_write_text, write_json
from fungus_world.classic import FungusWorld, WorldConfig, render_rich, render_text
from fungus_world.errors import ConfigError
from fungus_world.hosting import mind_seeds, run_minds
from fungus_world.radio.report import headline_first
from smca.checkpoint import load_minds, save_minds
from smca.core import LEVELS, AgentError, Mind, MindError, SmcaError, to_dot, to_graphml, to_text
from smca.mindconfig import load_mind_spec
from smca.minds import LADDER, build_mind

WORLDS = {
    "classic": "the classic Fungus World: fungus, ores, medicine and blocks on a grid",
    "link": "the paper's robots A and B: A picks transmit power, B moves for a better link",
    "field": "the agriculture field: task robots plough, level, manure, sow over the radio",
}

EXIT_BAD_INPUT = 2


class InputError(Exception):
    """A command-line input the shell refuses, with the one line that says why."""


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump) and exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def non_negative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must not be negative, got {value}")
    return value


def positive_int(text: str) -> int:
    value = non_negative_int(text)
    if value == 0:
        raise argparse.ArgumentTypeError("must be at least 1, got 0")
    return value


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"must not be negative, got {text}")
    return value


# -- smca run classic -------------------------------------------------------------------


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


def summary_table(title: str, summary: dict[str, Any]) -> Table:
    table = Table(title=title, show_header=True, header_style="bold")
    table.add_column("metric")
    table.add_column("value", justify="right")
    for key, value in summary.items():
        text = f"{value:.3f}" if isinstance(value, float) and not value.is_integer() else str(value)
        table.add_row(key.replace("_", " "), text)
    return table


# -- smca run link ------------------------------------------------------------------------


def run_link_scenario(args: argparse.Namespace, console: Console) -> int:
    from fungus_world.link import LinkConfig, run_link

    config = LinkConfig.from_file(args.config) if args.config else LinkConfig()
    if args.slots is not None:
        config = config.model_copy(update={"slots": args.slots})
    policy = "random" if args.learner == "random" else "learn"
    kind = "madqrl" if args.learner == "random" else args.learner
    result = run_link(config, kind, seed=args.seed, iterations=args.iterations, policy=policy)
    summary = headline_first(result.summary())
    title = f"link scenario, {args.learner}, seed {args.seed}, {args.iterations} iteration(s)"
    console.print(summary_table(title, summary))
    if args.json:
        write_json(Path(args.json), {"world": "link", "summary": summary})
    return 0


# -- smca run field -----------------------------------------------------------------------


def run_field_scenario(args: argparse.Namespace, console: Console) -> int:
    from fungus_world.field import FieldConfig, run_field

    config = FieldConfig.from_file(args.config) if args.config else FieldConfig()
    result = run_field(
        config,
        learner_kind=args.learner,
        mind_level=args.mind,
        seed=args.seed,
        iterations=args.iterations,
        slots=args.slots,
    )
    summary = headline_first(result.summary())
    title = f"field, {args.mind} mind, {args.learner}, seed {args.seed}"
    console.print(summary_table(title, summary))
    if args.json:
        write_json(Path(args.json), {"world": "field", "summary": summary})
    return 0


# -- smca list --------------------------------------------------------------------------


def list_everything(args: argparse.Namespace, console: Console) -> int:
    worlds = Table(title="worlds")
    worlds.add_column("world")
    worlds.add_column("what it is")
    for name, text in WORLDS.items():
        worlds.add_row(name, text)
    console.print(worlds)

    minds = Table(title="minds (each holds every layer below it)")
    minds.add_column("mind")
    minds.add_column("layers")
    for name in LADDER:
        minds.add_row(name, " + ".join(build_mind(name).levels))
    console.print(minds)

    full = build_mind(LADDER[-1])
    agents = Table(title="layers and their agents")
    agents.add_column("layer")
    agents.add_column("agent")
    agents.add_column("class")
    agents.add_column("what it does")
    for level in LEVELS:
        if level not in full.levels:
            agents.add_row(level, "-", "-", "not built yet")
            continue
        for agent in full.layer(level):
            agents.add_row(level, agent.name, type(agent).__name__, agent.describe())
    console.print(agents)
    return 0


# -- smca experiment ----------------------------------------------------------------------


def sweep_options(args: argparse.Namespace) -> dict[str, Any]:
    if args.address and args.executor != "ray":
        raise InputError("--address needs --executor ray")
    return {
        "executor": args.executor,
        "workers": args.workers,
        "address": args.address,
        "root_seed": args.seed,
    }


def experiment_ladder(args: argparse.Namespace, console: Console) -> int:
    from experiments.ladder import MEASURES, run_ladder
    from experiments.report import summary_table as interval_table

    out = Path(args.out)
    result = run_ladder(
        out,
        seeds=args.seeds,
        cycles=args.cycles,
        train_episodes=args.train_episodes,
        **sweep_options(args),
    )
    title = f"SMCA ladder, classic world: mean [95% interval] over {args.seeds} seeds"
    console.print(interval_table(title, "mind", result["minds"], MEASURES))
    console.print(f"wrote {out}/ladder_summary.csv, ladder_summary.json, ladder.png")
    return 0


def experiment_paper(args: argparse.Namespace, console: Console) -> int:
    from experiments.paper import LABELS, LEARNERS, METRICS, PAPER_CLAIMS, run_paper

    try:
        iterations = sorted({int(k) for k in args.iterations.split(",") if k.strip()})
    except ValueError:
        raise InputError(
            f"--iterations: expected numbers like 25,50,75,100, got {args.iterations!r}"
        ) from None
    if not iterations or iterations[0] < 1:
        raise InputError("--iterations: every iteration must be at least 1")
    seeds, slots = args.seeds, args.slots
    if args.quick:
        seeds = min(seeds, 2) if args.seeds_given is None else seeds
        slots = min(slots, 10)
        iterations = [max(1, k // 10) for k in iterations]
    out = Path(args.out)
    result = run_paper(out, seeds=seeds, iterations=iterations, slots=slots, **sweep_options(args))
    table = Table(
        title=f"MADQRL-SMCA vs Q-Learning-SMCA: {seeds} seeds, {slots} slots/iteration",
        header_style="bold",
    )
    table.add_column("metric")
    table.add_column("iteration", justify="right")
    for learner in LEARNERS:
        table.add_column(LABELS[learner], justify="right")
    table.add_column("ours", justify="right")
    table.add_column("paper", justify="right")
    for metric, label, _ in METRICS:
        for k in [str(k) for k in iterations] + ["average"]:
            row = [label if k == str(iterations[0]) else "", k]
            for learner in LEARNERS:
                value = result["stats"][learner][metric].get(k)
                row.append("" if value is None else f"{value['mean']:.4g}")
            gain = result["improvement"][metric][k]
            claim = PAPER_CLAIMS[metric].get(int(k) if k != "average" else "average")
            row += [f"{gain:+.1f}%", "-" if claim is None else f"+{claim:.2f}%"]
            table.add_row(*row)
    console.print(table)
    console.print(
        f"wrote {out}/paper_report.md, paper_summary.json and fig2-4 PNGs "
        f"in {result['wall_seconds']:.0f} s"
    )
    return 0


# -- smca graph -------------------------------------------------------------------------


def show_graph(args: argparse.Namespace, console: Console) -> int:
    if args.mind_config:
        spec = load_mind_spec(args.mind_config)
        mind = spec.build()
    else:
        mind = build_mind(args.mind)
    if args.format == "text":
        text = to_text(mind.graph)
    elif args.format == "dot":
        text = to_dot(mind.graph, mind.name)
    else:
        text = to_graphml(mind.graph)
    if args.out:
        atomic_write_text(Path(args.out), text + "\n")
        console.print(f"wrote {args.format} of the {mind.name} mind to {args.out}")
    else:
        print(text)
    return 0


# -- the parser -------------------------------------------------------------------------


def build_parser() -> Parser:
    parser = Parser(
        prog="smca",
        description="Society of Mind Cognitive Architecture: run minds in Fungus World.",
    )
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    commands.required = True

    run = commands.add_parser("run", help="run a world with a mind")
    worlds = run.add_subparsers(dest="world", metavar="WORLD", parser_class=Parser)
    worlds.required = True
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

    experiment = commands.add_parser("experiment", help="run a reproducible sweep of seeds")
    experiments = experiment.add_subparsers(
        dest="experiment", metavar="EXPERIMENT", parser_class=Parser
    )
    experiments.required = True
    ladder = experiments.add_parser("ladder", help="the six cumulative minds in the classic world")
    ladder.add_argument(
        "--seeds", type=positive_int, default=30, help="seeds per mind (default 30)"
    )
    ladder.add_argument("--cycles", type=positive_int, default=500, help="cycles per run")
    ladder.add_argument(
        "--train-episodes",
        type=non_negative_int,
        default=20,
        help="lives each mind lives before the measured one (default 20)",
    )
    ladder.add_argument("--out", default="runs/ladder", help="results folder (resumable)")
    add_sweep_arguments(ladder)
    ladder.set_defaults(handler=experiment_ladder)

    paper = experiments.add_parser("paper", help="MADQRL vs Q-learning in the field (the paper)")
    paper.add_argument("--seeds", type=positive_int, default=10, help="seeds per learner")
    paper.add_argument(
        "--iterations",
        default="25,50,75,100",
        help="iterations to report, comma separated (default 25,50,75,100)",
    )
    paper.add_argument("--slots", type=positive_int, default=50, help="slots per iteration")
    paper.add_argument("--out", default="runs/paper", help="results folder (resumable)")
    paper.add_argument(
        "--quick",
        action="store_true",
        help="a one-minute version: 2 seeds, 10 slots, a tenth of the iterations",
    )
    add_sweep_arguments(paper)
    paper.set_defaults(handler=experiment_paper, seeds_given=None)

    graph = commands.add_parser("graph", help="print the dominance structure of a mind")
    graph.add_argument("--mind", choices=LADDER, default=LADDER[-1], help="a standard mind")
    graph.add_argument("--mind-config", metavar="FILE", help="a mind described in TOML/JSON")
    graph.add_argument("--format", choices=("text", "dot", "graphml"), default="text")
    graph.add_argument("--out", metavar="FILE", help="write to FILE instead of printing")
    graph.set_defaults(handler=show_graph)

    link = worlds.add_parser("link", help=WORLDS["link"])
    link.add_argument(
        "--learner",
        choices=("madqrl", "qlearning", "random"),
        default="madqrl",
        help="what controls A's power and B's moves (random: no learning)",
    )
    link.add_argument(
        "--iterations",
        type=positive_int,
        default=5,
        help="episodes of --slots slots; learners persist across them",
    )
    link.add_argument("--slots", type=positive_int, help="slots per iteration (default: config)")
    link.add_argument("--seed", type=int, default=0)
    link.add_argument("--config", metavar="FILE", help="link scenario config (TOML or JSON)")
    link.add_argument("--json", metavar="FILE", help="also write the summary as JSON")
    link.set_defaults(handler=run_link_scenario)

    field = worlds.add_parser("field", help=WORLDS["field"])
    field.add_argument(
        "--learner",
        choices=("madqrl", "qlearning"),
        default="madqrl",
        help="the learning layer's learner (power and mobility)",
    )
    field.add_argument(
        "--mind",
        choices=("reactive", "learning"),
        default="learning",
        help="reactive: fixed full power, no learning",
    )
    field.add_argument(
        "--iterations", type=positive_int, default=3, help="episodes; learners persist across them"
    )
    field.add_argument("--slots", type=positive_int, help="slots per iteration (default: config)")
    field.add_argument("--seed", type=int, default=0)
    field.add_argument("--config", metavar="FILE", help="field config (TOML or JSON)")
    field.add_argument("--json", metavar="FILE", help="also write the summary as JSON")
    field.set_defaults(handler=run_field_scenario)

    lister = commands.add_parser("list", help="list worlds, minds, layers and agents")
    lister.set_defaults(handler=list_everything)
    return parser


def add_sweep_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=int, default=0, help="root seed the run seeds split from")
    parser.add_argument(
        "--executor",
        choices=("local", "ray"),
        default="local",
        help="a local process pool (default) or Ray",
    )
    parser.add_argument("--address", help="Ray cluster address (default: start a local Ray)")
    parser.add_argument("--workers", type=positive_int, help="worker processes (default: CPUs)")


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    console = Console()
    try:
        return args.handler(args, console)
    except (ConfigError, SmcaError, InputError, ImportError) as error:
        console.file.flush()
        print(f"smca: error: {' '.join(str(error).split())}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except RuntimeError as error:
        if type(error).__name__ != "SweepError":
            raise
        print(f"smca: {' '.join(str(error).split())}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("smca: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
