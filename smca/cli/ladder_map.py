"""``smca experiment ladder-map``: the six minds over the declared grid of world conditions."""

from __future__ import annotations

import argparse
from typing import Any

from rich.console import Console
from rich.table import Table

from smca.cli.shell import positive_int
from smca.cli.sweep import add_sweep_arguments, check_inputs_apart, sweep_options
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
    ladder_map.add_argument("--out", default="runs/ladder_map", help="results folder (resumable)")
    add_sweep_arguments(ladder_map)
    ladder_map.set_defaults(handler=experiment_ladder_map)


def experiment_ladder_map(args: argparse.Namespace, console: Console) -> int:
    from smca_experiments.ladder_map import GRID, UPPER_LAYERS, load_grid, run_ladder_map, wins
    from smca_experiments.lock import folder_lock

    if args.seeds == 1:
        from smca.cli.shell import InputError

        raise InputError("--seeds: a paired comparison needs at least 2 seeds")
    grid = args.grid or GRID
    load_grid(grid)  # a bad grid is refused before anything is written
    out = check_output_folder(args.out, "results")
    writes = ("ladder_map_runs.jsonl", "ladder_map_runs.jsonl.damaged", "ladder_map.json")
    check_inputs_apart(out, (*writes, "ladder_map.md", "ladder_map.png"), {"--grid": args.grid})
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
        )
    table = Table(
        title=f"paired gain over the mind below, n = {result['seeds']} seeds: "
        "life (cycles) / efficiency; * p < 0.05",
        header_style="bold",
    )
    table.add_column("condition")
    for layer in UPPER_LAYERS:
        table.add_column(layer, justify="right")
    for condition in result["conditions"]:
        cells = []
        for layer in UPPER_LAYERS:
            life = condition["comparisons"][layer]["life_expectancy"]
            eff = condition["comparisons"][layer]["efficiency"]
            cells.append(f"{_mark(life, 1)} / {_mark(eff, 3)}")
        name = condition["name"] + (" (default)" if condition["default"] else "")
        table.add_row(name, *cells)
    console.print(table)
    for layer, where in wins(result).items():
        console.print(f"{layer} wins in: {', '.join(where) if where else 'no condition'}")
    console.print(f"wrote {out}/ladder_map.json, ladder_map.md, ladder_map.png")
    return 0


def _mark(comparison: dict[str, float], digits: int) -> str:
    star = "*" if comparison["p"] < 0.05 else ""
    return f"{comparison['diff']:+.{digits}f}{star}"
