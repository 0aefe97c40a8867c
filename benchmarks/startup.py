"""Start-up of the ``smca`` command: ``smca --help`` against a bare import of numpy,
pydantic, networkx and rich (the core libraries every command needs), and of torch for
scale, each in a fresh process, the arms interleaved round by round.

Wall time includes interpreter start; CPU time is the child's user + system seconds.

    python -m benchmarks.startup [--rounds 7]
"""

from __future__ import annotations

import argparse
import resource
import statistics
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from rich.console import Console
from rich.table import Table

CORE = "import numpy, pydantic, networkx, rich"


def smca_script() -> list[str]:
    """The installed console script beside this interpreter (what a user runs)."""
    beside = Path(sys.executable).with_name("smca")
    if beside.exists():
        return [str(beside)]
    return [sys.executable, "-m", "smca"]


def arms() -> dict[str, list[str]]:
    return {
        "smca --help": [*smca_script(), "--help"],
        "import core libraries": [sys.executable, "-c", CORE],
        "import torch": [sys.executable, "-c", "import torch"],
    }


def timed(command: Sequence[str]) -> tuple[float, float]:
    """(wall seconds, child CPU seconds) of one run of ``command``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main(argv: Sequence[str] | None = None) -> dict[str, float]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7, help="runs of each arm")
    args = parser.parse_args(argv)
    commands = arms()
    for command in commands.values():  # warm the file cache once
        timed(command)
    walls: dict[str, list[float]] = {name: [] for name in commands}
    cpus: dict[str, list[float]] = {name: [] for name in commands}
    for _ in range(args.rounds):
        for name, command in commands.items():
            wall, cpu = timed(command)
            walls[name].append(wall)
            cpus[name].append(cpu)
    out: dict[str, float] = {"rounds": args.rounds}
    table = Table(title=f"start-up, median of {args.rounds} fresh processes", header_style="bold")
    for column in ("what", "wall s", "CPU s", "wall / core imports"):
        table.add_column(column, justify="left" if column == "what" else "right")
    core_wall = statistics.median(walls["import core libraries"])
    for name in commands:
        wall, cpu = statistics.median(walls[name]), statistics.median(cpus[name])
        key = name.replace(" ", "_").replace("--", "")
        out[f"{key}_wall_s"] = wall
        out[f"{key}_cpu_s"] = cpu
        table.add_row(name, f"{wall:.3f}", f"{cpu:.3f}", f"{wall / core_wall:.2f}")
    out["smca_help_over_core_imports"] = statistics.median(walls["smca --help"]) / core_wall
    Console().print(table)
    return out


if __name__ == "__main__":
    main()
