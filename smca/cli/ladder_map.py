"""``smca experiment ladder-map``: the six minds over the declared grid of world conditions."""

from __future__ import annotations

import argparse
from typing import Any

from rich.console import Console
from rich.table import Table
from smca_experiments.formatting import show

from smca.cli.ladder import add_own_mind_arguments, own_mind_inputs, own_minds
from smca.cli.shell import positive_int
from smca.cli.sweep import (
    add_seed_batch_argument,
    add_sweep_arguments,
    check_inputs_apart,
    sweep_options,
)
from smca.files import check_output_folder


def add_parser(experiments: Any) -> None:
    ladder_map = experiments.add_parser(
        "ladder-map", help="the six minds over a declared grid of world conditions"
    )
    ladder_map.add_argument(
        "--grid",
        metavar="FILE",
        help="the grid of conditions (TOML/JSON; default: experiments/ladder_grid.toml)",
    )
    ladder_map.add_argument(
        "--quick", action="store_true", help="every condition, at the grid's small quick size"
    )
    ladder_map.add_argument(
        "--seeds", type=positive_int, help="seeds per mind and condition (default: the grid's)"
    )
    add_own_mind_arguments(ladder_map)
    ladder_map.add_argument(
        "--out", metavar="DIR", default="runs/ladder_map", help="results folder (resumable)"
    )
    add_sweep_arguments(ladder_map)
    add_seed_batch_argument(ladder_map)
    ladder_map.set_defaults(handler=experiment_ladder_map, seed=None)  # the grid's root


def experiment_ladder_map(args: argparse.Namespace, console: Console) -> int:
    from smca_experiments.ladder_map import GRID, load_grid, run_ladder_map, wins
    from smca_experiments.lock import folder_lock

    if args.seeds == 1:
        from smca.cli.shell import InputError

        raise InputError("--seeds: a paired comparison needs at least 2 seeds")
    grid = args.grid or GRID
    load_grid(grid)  # a bad grid is refused before anything is written
    own = own_minds(args)
    out = check_output_folder(args.out, "results")
    writes = ("ladder_map_runs.jsonl", "ladder_map_runs.jsonl.damaged", "ladder_map.json")
    inputs = {"--grid": args.grid, **own_mind_inputs(args)}
    check_inputs_apart(out, (*writes, "ladder_map.md", "ladder_map.png"), inputs)
    options = sweep_options(args)
    with folder_lock(out):  # the sweep and the files after it
        result = run_ladder_map(
            out,
            grid_path=grid,
            quick=args.quick,
            seeds=args.seeds,
            root_seed=options["root_seed"],
            executor=options["executor"],
            workers=options["workers"],
            address=options["address"],
            own_minds=own,
            seed_batch=args.seed_batch,
        )
    for table in gain_tables(result):
        show(console, table)
    if result.get("quick"):
        from smca_experiments.formatting import QUICK_NOTE

        console.print(f"{QUICK_NOTE}; no layer is said to win anywhere")
    else:
        for layer, where in wins(result).items():
            console.print(f"{layer} wins in: {', '.join(where) if where else 'no condition'}")
    console.print(f"wrote {out}/ladder_map.json, ladder_map.md, ladder_map.png")
    return 0


def gain_tables(result: dict[str, Any]) -> list[Table]:
    """One table per metric: rows the conditions, columns each layer's paired gain over
    the mind below (the intervals are in ladder_map.md)."""
    from smca_experiments.formatting import (
        QUICK_NOTE,
        name_column,
        number,
        number_column,
        significance_note,
        significant,
        table,
    )
    from smca_experiments.ladder_map_report import UPPER_LAYERS, condition_label

    quick = bool(result.get("quick"))
    tables = []
    for metric, unit in (("life_expectancy", "cycles"), ("efficiency", "collected / available")):
        title = (
            f"{metric.replace('_', ' ')} ({unit}): paired gain of each layer over the mind below"
        )
        caption = (
            f"n = {result['seeds']} seeds, the same for every mind and condition; mean paired "
            "difference (95% paired Student-t intervals and the paired t-test, one method for "
            "both metrics, in ladder_map.md); " + _marks(result, quick, significance_note)
        )
        out = table(f"{QUICK_NOTE.split(':')[0].upper()}: {title}" if quick else title, caption)
        name_column(out, "condition")
        own = list(result.get("own_minds") or {})
        for layer in UPPER_LAYERS:
            number_column(out, layer)
        for label in own:
            number_column(out, f"{label}\n- {result['own_minds'][label]['against']}")
        for condition in result["conditions"]:
            cells = []
            found = [condition["comparisons"][layer][metric] for layer in UPPER_LAYERS]
            found += [condition["own_comparisons"][label][metric] for label in own]
            for c in found:
                cells.append(
                    number(c["diff"], sign=True) + ("*" if significant(c, quick=quick) else "")
                )
            # robustness checks are named in the caption: the table keeps 80 columns
            out.add_row(condition_label({**condition, "robustness_of": None}), *cells)
        tables.append(out)
    return tables


def _marks(result: dict[str, Any], quick: bool, note: Any) -> str:
    """What a star means: Holm's p over the map's family where the map was corrected
    (the robustness checks (R) a family of their own, BH q beside in ladder_map.json)."""
    families = result.get("families")
    if quick or not families:
        return note(quick)
    checks = [
        f"{c['name']} of {c['robustness_of']}"
        for c in result["conditions"]
        if c.get("robustness_of")
    ]
    robustness = f" ({', '.join(checks)})" if checks else ""
    text = (
        f"* Holm's p < 0.05 over the map's family ({families['primary']['tests']} tests; "
        f"the robustness checks{robustness}: {families['robustness']['tests']} tests of "
        "their own; BH q in ladder_map.json)"
    )
    if result.get("own_minds"):
        text += "; own minds: * p < 0.05, outside the family, uncorrected"
    return text
