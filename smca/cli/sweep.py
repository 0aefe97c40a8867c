"""Options every ``smca experiment`` sweep takes: root seed, executor, Ray address, workers."""

from __future__ import annotations

import argparse
from typing import Any

from smca.cli.shell import InputError, positive_int, seed


def add_sweep_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=seed, default=0, help="root seed the run seeds split from")
    parser.add_argument(
        "--executor",
        choices=("local", "ray"),
        default="local",
        help="a local process pool (default) or Ray",
    )
    parser.add_argument("--address", help="Ray cluster address (default: start a local Ray)")
    parser.add_argument("--workers", type=positive_int, help="worker processes (default: CPUs)")


CLASSIC_SEED_BATCH = "seeds of one mind run as one batch of worlds"
CLASSIC_SEED_BATCH_NOTE = (
    ", measured: the smallest batch at which the ladder map's CPU per run levels off, "
    "about 0.8 of one seed at a time"
)


def add_seed_batch_argument(
    parser: argparse.ArgumentParser, what: str = CLASSIC_SEED_BATCH
) -> None:
    """``--seed-batch K``, for the sweeps whose runs batch seeds (``what`` says how)."""
    from smca_experiments.specs import SEED_BATCH

    note = CLASSIC_SEED_BATCH_NOTE if what == CLASSIC_SEED_BATCH else ""
    parser.add_argument(
        "--seed-batch",
        type=positive_int,
        default=SEED_BATCH,
        metavar="K",
        help=f"{what} (default {SEED_BATCH}{note}; 1: one at a time); the records are the "
        "same either way, so a sweep resumes under any K",
    )


def check_inputs_apart(out: Any, writes: tuple[str, ...], inputs: dict[str, Any]) -> None:
    """Refuse an input file that is one the sweep writes into its results folder
    (``--world out/ladder_summary.json``), before anything is written."""
    from pathlib import Path

    from smca.files import check_distinct_paths

    names = (*writes, ".smca-sweep.lock")
    outputs = {f"--out (its {name})": Path(out) / name for name in names}
    check_distinct_paths(outputs, inputs)


def sweep_options(args: argparse.Namespace) -> dict[str, Any]:
    if args.address and args.executor != "ray":
        raise InputError("--address needs --executor ray")
    if args.seed is not None:
        from smca_experiments.claims import check_development_root

        check_development_root(args.seed)
    return {
        "executor": args.executor,
        "workers": args.workers,
        "address": args.address,
        "root_seed": args.seed,
    }
