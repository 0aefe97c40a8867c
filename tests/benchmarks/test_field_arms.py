"""The field's per-arm benchmark runs end to end and reports what it promises (the
figures themselves are machine-dependent and not asserted)."""

import json

from benchmarks import field_arms


def test_field_arms_reports_every_arm_asked_and_writes_json(tmp_path):
    out = tmp_path / "field.json"
    result = field_arms.main(
        ["--iterations", "1", "--arms", "full-power,random", "--json", str(out)]
    )
    assert json.loads(out.read_text()) == result
    assert list(result["arms"]) == ["full-power", "random"]
    for figures in result["arms"].values():
        assert figures["cpu_s"] > 0 and figures["load_1min"] >= 0
        assert figures["cpu_s_per_seed"] == figures["cpu_s"] * 100
    total = sum(a["cpu_s_per_seed"] for a in result["arms"].values())
    assert result["cpu_s_per_seed_all_arms"] == total


def test_field_seed_batches_compare_batches_with_the_loop_on_the_same_seeds(tmp_path):
    out = tmp_path / "batches.json"
    result = field_arms.main(
        ["--iterations", "1", "--arms", "random", "--seed-batches", "1,2", "--batch-seeds", "2"]
        + ["--json", str(out)]
    )
    assert json.loads(out.read_text()) == result
    assert list(result["batches"]) == ["1", "2"]
    assert sorted(result["alone_cpu_s"]) == ["5", "6"]
    for figures in result["batches"].values():
        assert figures["equal_to_alone"] and figures["ratio"] > 0
        assert figures["cpu_s_per_seed"] == figures["cpu_s"] / len(figures["seeds"])
