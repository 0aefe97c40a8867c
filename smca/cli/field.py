"""``smca run field``: task robots in the agriculture field, talking over the radio."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.console import Console

from experiments.report import write_json
from fungus_world.radio.report import headline_first
from smca.cli.link import ARMS, PRESETS
from smca.cli.shell import WORLDS, positive_int, summary_table


def add_parser(worlds: Any) -> None:
    field = worlds.add_parser("field", help=WORLDS["field"])
    field.add_argument(
        "--arm",
        "--learner",
        dest="arm",
        choices=ARMS,
        default="madqrl",
        help="what drives the learning layer (power and mobility): a learner, random "
        "choices, or full-power (no learning layer); default madqrl",
    )
    field.add_argument(
        "--mind",
        choices=("reactive", "deliberative", "learning"),
        help="run minds of this level instead (reactive, deliberative: full power, no "
        "learning); default: the arm's",
    )
    field.add_argument(
        "--preset",
        choices=PRESETS,
        default="paper",
        help="paper: Fig. 1's minds and the paper's learner (default); tuned: the older "
        "minds and our engineering",
    )
    field.add_argument(
        "--iterations", type=positive_int, default=3, help="episodes; learners persist across them"
    )
    field.add_argument("--slots", type=positive_int, help="slots per iteration (default: config)")
    field.add_argument("--seed", type=int, default=0)
    field.add_argument(
        "--config", metavar="FILE", help="field config (TOML or JSON) laid over the preset"
    )
    field.add_argument("--json", metavar="FILE", help="also write the summary as JSON")
    field.set_defaults(handler=run_field_scenario)


def run_field_scenario(args: argparse.Namespace, console: Console) -> int:
    from fungus_world.field import FieldConfig, run_field

    config = FieldConfig.preset_file(args.preset, args.config)
    result = run_field(
        config,
        args.arm,
        mind_level=args.mind,
        seed=args.seed,
        iterations=args.iterations,
        slots=args.slots,
    )
    summary = headline_first(result.summary())
    what = args.arm if args.mind is None else f"{args.mind} minds"
    title = f"field, {what}, preset {args.preset}, seed {args.seed}"
    console.print(summary_table(title, summary))
    if args.json:
        write_json(Path(args.json), {"world": "field", "preset": args.preset, "summary": summary})
    return 0
