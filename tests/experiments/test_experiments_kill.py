"""A sweep killed with SIGKILL mid-run resumes to exactly the uninterrupted sweep's results."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from smca_experiments.runner import run_sweep
from smca_experiments.specs import make_specs, spawn_seeds

ROOT = Path(__file__).resolve().parents[2]
RUN_ONE = "smca_experiments._selftest:run_one"
SWEEP = """
import sys
from smca_experiments.runner import run_sweep
from smca_experiments.specs import make_specs, spawn_seeds
specs = make_specs("selftest", [{"n": 32, "sleep": 0.2}], spawn_seeds(11, 16))
run_sweep("smca_experiments._selftest:run_one", specs, sys.argv[1], workers=2, progress=False)
"""


def line_count(path: Path) -> int:
    return path.read_bytes().count(b"\n") if path.exists() else 0


def test_kill_minus_nine_then_rerun_loses_and_repeats_nothing(tmp_path: Path) -> None:
    out = tmp_path / "runs.jsonl"
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    sweep = subprocess.Popen(
        [sys.executable, "-c", SWEEP, str(out)], cwd=ROOT, env=env, start_new_session=True
    )
    try:
        deadline = time.monotonic() + 600
        while line_count(out) < 3 and sweep.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        os.kill(sweep.pid, signal.SIGKILL)
        assert sweep.wait(timeout=1800) == -signal.SIGKILL
    finally:
        try:
            os.killpg(sweep.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    survived = line_count(out)
    assert 3 <= survived < 16, "the sweep must be killed part way through"
    with out.open("a", encoding="utf-8") as damaged:
        damaged.write('{"key": "cut off by the cra')

    specs = make_specs("selftest", [{"n": 32, "sleep": 0.2}], spawn_seeds(11, 16))
    resumed = run_sweep(RUN_ONE, specs, out, workers=2, progress=False)
    reference = run_sweep(RUN_ONE, specs, tmp_path / "reference.jsonl", workers=4, progress=False)

    lines = [json.loads(line) for line in out.read_text(encoding="utf-8").splitlines()]
    assert sorted(r["key"] for r in lines) == sorted(s.key for s in specs)
    assert [r["key"] for r in resumed] == [s.key for s in specs]

    def results(records: list[dict]) -> dict:
        return {r["key"]: (r["config"], r["seed"], r["result"]) for r in records}

    assert results(lines) == results(resumed) == results(reference)
