"""The Ray executor on a private local Ray gives the local executor's results."""

from pathlib import Path

import pytest
from smca_experiments.runner import run_sweep
from smca_experiments.specs import make_specs, spawn_seeds

RUN_ONE = "smca_experiments._selftest:run_one"


def test_ray_gives_the_same_records_as_the_local_pool(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    ray = pytest.importorskip("ray")
    monkeypatch.setenv("RAY_USAGE_STATS_ENABLED", "0")
    specs = make_specs("selftest", [{"n": 16}, {"n": 48, "sleep": 0.05}], spawn_seeds(9, 3))
    local = run_sweep(RUN_ONE, specs, tmp_path / "local.jsonl", workers=2, progress=False)
    out = tmp_path / "ray.jsonl"
    distributed = run_sweep(RUN_ONE, specs, out, executor="ray", workers=2, progress=False)
    assert not ray.is_initialized()

    def timeless(records: list[dict]) -> list[dict]:
        return [{k: v for k, v in r.items() if k != "wall_seconds"} for r in records]

    assert timeless(distributed) == timeless(local)
    assert len(out.read_text().splitlines()) == len(specs)
