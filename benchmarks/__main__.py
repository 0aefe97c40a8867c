"""All benchmarks in one run: ``python -m benchmarks [--quick] [--json FILE]``.

Each figure is a ratio against a baseline measured in the same run, back to back:
the start-up of the ``smca`` command against importing its core libraries, the world
step's growth with grid and robots, MADQRL's slot against a plain torch loop
and the tabular learner against a plain numpy loop, the classic world against idiomatic
Mesa 3, MADQRL training against Stable-Baselines3 DQN, and the paper experiment's wall
time per seed. Benchmarks whose optional baseline is not installed are skipped with a
note (``pip install smca[bench]``).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from rich.console import Console
from rich.table import Table

from benchmarks.output import json_target, write_json


def _quietly(main: Callable[[list[str]], dict], argv: list[str]) -> dict:
    with contextlib.redirect_stdout(io.StringIO()):
        return main(argv)


def world_step(quick: bool) -> dict[str, float]:
    from benchmarks.world_step import main

    return _quietly(main, ["--cycles", "50" if quick else "200"])


def learner_slot(quick: bool) -> dict[str, float]:
    from benchmarks.learner_slot import main

    return _quietly(main, ["--rounds", "5" if quick else "21"])


def vs_mesa(quick: bool) -> dict[str, float]:
    from benchmarks.vs_mesa import main

    return _quietly(main, ["--rounds", "1" if quick else "3"])


def vs_sb3(quick: bool) -> dict[str, float]:
    from benchmarks.vs_sb3 import main

    return _quietly(
        main, ["--slots", "400" if quick else "1500", "--rounds", "1" if quick else "3"]
    )


def paper_seed(quick: bool) -> dict[str, float]:
    """Wall time of one seed of the paper experiment (the field), per arm (the defaults)."""
    from smca_experiments.paper import paper_specs, run_one
    from smca_experiments.paper_config import PaperExperiment

    iterations = [2, 5] if quick else [25, 50, 75, 100]
    out: dict[str, float] = {}
    for spec in paper_specs(PaperExperiment(seeds=1, iterations=iterations)):
        started = time.perf_counter()
        run_one(spec)
        out[f"paper_seed_seconds_{spec.config['arm']}"] = time.perf_counter() - started
    out["paper_seed_seconds_total"] = sum(out.values())
    return out


def startup(quick: bool) -> dict[str, float]:
    from benchmarks.startup import main

    return _quietly(main, ["--rounds", "3" if quick else "7"])


BENCHMARKS: dict[str, Callable[[bool], dict[str, float]]] = {
    "startup": startup,
    "world_step": world_step,
    "learner_slot": learner_slot,
    "vs_mesa": vs_mesa,
    "vs_sb3": vs_sb3,
    "paper_seed": paper_seed,
}


def _flat(values: dict, prefix: str = "") -> list[tuple[str, object]]:
    rows: list[tuple[str, object]] = []
    for key, value in values.items():
        if isinstance(value, dict):
            rows += _flat(value, f"{prefix}{key}.")
        else:
            rows.append((f"{prefix}{key}", value))
    return rows


def _text(value: object) -> str:
    """A table cell: numbers to three decimals, a list of rounds as its range."""
    if isinstance(value, bool) or value is None:
        return str(value)
    if isinstance(value, int | float):
        return f"{value:,.3f}"
    if isinstance(value, list) and value and all(isinstance(v, int | float) for v in value):
        return f"{min(value):,.3f} to {max(value):,.3f} ({len(value)} rounds)"
    return str(value)


def main(argv: Sequence[str] | None = None) -> dict[str, dict[str, float]]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer rounds, for a smoke run")
    parser.add_argument("--only", nargs="*", choices=list(BENCHMARKS), help="run only these")
    parser.add_argument("--json", type=Path, default=Path("benchmarks.json"))
    args = parser.parse_args(argv)
    args.json = json_target(parser, args.json)
    console = Console()
    results: dict[str, dict[str, float]] = {}
    for name, run in BENCHMARKS.items():
        if args.only and name not in args.only:
            continue
        console.print(f"running {name} ...")
        try:
            results[name] = run(args.quick)
        except (ImportError, SystemExit) as error:
            results[name] = {"skipped": str(error)}
    table = Table(title="smca benchmarks (ratios measured in this run)", header_style="bold")
    table.add_column("benchmark")
    table.add_column("figure")
    table.add_column("value", justify="right")
    for name, values in results.items():
        for key, value in _flat(values):
            table.add_row(name, key, _text(value))
    console.print(table)
    write_json(args.json, results)
    console.print(f"wrote {args.json}")
    return results


if __name__ == "__main__":
    main()
