"""``smca run link``: the paper's two robots, A choosing transmit power and B moving."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.console import Console
from smca_experiments.formatting import show

from smca.cli.shell import WORLDS, positive_int, save_all, seed
from smca.cli.summary import summary_table
from smca.files import check_distinct_paths, check_output_path

ARMS = ("madqrl", "qlearning", "qlearning-compact", "full-power", "random")
LINK_ARMS = (*ARMS, "oracle")
"""The link's arms (fungus_world.link.ARMS), named here so that --help imports nothing."""
PRESETS = ("paper", "tuned")


def add_parser(worlds: Any) -> None:
    link = worlds.add_parser("link", help=WORLDS["link"])
    link.add_argument(
        "--arm",
        "--learner",
        dest="arm",
        choices=LINK_ARMS,
        default="madqrl",
        help="what controls A's power and B's moves: a learner (qlearning: the paper's "
        "table over the state sequence; qlearning-compact: a table over the current "
        "reading), no learner (full-power; random learns nothing) or the oracle (knows "
        "the true channel: the headroom)",
    )
    link.add_argument(
        "--preset",
        choices=PRESETS,
        default="paper",
        help="paper: the paper's learner and power levels; tuned: our engineering",
    )
    link.add_argument(
        "--iterations",
        type=positive_int,
        default=5,
        help="episodes of --slots slots; learners persist across them",
    )
    link.add_argument("--slots", type=positive_int, help="slots per iteration (default: config)")
    link.add_argument("--seed", type=seed, default=0, help="seed of the channel and the learners")
    link.add_argument(
        "--config", metavar="FILE", help="link config (TOML or JSON) laid over the preset"
    )
    link.add_argument("--json", metavar="FILE", help="also write the summary as JSON")
    link.set_defaults(handler=run_link_scenario)


def run_link_scenario(args: argparse.Namespace, console: Console) -> int:
    from smca_experiments.report import write_json

    from fungus_world.link import LinkConfig, run_link
    from fungus_world.radio.report import headline_first

    if args.json:
        check_output_path(args.json, "JSON summary")
    check_distinct_paths({"--json": args.json}, {"--config": args.config})
    config = LinkConfig.preset_file(args.preset, args.config)
    if args.slots is not None:
        config = config.model_copy(update={"slots": args.slots})
    result = run_link(config, args.arm, seed=args.seed, iterations=args.iterations)
    summary = headline_first(result.summary())
    title = (
        f"link scenario, {args.arm}, preset {args.preset}, seed {args.seed}, "
        f"{args.iterations} iteration(s)"
    )
    show(console, summary_table(title, summary))
    if args.json:
        payload = {"world": "link", "preset": args.preset, "summary": summary}
        save_all([(args.json, lambda: write_json(Path(args.json), payload))])
    return 0
