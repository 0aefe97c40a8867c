"""``smca run field``: task robots in the agriculture field, talking over the radio."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rich.console import Console
from smca_experiments.formatting import show

from smca.cli.link import ARMS, PRESETS
from smca.cli.shell import WORLDS, InputError, positive_int, save_all, seed
from smca.cli.summary import summary_table
from smca.files import check_distinct_paths, check_output_path

FIELD_ARMS = (*ARMS, "oracle")
"""The field's arms (as fungus_world.field.FIELD_ARMS, written out so that the parser
imports no world): the link's and the oracle."""


def add_parser(worlds: Any) -> None:
    field = worlds.add_parser("field", help=WORLDS["field"])
    field.add_argument(
        "--arm",
        "--learner",
        dest="arm",
        choices=FIELD_ARMS,
        help="what drives the learning layer (power and mobility): a learner, random "
        "choices, full-power (no learning layer), or the oracle (full power's minds, with "
        "the power and repositioning of a policy that knows the channel) (default: madqrl)",
    )
    field.add_argument(
        "--mind",
        choices=("reactive", "deliberative", "learning"),
        help="run minds of this level: reactive or deliberative (full power and no learner), "
        "or learning (default: the arm's)",
    )
    field.add_argument(
        "--preset",
        choices=PRESETS,
        default="paper",
        help="paper: Fig. 1's minds and the paper's learner; tuned: the older minds and our "
        "engineering",
    )
    field.add_argument(
        "--iterations", type=positive_int, default=3, help="episodes; learners persist across them"
    )
    field.add_argument("--slots", type=positive_int, help="slots per iteration (default: config)")
    field.add_argument("--seed", type=seed, default=0, help="seed of the field and the robots")
    field.add_argument(
        "--config", metavar="FILE", help="field config (TOML or JSON) laid over the preset"
    )
    field.add_argument("--json", metavar="FILE", help="also write the summary as JSON")
    field.set_defaults(handler=run_field_scenario)


def run_field_scenario(args: argparse.Namespace, console: Console) -> int:
    from smca_experiments.report import write_json

    from fungus_world.field import FieldConfig, run_field
    from fungus_world.radio.report import headline_first

    if args.arm is not None and args.mind not in (None, "learning"):
        raise InputError(
            f"--arm/--learner: the {args.mind} mind has no learner (it sends at full power); "
            f"use --mind learning, or leave --arm out"
        )
    arm = args.arm or "madqrl"
    if args.json:
        check_output_path(args.json, "JSON summary")
    check_distinct_paths({"--json": args.json}, {"--config": args.config})
    config = FieldConfig.preset_file(args.preset, args.config)
    mind = None if args.mind == "learning" else args.mind
    result = run_field(
        config, arm, mind_level=mind, seed=args.seed, iterations=args.iterations, slots=args.slots
    )
    summary = headline_first(result.summary())
    what = f"{arm}" if mind is None else f"{mind} mind, no learner"
    title = f"field, {what}, preset {args.preset}, seed {args.seed}"
    show(console, summary_table(title, summary))
    if args.json:
        payload = {"world": "field", "preset": args.preset, "summary": summary}
        save_all([(args.json, lambda: write_json(Path(args.json), payload))])
    return 0
