"""Run many ``smca`` commands from one process, each in a forked child, and measure each.

    python cli_driver.py CASES.json RESULTS.json

A case with ``python`` instead runs that code (the Python API), which must raise one
``ValueError`` or smca error: it ends the child the same way, one line and status 2.

Importing smca and torch once and forking a child per case costs milliseconds a case
instead of seconds. Each child runs ``smca.cli.main`` (what the console script runs) in
the case's folder with its stdout and stderr sent to files; ``os.wait4`` gives that
child's own peak resident memory and CPU time, so every case is measured on its own: the
cost of its input on top of a process that already holds smca, numpy and torch (the
transient peak of importing them, which a fresh process adds, is not part of it).
"""

from __future__ import annotations

import json
import os
import resource
import signal
import sys
import time
import traceback
from pathlib import Path


def _child(case: dict, out: Path, err: Path) -> None:
    os.chdir(case["cwd"])
    os.environ.update(case.get("env") or {})
    stdout = os.open(case.get("stdout") or out, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    stderr = os.open(err, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    os.dup2(stdout, 1)
    os.dup2(stderr, 2)
    if case.get("file_size_limit"):
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails instead
        limit = case["file_size_limit"]
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    from smca.cli import main

    try:
        code = python_case(case["python"]) if case.get("python") else main(case["argv"])
    except SystemExit as stop:
        code = stop.code if isinstance(stop.code, int) else (0 if stop.code is None else 1)
    except BaseException:
        traceback.print_exc()
        code = 1
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except OSError:
            pass
    os._exit(code)


def python_case(code: str) -> int:
    """Run a case of the Python API: ``code`` must raise one ``ValueError`` (or an smca
    error), reported as the command would report it (one line, exit status 2)."""
    from smca.cli import one_line

    try:
        exec(code, {})
    except ValueError as error:
        print(f"error: {one_line(error)}", file=sys.stderr)
        return 2
    return 0


def run(cases: list[dict], scratch: Path) -> list[dict]:
    import torch  # noqa: F401  (imported once, before forking, as are smca's modules)

    import smca.checkpoint  # noqa: F401
    import smca.cli  # noqa: F401

    results = []
    for index, case in enumerate(cases):
        out, err = scratch / f"{index}.out", scratch / f"{index}.err"
        sys.stdout.flush()
        sys.stderr.flush()
        started = time.perf_counter()
        pid = os.fork()
        if pid == 0:
            try:
                _child(case, out, err)
            finally:
                os._exit(70)
        _, status, usage = os.wait4(pid, 0)
        results.append(
            {
                "name": case["name"],
                "status": os.waitstatus_to_exitcode(status),
                "stderr": err.read_text(errors="replace"),
                "stdout": out.read_text(errors="replace") if out.exists() else "",
                "max_rss_kib": usage.ru_maxrss,
                "cpu_seconds": usage.ru_utime + usage.ru_stime,
                "wall_seconds": time.perf_counter() - started,
            }
        )
    return results


if __name__ == "__main__":
    cases_file, results_file = Path(sys.argv[1]), Path(sys.argv[2])
    cases = json.loads(cases_file.read_text())
    scratch = results_file.parent / "driver_output"
    scratch.mkdir(exist_ok=True)
    results = run(cases, scratch)
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    results_file.write_text(json.dumps({"cases": results, "children_max_rss_kib": children}))
