"""Sweeps: resuming skips finished runs, and results do not depend on how runs are executed."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from smca_experiments import _selftest
from smca_experiments.runner import SweepError, run_sweep
from smca_experiments.specs import make_specs, spawn_seeds

RUN_ONE = "smca_experiments._selftest:run_one"


def without_timing(records: list[dict]) -> list[dict]:
    return [{k: v for k, v in record.items() if k != "wall_seconds"} for record in records]


@pytest.fixture(autouse=True)
def fresh_call_counts() -> None:
    _selftest.calls.clear()


def test_records_come_back_in_spec_order_and_match_the_file(tmp_path: Path) -> None:
    specs = make_specs("selftest", [{"n": 8}, {"n": 16}], spawn_seeds(1, 3))
    out = tmp_path / "runs.jsonl"
    records = run_sweep(RUN_ONE, specs, out, workers=1, progress=False)
    assert [r["key"] for r in records] == [s.key for s in specs]
    assert [json.loads(line) for line in out.read_text().splitlines()] == records
    first = records[0]
    assert set(first) == {"key", "experiment", "config", "seed", "result", "wall_seconds"}
    assert first["config"] == {"n": 8} and first["seed"] == specs[0].seed
    assert isinstance(first["result"]["first"], list)


def test_resume_runs_only_what_is_missing(tmp_path: Path) -> None:
    specs = make_specs("selftest", [{"n": 8}, {"n": 16}], spawn_seeds(2, 3))
    out = tmp_path / "runs.jsonl"
    part = run_sweep(RUN_ONE, specs[:4], out, workers=1, progress=False)
    assert sum(_selftest.calls.values()) == 4
    full = run_sweep(RUN_ONE, specs, out, workers=1, progress=False)
    assert sum(_selftest.calls.values()) == 6
    assert all(_selftest.calls[s.key] == 1 for s in specs)
    assert full[:4] == part
    assert run_sweep(RUN_ONE, specs, out, workers=1, progress=False) == full
    assert sum(_selftest.calls.values()) == 6
    assert len(out.read_text().splitlines()) == 6


def test_one_worker_and_two_give_the_same_records(tmp_path: Path) -> None:
    specs = make_specs("selftest", [{"n": 32}, {"n": 64, "scale": 2.0}], spawn_seeds(3, 4))
    alone = run_sweep(RUN_ONE, specs, tmp_path / "one.jsonl", workers=1, progress=False)
    pooled = run_sweep(RUN_ONE, specs, tmp_path / "two.jsonl", workers=2, progress=False)
    assert without_timing(alone) == without_timing(pooled)


def test_pool_workers_run_on_one_thread_each(tmp_path: Path) -> None:
    specs = make_specs("threads", [{}], [1, 2, 3, 4])
    records = run_sweep(
        "smca_experiments._selftest:thread_limits",
        specs,
        tmp_path / "t.jsonl",
        workers=2,
        progress=False,
    )
    assert {r["result"]["torch_threads"] for r in records} == {1}
    assert {r["result"]["omp"] for r in records} == {"1"}


def test_failed_runs_are_reported_after_the_rest_are_saved(tmp_path: Path) -> None:
    specs = make_specs("selftest", [{"fail": False}, {"fail": True}], spawn_seeds(4, 2))
    out = tmp_path / "runs.jsonl"
    with pytest.raises(SweepError, match="2 of 4 runs") as caught:
        run_sweep(RUN_ONE, specs, out, workers=1, progress=False)
    assert len(caught.value.failures) == 2
    assert isinstance(caught.value.__cause__, RuntimeError)
    saved = {s.key for s in specs[:2]}
    assert {json.loads(line)["key"] for line in out.read_text().splitlines()} == saved
    with pytest.raises(SweepError, match="2 of 2 runs"):
        run_sweep(RUN_ONE, specs, out, workers=2, progress=False)
    assert all(_selftest.calls[key] == 1 for key in saved)


def test_a_result_that_is_not_a_dict_is_a_failed_run(tmp_path: Path) -> None:
    specs = make_specs("selftest", [{}], [1])
    with pytest.raises(SweepError, match="must return a dict"):
        run_sweep("builtins:repr", specs, tmp_path / "runs.jsonl", workers=1, progress=False)


def test_progress_bar_works_without_a_terminal(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    specs = make_specs("selftest", [{}], spawn_seeds(5, 4))
    run_sweep(RUN_ONE, specs[:1], tmp_path / "runs.jsonl", workers=1, progress=True)
    run_sweep(RUN_ONE, specs, tmp_path / "runs.jsonl", workers=1, progress=True)
    captured = capsys.readouterr()
    assert captured.out == ""
    assert "4/4" in captured.err and "\x1b[" not in captured.err


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"executor": "dask"}, "executor must be one of"),
        ({"workers": 0}, "workers must be at least 1"),
        ({"address": "auto"}, "only used by the ray executor"),
    ],
)
def test_bad_arguments_fail_before_anything_runs(
    tmp_path: Path, kwargs: dict, message: str
) -> None:
    specs = make_specs("selftest", [{}], [1])
    with pytest.raises(ValueError, match=message):
        run_sweep(RUN_ONE, specs, tmp_path / "runs.jsonl", progress=False, **kwargs)
    assert not (tmp_path / "runs.jsonl").exists()


def test_an_unknown_function_fails_before_anything_runs(tmp_path: Path) -> None:
    specs = make_specs("selftest", [{}], [1])
    with pytest.raises(ValueError, match="has no attribute"):
        run_sweep("smca_experiments._selftest:nothing", specs, tmp_path / "r.jsonl", progress=False)
    with pytest.raises(ModuleNotFoundError):
        run_sweep("smca_experiments.nowhere:run", specs, tmp_path / "r.jsonl", progress=False)


def test_ray_executor_without_ray_says_how_to_install_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)
    specs = make_specs("selftest", [{}], [1])
    with pytest.raises(ImportError, match=r"pip install smca\[distributed\]"):
        run_sweep(RUN_ONE, specs, tmp_path / "runs.jsonl", executor="ray", progress=False)


def test_importing_the_package_loads_no_heavy_dependency() -> None:
    code = (
        "import sys, smca_experiments, smca_experiments._worker\n"
        "heavy = [m for m in ('numpy', 'rich', 'torch', 'ray') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
        "assert callable(smca_experiments.run_sweep)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=Path(__file__).parents[2])
