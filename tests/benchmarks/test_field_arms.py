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


def test_field_records_recomputed_as_a_batch_are_checked_against_the_file(tmp_path):
    from smca_experiments import paper
    from smca_experiments.paper_config import PaperExperiment
    from smca_experiments.runner import run_sweep

    from benchmarks import field_batch_records

    experiment = PaperExperiment(
        scenario="field",
        arms=["madqrl", "random"],
        seeds=2,
        iterations=[1, 2],
        root_seed=5,
        field={**PaperExperiment().field, "slots": 4},
    )
    runs = tmp_path / "paper_runs.jsonl"
    run_sweep(paper.RUN_FUNCTION, paper.paper_specs(experiment), runs, workers=1, progress=False)
    result = field_batch_records.main(["--runs", str(runs), "--seeds", "2"])
    assert result["all_equal"] and len(result["records"]) == 2
    tampered = tmp_path / "tampered.jsonl"
    lines = runs.read_text().splitlines()
    record = json.loads(lines[0])
    record["result"]["per_iteration"]["attempts"][0] += 1
    tampered.write_text("\n".join([json.dumps(record), *lines[1:]]) + "\n")
    result = field_batch_records.main(["--runs", str(tampered), "--seeds", "2"])
    assert not result["all_equal"]
    assert result["records"][0]["differing"] == ["per_iteration"]


def test_the_stacked_step_benchmark_reports_each_size(tmp_path):
    from benchmarks import stacked_step

    out = tmp_path / "step.json"
    result = stacked_step.main(
        ["--sizes", "1,3", "--steps", "3", "--rounds", "1", "--json", str(out)]
    )
    assert json.loads(out.read_text()) == result
    assert list(result["sizes"]) == ["1", "3"]
    assert all(f["total_ms_per_network"] > 0 for f in result["sizes"].values())
