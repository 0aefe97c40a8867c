"""``smca experiment confirm``: the registered claims, run on the seeds kept for confirmation."""

from __future__ import annotations

import argparse
from typing import Any

from rich.console import Console

from smca.cli.shell import InputError, positive_int
from smca.cli.sweep import add_seed_batch_argument
from smca.files import check_input_file, check_output_folder


def add_parser(experiments: Any) -> None:
    confirm = experiments.add_parser(
        "confirm", help="run the registered claims on the confirmation seeds, with verdicts"
    )
    confirm.add_argument(
        "--claims",
        metavar="FILE",
        help="the claims registry (TOML; default: experiments/claims.toml)",
    )
    confirm.add_argument(
        "--only",
        metavar="ID,...",
        help="confirm only these claims (default: every claim whose family is not pending)",
    )
    confirm.add_argument(
        "--out",
        default="runs/confirm",
        help="results folder (resumable; records of a family edited since are refused)",
    )
    confirm.add_argument(
        "--executor", choices=("local", "ray"), default="local", help="a local pool or Ray"
    )
    confirm.add_argument("--address", help="Ray cluster address (default: start a local Ray)")
    confirm.add_argument("--workers", type=positive_int, help="worker processes (default: CPUs)")
    add_seed_batch_argument(
        confirm,
        "seeds of one mind or arm run as one batch (the ladder's, the link's and the field's; "
        "10: the link's cost per seed is lowest at 10-15 and 20 seeds make 2 batches, "
        "EXPERIMENTS.md)",
    )
    confirm.set_defaults(handler=experiment_confirm)


def experiment_confirm(args: argparse.Namespace, console: Console) -> int:
    from smca_experiments.claims import REGISTRY, load_registry
    from smca_experiments.confirm import confirm

    if args.address and args.executor != "ray":
        raise InputError("--address needs --executor ray")
    path = args.claims or str(REGISTRY)
    if args.claims:
        check_input_file(path, "max_config_bytes", "claims registry")
    registry = load_registry(path)
    only = None
    if args.only is not None:
        only = [part.strip() for part in args.only.split(",") if part.strip()]
        if not only:
            raise InputError("--only: name at least one claim id")
        try:
            registry.select(only)
        except ValueError as error:
            raise InputError(str(error)) from None
    out = check_output_folder(args.out, "results")
    summary = confirm(
        out,
        path,
        only,
        executor=args.executor,
        workers=args.workers,
        address=args.address,
        seed_batch=args.seed_batch,
    )
    from smca_experiments.formatting import show

    show(console, claims_table(summary))
    if not summary["registry"]["committed"]:
        console.print("note: the registry was not committed as read; see confirmation.md")
    console.print(f"wrote {out}/confirmation.json, confirmation.md")
    return 0


def claims_table(summary: dict[str, Any]) -> Any:
    """The verdicts in the reports' style: names and numbers never cut (where 80 columns
    cannot hold the row, each claim prints as a block)."""
    from smca_experiments.confirm_report import interval, p_value
    from smca_experiments.formatting import name_column, number_column, table

    claims = table(
        "registered claims on the confirmation seeds",
        "n paired seeds; 95% interval and p by each family's method (confirmation.md); "
        "Holm within each family",
    )
    name_column(claims, "claim")
    name_column(claims, "a - b")
    for header in ("n", "a - b [95% interval]", "p", "p Holm"):
        number_column(claims, header)
    name_column(claims, "verdict")
    for row in summary["claims"]:
        claims.add_row(
            row["id"],
            row["comparison"],
            str(row["n"]),
            interval(row),
            p_value(row["p"]),
            p_value(row["p_holm"]),
            row["verdict"],
        )
    return claims
