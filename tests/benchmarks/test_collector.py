"""The collector benchmark clocks both sides of both cases, and its baseline is the run
without the hosts' pause."""

from __future__ import annotations

import contextlib

import pytest


def test_the_collector_benchmark_clocks_both_sides_of_both_cases(monkeypatch, tmp_path):
    import fungus_world.classic.worlds as worlds_module
    import fungus_world.hosting as hosting
    from benchmarks import collector

    # the unpaused side takes the pause out of the hosts: put it back after this test
    monkeypatch.setattr(hosting, "collector_paused", hosting.collector_paused)
    monkeypatch.setattr(worlds_module, "collector_paused", worlds_module.collector_paused)
    monkeypatch.setattr(collector, "WORLDS", (2, 20, 8))
    monkeypatch.setattr(collector, "PER_ROBOT", (20, 12))
    monkeypatch.setattr(collector, "PER_ROBOT_CYCLES", 2)
    for case in collector.CASES:
        assert collector.clocked(case, "paused", False, 1) > 0
        assert collector.clocked(case, "unpaused", False, 1) > 0
    assert hosting.collector_paused is contextlib.nullcontext  # the baseline is unpaused
    with pytest.raises(SystemExit):
        collector.main(["--rounds", "0"])
    with pytest.raises(SystemExit):
        collector.main(["--json", str(tmp_path)])  # a folder, refused before any round
