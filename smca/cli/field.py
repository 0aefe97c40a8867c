"""``smca run field``: task robots in the agriculture field, talking over the radio."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.console import Console

from experiments.report import write_json
from fungus_world.radio.report import headline_first
from smca.cli.shell import WORLDS, positive_int, summary_table


def add_parser(worlds: Any) -> None:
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
