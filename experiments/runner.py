"""Run a sweep of (config, seed) runs, recording each as it finishes and resuming after a crash.

A sweep is a pure function named by its import path plus the list of `RunSpec`s to give
it. The path, not the function object, travels to worker processes and Ray nodes, so any
importable module can hold an experiment. Rerunning the same sweep on the same file runs
only what is missing: finished runs are found by key, so interrupting costs at most the
runs that were in flight.
"""

from __future__ import annotations

import os
import traceback
from collections.abc import Generator, Sequence
from contextlib import closing
from pathlib import Path
from typing import Any

from smca_experiments import _worker
from smca_experiments.executors import (
    EXECUTORS,
    Outcome,
    Task,
    available_cpus,
    import_ray,
    one_run_each,
    run_inline,
    run_pool,
    run_ray,
    seed_batches,
)
from smca_experiments.lock import folder_lock
from smca_experiments.progress import sweep_progress
from smca_experiments.records import RecordLog, ResultCheck
from smca_experiments.specs import RunSpec, check_unique


class SweepError(RuntimeError):
    """Some runs failed; every other run finished and is saved, so a rerun retries only these."""

    def __init__(self, message: str, failures: list[Outcome]) -> None:
        super().__init__(message)
        self.failures = failures


def run_sweep(
    function: str,
    specs: Sequence[RunSpec],
    out: str | os.PathLike[str],
    *,
    executor: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
    check_result: ResultCheck | None = None,
    seed_batch: int = 1,
    batch_function: str | None = None,
) -> list[dict[str, Any]]:
    """Run every spec not yet in `out` and return all their records, in `specs` order.

    Args:
        function: `"package.module:name"` of a function taking a `RunSpec` and returning a
            JSON-able dict (numpy scalars and arrays are converted).
        specs: the runs; each must be distinct.
        out: the JSON-lines results file, created if missing and appended to otherwise.
        executor: `"local"` (a process pool) or `"ray"`.
        workers: local pool size (default: the usable CPUs, at most one per pending task;
            1 runs in this process without a pool), or the CPUs of a private local Ray.
        address: a Ray cluster to join (`"auto"`, `"ray://host:10001"`, ...).
        progress: draw a progress bar on stderr.
        check_result: what the experiment's summaries need of a result (see
            :data:`~smca_experiments.records.ResultCheck`); a stored record that fails it
            stops the sweep naming its line, as any other damage does.
        seed_batch: runs of one config given to one call at a time: 1 calls `function`
            once per run; more gives up to that many seeds of one config (in the order
            listed) to `batch_function`, which runs them as one batch and returns one
            result per spec, each what `function` returns for it. Records are the same
            either way, one line per run, so a sweep resumes whatever batch size ran it;
            a batched run's `wall_seconds` is its share of its batch's.
        batch_function: `"package.module:name"` of the function taking a list of specs.

    Raises:
        SweepError: after all other runs finished, if any run raised or returned something
            that is not a JSON-able dict.
        CorruptRecordsError: if a whole line of `out` is not a record of this sweep.
        FolderInUseError: if another sweep holds `out`'s folder (see `smca_experiments.lock`).
    """
    if executor not in EXECUTORS:
        raise ValueError(f"executor must be one of {', '.join(EXECUTORS)}, got {executor!r}")
    if workers is not None and workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    if address is not None and executor != "ray":
        raise ValueError("address is only used by the ray executor")
    if isinstance(seed_batch, bool) or not isinstance(seed_batch, int) or seed_batch < 1:
        raise ValueError(f"seed_batch must be a whole number of at least 1, got {seed_batch!r}")
    if seed_batch > 1 and batch_function is None:
        raise ValueError("seed_batch above 1 needs a batch_function that runs several seeds")
    if executor == "ray":
        import_ray()
    check_unique(specs)
    _worker.resolve(function)
    if seed_batch > 1:
        _worker.resolve(batch_function)
    with folder_lock(Path(out).parent), RecordLog(out) as log:
        log.check([spec.key for spec in specs], check_result)
        pending = [spec for spec in specs if spec.key not in log.records]
        failures: list[Outcome] = []
        label = specs[0].experiment if specs else "sweep"
        with sweep_progress(label, len(specs), len(specs) - len(pending), enabled=progress) as tick:
            if seed_batch > 1:
                tasks = seed_batches(batch_function, pending, seed_batch)
            else:
                tasks = one_run_each(function, pending)
            with closing(_outcomes(tasks, executor, workers, address)) as outcomes:
                for outcome in outcomes:
                    if outcome.error is None:
                        try:
                            problem = check_result(outcome.result) if check_result else None
                            if problem is not None:
                                raise ValueError(f"the run returned a {problem}")
                            log.append(_record(outcome))
                        except (TypeError, ValueError) as error:
                            outcome = Outcome(outcome.spec, error=error)
                    if outcome.error is not None:
                        failures.append(outcome)
                    tick()
        if failures:
            raise _sweep_error(function, failures, len(pending), log.path) from failures[0].error
        return [log.records[spec.key] for spec in specs]


def _outcomes(
    tasks: Sequence[Task],
    executor: str,
    workers: int | None,
    address: str | None,
) -> Generator[Outcome, None, None]:
    if not tasks:
        return
    if executor == "ray":
        yield from run_ray(tasks, workers, address)
        return
    count = min(workers or available_cpus(), len(tasks))
    if count == 1:
        yield from run_inline(tasks)
    else:
        yield from run_pool(tasks, count)


def _record(outcome: Outcome) -> dict[str, Any]:
    spec, result = outcome.spec, outcome.result
    if not isinstance(result, dict):
        raise TypeError(f"a run must return a dict, got {type(result).__name__}")
    return {
        "key": spec.key,
        "experiment": spec.experiment,
        "config": spec.config,
        "seed": spec.seed,
        "result": result,
        "wall_seconds": round(outcome.wall_seconds, 6),
    }


def _sweep_error(function: str, failures: list[Outcome], tried: int, path: Path) -> SweepError:
    first = failures[0]
    assert first.error is not None
    detail = "".join(traceback.format_exception_only(type(first.error), first.error)).strip()
    message = (
        f"{len(failures)} of {tried} runs of {function} failed; the others are saved in "
        f"{path}, and rerunning the sweep retries only the failed ones. First failure: "
        f"seed={first.spec.seed} config={first.spec.config}: {detail}"
    )
    return SweepError(message, failures)
