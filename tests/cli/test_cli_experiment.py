"""``smca experiment ...`` through the installed entry point."""

from __future__ import annotations


def test_ladder_prints_intervals_and_writes_files(smca, tmp_path):
    done = smca(
        "experiment", "ladder", "--seeds", "3", "--cycles", "40", "--out", "lad", "--workers", "1"
    )
    assert done.returncode == 0, done.stderr
    assert "reactive" in done.stdout and "[" in done.stdout
    for name in ("ladder_summary.csv", "ladder_summary.json", "ladder.png", "ladder_runs.jsonl"):
        assert (tmp_path / "lad" / name).exists()


def test_ladder_rejects_address_without_ray(smca):
    done = smca("experiment", "ladder", "--address", "127.0.0.1:6379")
    assert done.returncode == 2
    assert "--executor ray" in done.stderr
