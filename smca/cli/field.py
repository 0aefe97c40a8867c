"""``smca run field``: task robots in the agriculture field, talking over the radio."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.console import Console

from smca.cli.shell import WORLDS, InputError, positive_int, save_all, seed
from smca.cli.summary import summary_table
from smca.files import check_output_path


def add_parser(worlds: Any) -> None:
    field = worlds.add_parser("field", help=WORLDS["field"])
    field.add_argument(
        "--learner",
        choices=("madqrl", "qlearning"),
        help="the learning mind's learner of power and mobility (default: madqrl)",
    )
    field.add_argument(
        "--mind",
        choices=("reactive", "learning"),
        default="learning",
        help="learning, or reactive: full power and no learner",
    )
    field.add_argument(
        "--iterations", type=positive_int, default=3, help="episodes; learners persist across them"
    )
    field.add_argument("--slots", type=positive_int, help="slots per iteration (default: config)")
    field.add_argument("--seed", type=seed, default=0, help="seed of the field and the robots")
    field.add_argument("--config", metavar="FILE", help="field config (TOML or JSON)")
    field.add_argument("--json", metavar="FILE", help="also write the summary as JSON")
    field.set_defaults(handler=run_field_scenario)


def run_field_scenario(args: argparse.Namespace, console: Console) -> int:
    from experiments.report import write_json
    from fungus_world.field import FieldConfig, run_field
    from fungus_world.radio.report import headline_first

    if args.learner is not None and args.mind != "learning":
        raise InputError(
            f"--learner: the {args.mind} mind has no learner (it sends at full power); "
            f"use --mind learning, or leave --learner out"
        )
    learner = args.learner or "madqrl"
    if args.json:
        check_output_path(args.json, "JSON summary")
    config = FieldConfig.from_file(args.config) if args.config else FieldConfig()
    result = run_field(
        config,
        learner_kind=learner,
        mind_level=args.mind,
        seed=args.seed,
        iterations=args.iterations,
        slots=args.slots,
    )
    summary = headline_first(result.summary())
    if args.mind != "learning":
        summary["learner"] = "none"
    what = learner if args.mind == "learning" else "no learner"
    title = f"field, {args.mind} mind, {what}, seed {args.seed}"
    console.print(summary_table(title, summary))
    if args.json:
        save_all(
            [
                (
                    args.json,
                    lambda: write_json(Path(args.json), {"world": "field", "summary": summary}),
                )
            ]
        )
    return 0
