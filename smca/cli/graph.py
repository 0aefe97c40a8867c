"""``smca graph``: the Additive Dominating Structure of a mind as text, DOT or GraphML."""

from __future__ import annotations

import argparse
from typing import Any

from rich.console import Console

from smca.cli.shell import InputError
from smca.core import to_dot, to_graphml, to_text
from smca.files import atomic_write_text, check_distinct_paths, check_output_path
from smca.mindconfig import load_mind_spec
from smca.minds import LADDER, build_mind


def add_parser(commands: Any) -> None:
    graph = commands.add_parser("graph", help="print the dominance structure of a mind")
    graph.add_argument("--mind", choices=LADDER, help=f"a standard mind (default: {LADDER[-1]})")
    graph.add_argument("--mind-config", metavar="FILE", help="a mind described in TOML/JSON")
    graph.add_argument(
        "--format",
        choices=("text", "dot", "graphml"),
        default="text",
        help="text lists each layer's agents in priority order, top layer first",
    )
    graph.add_argument("--out", metavar="FILE", help="write to FILE instead of printing")
    graph.set_defaults(handler=show_graph)


def show_graph(args: argparse.Namespace, console: Console) -> int:
    if args.mind is not None and args.mind_config:
        raise InputError("--mind and --mind-config both choose the mind; give one of them")
    if args.out:
        check_output_path(args.out, "graph")
    check_distinct_paths({"--out": args.out}, {"--mind-config": args.mind_config})
    if args.mind_config:
        spec = load_mind_spec(args.mind_config)
        mind = spec.build()
    else:
        mind = build_mind(args.mind or LADDER[-1])
    if args.format == "text":
        text = to_text(mind.graph)
    elif args.format == "dot":
        text = to_dot(mind.graph, mind.name)
    else:
        text = to_graphml(mind.graph)
    if args.out:
        atomic_write_text(args.out, text + "\n")
        console.print(f"wrote {args.format} of the {mind.name} mind to {args.out}")
    else:
        print(text)
    return 0
