"""What runs inside a worker: one thread per process, and one run timed.

This module imports only the standard library so that a fresh worker can cap its thread
pools before numpy or torch load and size theirs.
"""

from __future__ import annotations

import importlib
import os
import sys
import threading
import time
from collections.abc import Callable
from functools import cache
from typing import Any

THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")


@cache
def resolve(function: str) -> Callable[..., Any]:
    """The callable named by `"package.module:name"` (or `"package.module.name"`)."""
    module_name, sep, attribute = function.partition(":")
    if not sep:
        module_name, _, attribute = function.rpartition(".")
    if not module_name or not attribute:
        raise ValueError(f"function must be 'package.module:name', got {function!r}")
    module = importlib.import_module(module_name)
    target: Any = module
    for part in attribute.split("."):
        try:
            target = getattr(target, part)
        except AttributeError:
            raise ValueError(f"{module_name!r} has no attribute {attribute!r}") from None
    if not callable(target):
        raise TypeError(f"{function!r} is not callable")
    return target


def limit_threads() -> None:
    """One compute thread per worker: K workers on K cores, not K times the core count.

    The variables cap OpenMP, MKL and OpenBLAS when they load later in this process; torch
    reads OMP_NUM_THREADS when it is imported. A torch already loaded (a forked worker, or
    a main module that imports it) is capped directly, so torch is never imported here
    only to be capped.
    """
    for name in THREAD_VARIABLES:
        os.environ[name] = "1"
    torch = sys.modules.get("torch")
    if torch is not None:
        torch.set_num_threads(1)


def start_worker() -> None:
    """Initialiser of a pool worker: cap threads and exit if the sweep's process dies."""
    limit_threads()
    _exit_with_parent()


def _exit_with_parent(poll_seconds: float = 0.5) -> None:
    """A worker outliving a killed sweep would hold its cores and block on a dead queue."""
    parent = os.getppid()

    def watch() -> None:
        while True:
            time.sleep(poll_seconds)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


def call(function: str, spec: Any) -> tuple[Any, float]:
    """Run `function(spec)`; return its result and the seconds it took."""
    target = resolve(function)
    start = time.perf_counter()
    result = target(spec)
    return result, time.perf_counter() - start


def call_task(function: str, specs: tuple[Any, ...], batched: bool) -> tuple[list[Any], float]:
    """One task of a sweep: `function(spec)` for its one spec, or, `batched`,
    `function(specs)` for several seeds at once (a list of results, one per spec, in
    order); returns the results and the seconds the task took."""
    if not batched:
        result, seconds = call(function, specs[0])
        return [result], seconds
    target = resolve(function)
    start = time.perf_counter()
    results = target(list(specs))
    seconds = time.perf_counter() - start
    if not isinstance(results, list) or len(results) != len(specs):
        raise TypeError(
            f"{function} must return a list of {len(specs)} results, one per spec, "
            f"got {type(results).__name__}"
            + (f" of {len(results)}" if isinstance(results, list) else "")
        )
    return results, seconds


def call_task_capped(
    function: str, specs: tuple[Any, ...], batched: bool
) -> tuple[list[Any], float]:
    """`call_task` for workers that have no initialiser (Ray tasks)."""
    limit_threads()
    return call_task(function, specs, batched)
