"""Sweeps that run several seeds of one config per call: the same records, one line per
run, resumable whatever batch size ran them."""

import json
from pathlib import Path

import pytest
from smca_experiments import _selftest
from smca_experiments.runner import SweepError, run_sweep
from smca_experiments.specs import make_specs, spawn_seeds

RUN_ONE = "smca_experiments._selftest:run_one"
RUN_SEEDS = "smca_experiments._selftest:run_seeds"


def without_timing(records: list[dict]) -> list[dict]:
    return [{k: v for k, v in record.items() if k != "wall_seconds"} for record in records]


def sweep(specs, out, seed_batch, workers=1):
    return run_sweep(
        RUN_ONE,
        specs,
        out,
        workers=workers,
        progress=False,
        seed_batch=seed_batch,
        batch_function=RUN_SEEDS,
    )


@pytest.fixture(autouse=True)
def fresh_counts() -> None:
    _selftest.calls.clear()
    _selftest.batches.clear()


def test_batches_of_seeds_give_the_records_of_one_run_at_a_time(tmp_path: Path) -> None:
    specs = make_specs("selftest", [{"n": 8}, {"n": 16}], spawn_seeds(6, 5))
    one = sweep(specs, tmp_path / "one.jsonl", seed_batch=1)
    assert not _selftest.batches
    batched = sweep(specs, tmp_path / "batched.jsonl", seed_batch=2)
    assert [len(b) for b in _selftest.batches] == [2, 2, 1, 2, 2, 1]  # per config, in order
    configs = {s.key: json.dumps(s.config) for s in specs}
    assert all(len({configs[key] for key in batch}) == 1 for batch in _selftest.batches)
    assert without_timing(batched) == without_timing(one)
    lines = (tmp_path / "batched.jsonl").read_text().splitlines()
    assert len(lines) == len(specs)  # one line per run, as ever
    pooled = sweep(specs, tmp_path / "pooled.jsonl", seed_batch=3, workers=2)
    assert without_timing(pooled) == without_timing(one)


def test_a_batch_of_one_seed(tmp_path: Path) -> None:
    specs = make_specs("selftest", [{"n": 8}], spawn_seeds(7, 1))
    records = sweep(specs, tmp_path / "runs.jsonl", seed_batch=10)
    assert _selftest.batches == [(specs[0].key,)]
    assert without_timing(records) == without_timing(
        run_sweep(RUN_ONE, specs, tmp_path / "alone.jsonl", workers=1, progress=False)
    )


def test_resuming_a_sweep_of_seed_batches_runs_only_what_is_missing(tmp_path: Path) -> None:
    specs = make_specs("selftest", [{"n": 8}, {"n": 32}], spawn_seeds(8, 6))
    out = tmp_path / "runs.jsonl"
    first = sweep(specs[:4] + specs[6:7], out, seed_batch=1)  # a sweep cut off early
    full = sweep(specs, out, seed_batch=4)
    assert all(_selftest.calls[s.key] == 1 for s in specs)  # nothing ran twice
    assert [len(b) for b in _selftest.batches] == [2, 4, 1]  # the missing ones, batched
    assert full[:4] == first[:4] and full[6] == first[4]
    assert without_timing(full) == without_timing(
        sweep(specs, tmp_path / "fresh.jsonl", seed_batch=4)
    )
    assert sweep(specs, out, seed_batch=2) == full  # all done: nothing runs
    assert len(out.read_text().splitlines()) == len(specs)


def test_a_failing_batch_fails_its_runs_and_saves_the_others(tmp_path: Path) -> None:
    specs = make_specs("selftest", [{}, {"fail": True}, {"short": True}], spawn_seeds(9, 3))
    out = tmp_path / "runs.jsonl"
    with pytest.raises(SweepError, match="6 of 9 runs") as caught:
        sweep(specs, out, seed_batch=3)
    problems = {type(f.error).__name__ for f in caught.value.failures}
    assert problems == {"RuntimeError", "TypeError"}  # a run raised; a batch came back short
    assert "a list of 3 results" in str([f.error for f in caught.value.failures])
    saved = [json.loads(line)["key"] for line in out.read_text().splitlines()]
    assert saved == [s.key for s in specs[:3]]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"seed_batch": 0}, "seed_batch must be a whole number"),
        ({"seed_batch": 2.5}, "seed_batch must be a whole number"),
        ({"seed_batch": 3}, "needs a batch_function"),
    ],
)
def test_bad_seed_batches_fail_before_anything_runs(tmp_path: Path, kwargs, message) -> None:
    specs = make_specs("selftest", [{}], [1])
    with pytest.raises(ValueError, match=message):
        run_sweep(RUN_ONE, specs, tmp_path / "runs.jsonl", progress=False, **kwargs)
    assert not (tmp_path / "runs.jsonl").exists()
