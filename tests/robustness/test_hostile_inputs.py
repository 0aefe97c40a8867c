"""Every hostile or broken input of the generator (``hostile.py``) ends the ``smca`` command
with exit status 2 and one line on stderr, under a memory ceiling.

The files are built at test time (a few MB on disk: the gigabytes are inside deflate
streams and sparse files). One driver process imports smca once and forks a child per
case, so each case's peak resident memory is its own (``os.wait4``), and the driver's
``RUSAGE_CHILDREN`` bounds them all.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import pytest
from hostile import build_cases
from hostile_more import UNTOUCHED
from smca_experiments.lock import folder_lock

DRIVER = Path(__file__).with_name("cli_driver.py")
CEILING_KIB = 300 * 1024
"""Peak resident memory allowed for any case (smca, numpy and torch imported included)."""
GROWTH_KIB = 128 * 1024
"""Peak allowed above a case that reads no file at all (a bad SMCA_LIMITS)."""
CASES = {case.name: case for case in build_cases(None)}


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory) -> dict:
    folder = tmp_path_factory.mktemp("hostile")
    work = folder / "work"
    work.mkdir()
    cases = build_cases(work)
    before = {name: (work / name).read_bytes() for name in UNTOUCHED}
    spec = [{**dataclasses.asdict(case), "cwd": str(work)} for case in cases]
    (folder / "cases.json").write_text(json.dumps(spec))
    with folder_lock(work / "locked"):  # held by this process: the case's sweep is second
        subprocess.run(
            [sys.executable, str(DRIVER), str(folder / "cases.json"), str(folder / "out.json")],
            check=True,
            timeout=1800,
        )
    report = json.loads((folder / "out.json").read_text())
    return {
        "cases": {result["name"]: result for result in report["cases"]},
        "children_max_rss_kib": report["children_max_rss_kib"],
        "work": work,
        "before": before,
    }


@pytest.mark.parametrize("name", list(CASES))
def test_a_hostile_input_ends_in_one_line_and_exit_status_2(outcomes, name):
    case, result = CASES[name], outcomes["cases"][name]
    lines = result["stderr"].strip().splitlines()
    where = f"{name}: {result['stderr'][-2000:]}"
    assert result["status"] == 2, where
    assert len(lines) == 1 and "Traceback" not in result["stderr"], where
    assert "\x1b" not in result["stderr"], where  # names from files reach the terminal escaped
    assert case.expect in lines[0], where
    assert result["max_rss_kib"] < CEILING_KIB, f"{name}: {result['max_rss_kib']} KiB"
    baseline = outcomes["cases"]["bad_limits_variable"]["max_rss_kib"]
    assert result["max_rss_kib"] - baseline < GROWTH_KIB, f"{name}: {result['max_rss_kib']} KiB"


def test_no_write_followed_a_link_or_landed_on_an_input(outcomes):
    work = outcomes["work"]
    for name, data in outcomes["before"].items():
        assert (work / name).read_bytes() == data, name
    assert (work / "save_link.smca").is_symlink() and (work / "loop").is_symlink()
    assert not (work / "b.out").exists() and (work / "fifo").is_fifo()
    assert (work / "lock_link" / ".smca-sweep.lock").is_symlink()
    assert not list(work.rglob("*.damaged"))  # nothing set aside: every damage was named


def test_no_case_took_more_than_the_ceiling(outcomes):
    assert outcomes["children_max_rss_kib"] < CEILING_KIB


def test_failed_writes_leave_no_temporary_files_and_the_summary(outcomes):
    work = outcomes["work"]
    assert not list(work.rglob("*.tmp")), list(work.rglob("*.tmp"))
    full = work / "full.smca"
    assert full.read_bytes() == b"the checkpoint before" and full.stat().st_mode & 0o777 == 0o640
    for name in ("save_on_a_full_disk",):
        assert "life expectancy" in outcomes["cases"][name]["stdout"], name
        assert "the run finished; its summary is above" in outcomes["cases"][name]["stderr"]
    for name in ("json_to_dev_full", "save_to_dev_full", "save_to_a_fifo", "save_through_a_link"):
        assert outcomes["cases"][name]["stdout"] == "", name  # refused before the run
    assert "line 2" in outcomes["cases"]["corrupt_sweep_line"]["stderr"]
    assert "fix or delete this line" in outcomes["cases"]["corrupt_sweep_line"]["stderr"]
