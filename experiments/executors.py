"""Where runs execute: in this process, on a local process pool, or on Ray.

Work goes out as tasks: one run each, or, for an experiment that runs several seeds as
one batch, the runs of one config on up to K seeds (:class:`Task`). Each executor
yields one `Outcome` per run as its task finishes, in finishing order, and never stops
at a failed task: the others still finish and are recorded. Results cannot depend on
the executor or on how runs were batched, because every run seeds itself from its spec.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from smca_experiments import _worker
from smca_experiments.specs import RunSpec

EXECUTORS = ("local", "ray")

START_METHOD = "spawn"
"""Pool workers start fresh rather than forked: forking a process whose OpenMP (torch,
numpy) threads are running can deadlock the child, and spawn behaves the same on Linux
and macOS. The cost is that a script calling `run_sweep` needs an `if __name__ == "__main__":`
guard, and each worker imports the experiment's modules once."""


@dataclass(frozen=True)
class Task:
    """The runs one call makes: ``function(spec)`` for one spec, or, ``batched``,
    ``function(specs)`` for several seeds of one config, which returns one result per
    spec."""

    function: str
    specs: tuple[RunSpec, ...]
    batched: bool = False


def one_run_each(function: str, specs: Sequence[RunSpec]) -> list[Task]:
    return [Task(function, (spec,)) for spec in specs]


def seed_batches(function: str, specs: Sequence[RunSpec], size: int) -> list[Task]:
    """The runs of each config (of one experiment), in the order listed, in batches of up
    to ``size`` seeds: what ``function(specs)`` runs at once."""
    from smca_experiments.specs import canonical_json

    by_config: dict[str, list[RunSpec]] = {}
    for spec in specs:
        key = canonical_json([spec.experiment, spec.config])
        by_config.setdefault(key, []).append(spec)
    return [
        Task(function, tuple(runs[start : start + size]), batched=True)
        for runs in by_config.values()
        for start in range(0, len(runs), size)
    ]


def outcomes_of(task: Task, results: list[Any], seconds: float) -> Iterator[Outcome]:
    """One outcome per run of ``task``; a batch's seconds shared out evenly."""
    share = seconds / len(task.specs)
    for spec, result in zip(task.specs, results, strict=True):
        yield Outcome(spec, result, share)


def failures_of(task: Task, error: BaseException) -> Iterator[Outcome]:
    """A task that raised fails every one of its runs."""
    for spec in task.specs:
        yield Outcome(spec, error=error)


@dataclass(frozen=True)
class Outcome:
    """How one run ended: a result, or the exception it raised."""

    spec: RunSpec
    result: Any = None
    wall_seconds: float = 0.0
    error: BaseException | None = None


def available_cpus() -> int:
    """CPUs this process may use (its affinity mask where the OS reports one)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def run_inline(tasks: Sequence[Task]) -> Iterator[Outcome]:
    """Tasks one after another in this process: plain tracebacks and breakpoints work."""
    with _single_threaded_torch():
        for task in tasks:
            try:
                results, seconds = _worker.call_task(task.function, task.specs, task.batched)
            except Exception as error:
                yield from failures_of(task, error)
            else:
                yield from outcomes_of(task, results, seconds)


@contextmanager
def _single_threaded_torch() -> Iterator[None]:
    """Give in-process runs the single torch thread that pool workers have, then restore it.

    Thread count can change the rounding of parallel reductions, so this keeps results
    identical to the pool's.
    """
    try:
        import torch
    except ImportError:
        yield
        return
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)


def run_pool(tasks: Sequence[Task], workers: int) -> Iterator[Outcome]:
    """Tasks on `workers` fresh processes, each capped at one compute thread."""
    pool = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context(START_METHOD),
        initializer=_worker.start_worker,
    )
    try:
        running: dict[Future[tuple[list[Any], float]], Task] = {
            pool.submit(_worker.call_task, task.function, task.specs, task.batched): task
            for task in tasks
        }
        for future in as_completed(running):
            task = running[future]
            error = future.exception()
            if error is not None:
                yield from failures_of(task, error)
            else:
                yield from outcomes_of(task, *future.result())
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def run_ray(tasks: Sequence[Task], workers: int | None, address: str | None) -> Iterator[Outcome]:
    """Tasks as Ray tasks of one CPU each, gathered with `ray.wait` as they finish.

    With `address`, joins that cluster (whose nodes must have this package installed);
    without one, starts a private Ray on loopback with `workers` CPUs and stops it after.
    A Ray already initialised in this process is used as it is and left running, which is
    the way to pass other `ray.init` options such as a `runtime_env`.
    """
    ray = import_ray()
    started = not ray.is_initialized()
    if started:
        if address is not None:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(
                num_cpus=workers or available_cpus(),
                include_dashboard=False,
                log_to_driver=False,
                _node_ip_address="127.0.0.1",
            )
    pending: dict[Any, Task] = {}
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(_worker.call_task_capped)
        pending = {remote.remote(t.function, t.specs, t.batched): t for t in tasks}
        waiting = list(pending)
        while waiting:
            ready, waiting = ray.wait(waiting, num_returns=1)
            for ref in ready:
                task = pending.pop(ref)
                try:
                    results, seconds = ray.get(ref)
                except Exception as error:
                    yield from failures_of(task, error)
                else:
                    yield from outcomes_of(task, results, seconds)
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()


def import_ray() -> Any:
    """Ray, imported only when asked for; it is an optional dependency."""
    try:
        import ray
    except ImportError as error:
        raise ImportError(
            "the ray executor needs Ray, which is not installed: pip install smca[distributed]"
        ) from error
    return ray
