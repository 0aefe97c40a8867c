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


def test_field_arms_takes_turns_with_a_baseline_checkout(tmp_path):
    from pathlib import Path

    root = Path(field_arms.__file__).resolve().parents[1]
    out = tmp_path / "compare.json"
    result = field_arms.main(
        ["--iterations", "1", "--arms", "oracle", "--baseline", str(root), "--rounds", "1"]
        + ["--json", str(out)]
    )
    assert json.loads(out.read_text()) == result
    assert len(result["uptime"]) == 1 and len(result["rounds"]["baseline"]) == 1
    for who in ("baseline", "this"):
        figures = result["median"][who]["oracle"]
        assert figures["cpu_s_per_seed"] > figures["planning_cpu_s_per_seed"] > 0
    ratio = result["ratio"]["oracle"]["cpu_s_per_seed"]
    assert (
        ratio
        == result["median"]["this"]["oracle"]["cpu_s_per_seed"]
        / (result["median"]["baseline"]["oracle"]["cpu_s_per_seed"])
    )
