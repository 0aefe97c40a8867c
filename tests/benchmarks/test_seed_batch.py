"""The seed-batch benchmark runs end to end and reports what it promises (the figures
themselves are machine-dependent and not asserted)."""

import json

import pytest

from benchmarks import seed_batch


def test_the_learner_ratios_and_backend_table_are_reported(tmp_path):
    out = tmp_path / "seed_batch.json"
    result = seed_batch.main(
        ["--seeds", "2", "--slots", "2", "--rounds", "1", "--warmup", "2"]
        + ["--parts", "learners", "link", "estimate", "--link-slots", "3"]
        + ["--json", str(out)]
    )
    assert json.loads(out.read_text()) == json.loads(json.dumps(result))
    for key in ("madqrl/paper", "madqrl/tuned", "qlearning-compact/paper", "qlearning/tuned"):
        row = result["learners"][key]
        assert row["seeds"] == 2 and row["speedup_median"] > 0
    assert (
        result["link_madqrl_learner_speedup"]
        == result["learners"]["madqrl/paper"]["speedup_median"]
    )
    for regime in ("late", "fresh"):
        row = result["link"][regime]
        assert row["seeds"] == 2 and row["slots"] == 3 and row["speedup_median"] > 0
    assert result["link_madqrl_speedup"] == result["link"]["late"]["speedup_median"]
    estimate = result["link_paper_estimate"]
    assert set(estimate["cpu_s_per_seed_slot"]) == {
        "madqrl", "qlearning", "qlearning-compact", "full-power", "random", "oracle"
    }  # fmt: skip
    five = estimate["five_arms"]
    assert "oracle" not in five["arms"] and five["cpu_s"] < estimate["six_arms"]["cpu_s"]
    assert five["wall_s_2_cores"] >= five["cpu_s"] / 2
    table = seed_batch.backend_times([2], [1], repeats=1)
    assert set(table["batch1_S2"]) == {
        "loop",
        "numpy",
        "per_network",
        "bmm",
        "grouped_conv",
        "vmap",
    }
    assert all(ms > 0 for ms in table["batch1_S2"].values())


def test_worlds_batched_and_alone_live_the_same_lives():
    batched = seed_batch.worlds_round("batched", 20, 6, 3, "reactive", 0)
    alone = seed_batch.worlds_round("loop", 20, 6, 3, "reactive", 0)
    assert batched["robot_cycles"] == alone["robot_cycles"] > 0
    assert all(batched[k] > 0 for k in ("cpu_s", "wall_s", "cpu_s_building"))
    two = seed_batch.worlds_round("batched", 20, 6, 3, "reactive", 0, repeats=2)
    two_alone = seed_batch.worlds_round("loop", 20, 6, 3, "reactive", 0, repeats=2)
    assert two["robot_cycles"] == two_alone["robot_cycles"] > batched["robot_cycles"]


def test_the_worlds_ratio_joins_the_parts_already_written(tmp_path):
    out = tmp_path / "seed_batch.json"
    out.write_text(json.dumps({"learners": {"kept": 1}}))
    result = seed_batch.main(
        ["--parts", "worlds", "--rounds", "1", "--worlds", "2", "--worlds-sweeps", "2"]
        + ["--json", str(out)]
    )
    written = json.loads(out.read_text())
    assert written["learners"] == {"kept": 1}
    assert written["classic_worlds_speedup"] == result["classic_worlds"]["speedup_cpu_median"] > 0
    assert written["classic_worlds"]["worlds"] == 2
    assert written["classic_worlds"]["sweeps_per_round"] == 2


def test_seed_batch_sizes_give_the_same_ladder_map_results():
    one = seed_batch.batch_size_round(1, 2, 0)
    two = seed_batch.batch_size_round(2, 2, 0)
    assert one["results_digest"] == two["results_digest"]
    assert one["runs"] == two["runs"] == 2 * 6 * len(seed_batch.SIZES_CONDITIONS)
    assert one["world_runs"] == one["runs"]  # no training lives
    assert one["cpu_ms_per_world_run"] > 0 and two["seed_batch"] == 2


def test_cuda_without_a_gpu_is_refused_before_anything_runs(tmp_path, capsys):
    import pytest
    import torch

    if torch.cuda.is_available():
        pytest.skip("this machine has a CUDA GPU")
    out = tmp_path / "seed_batch.json"
    with pytest.raises(SystemExit) as exited:
        seed_batch.main(["--parts", "link", "--device", "cuda", "--json", str(out)])
    assert exited.value.code == 2 and "no CUDA GPU" in capsys.readouterr().err
    assert not out.exists()


def test_the_batch_sizes_are_measured_per_arm_and_regime():
    sizes = seed_batch.link_batch_sizes((1, 2), slots=2, rounds=2, arms=("madqrl", "random"))
    assert sizes["sizes"] == [1, 2]
    for key in ("madqrl/late", "madqrl/fresh", "random/late", "random/fresh"):
        row = sizes[key]
        assert set(row["cpu_ms_per_seed_slot"]) == {"1", "2"}
        assert all(ms > 0 for ms in row["cpu_ms_per_seed_slot"].values())
        assert row["over_largest"]["2"] == 1.0
        assert all(len(v) == 2 for v in row["rounds_ms"].values())


def test_checkouts_take_turns_and_must_live_the_same_lives(tmp_path, capsys):
    from pathlib import Path

    from benchmarks import worlds_trees

    root = Path(worlds_trees.__file__).resolve().parents[1]
    out = tmp_path / "trees.json"
    args = [str(root), "--rounds", "1", "--worlds", "2", "--sweeps", "1"]
    result = worlds_trees.main([*args, "--json", str(out)])
    written = json.loads(out.read_text())
    assert written["command"].startswith("python -m benchmarks.worlds_trees")
    figures = result[str(root)]
    assert written[str(root)] == figures and len(figures["speedup_cpu_rounds"]) == 1
    sides = figures["rounds_measured"]
    assert sides["batched"][0]["robot_cycles"] == sides["loop"][0]["robot_cycles"] > 0
    for wrong, message in (([str(tmp_path)], "not a checkout"), ([str(root)] * 2, "twice")):
        with pytest.raises(SystemExit) as refused:
            worlds_trees.main([*wrong, "--rounds", "1"])
        assert refused.value.code == 2 and message in capsys.readouterr().err
