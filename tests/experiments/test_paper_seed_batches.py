"""The paper experiment's seeds in batches: the link's records as run one at a time, a
sweep of batches resumes, and the CLI takes --seed-batch."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from smca_experiments import paper
from smca_experiments.paper_config import PaperExperiment
from smca_experiments.runner import run_sweep
from smca_experiments.specs import RunSpec

TIMING = ("cpu_seconds", "wall_seconds")


def small(arms: list[str], seeds: int = 3, scenario: str = "link") -> PaperExperiment:
    table = {"slots": 6} if scenario == "link" else {**PaperExperiment().field, "slots": 4}
    return PaperExperiment(
        scenario=scenario,
        arms=arms,
        seeds=seeds,
        iterations=[1, 2],
        root_seed=5,
        **{scenario: table},
    )


def untimed(result: dict) -> dict:
    return {k: v for k, v in result.items() if k not in TIMING}


def untimed_records(records: list[dict]) -> list[dict]:
    out = []
    for record in records:
        kept = {k: v for k, v in record.items() if k != "wall_seconds"}
        kept["result"] = untimed(record["result"])
        out.append(kept)
    return out


def by_config(specs: list[RunSpec]) -> list[list[RunSpec]]:
    groups: dict[str, list[RunSpec]] = {}
    for spec in specs:
        groups.setdefault(json.dumps(spec.config, sort_keys=True), []).append(spec)
    return list(groups.values())


@pytest.mark.parametrize("arms", [["madqrl", "oracle"], ["qlearning", "random", "full-power"]])
def test_a_batch_of_link_seeds_records_what_each_seed_records_alone(arms):
    for group in by_config(paper.paper_specs(small(arms))):
        batched = paper.run_seeds(group)
        assert len(batched) == len(group)
        for spec, result in zip(group, batched, strict=True):
            assert untimed(result) == untimed(paper.run_one(spec))
            assert result["cpu_seconds"] > 0 and result["wall_seconds"] > 0


def test_a_batch_of_one_seed_and_a_batch_of_field_seeds():
    [spec] = paper.paper_specs(small(["madqrl", "random"], seeds=1))[:1]
    assert untimed(paper.run_seeds([spec])[0]) == untimed(paper.run_one(spec))
    for group in by_config(paper.paper_specs(small(["madqrl", "random"], 2, "field"))):
        assert [untimed(r) for r in paper.run_seeds(group)] == [
            untimed(paper.run_one(s)) for s in group
        ]
    specs = paper.paper_specs(small(["madqrl", "random"], seeds=1))
    with pytest.raises(ValueError, match="share one config"):
        paper.run_seeds(specs)  # two arms are two configs


def sweep(specs, out: Path, seed_batch: int) -> list[dict]:
    return run_sweep(
        paper.RUN_FUNCTION,
        specs,
        out,
        workers=1,
        progress=False,
        check_result=paper.check_result,
        seed_batch=seed_batch,
        batch_function=paper.BATCH_FUNCTION,
    )


def test_a_sweep_of_seed_batches_resumes_and_matches_one_run_at_a_time(tmp_path):
    specs = paper.paper_specs(small(["madqrl", "qlearning-compact"], seeds=4))
    out = tmp_path / "paper_runs.jsonl"
    first = sweep(specs[:1] + specs[5:6], out, seed_batch=1)  # a sweep cut off early
    full = sweep(specs, out, seed_batch=3)
    assert full[0] == first[0] and full[5] == first[1]  # kept, not rerun
    assert len(out.read_text().splitlines()) == len(specs)
    alone = sweep(specs, tmp_path / "alone.jsonl", seed_batch=1)
    assert untimed_records(full) == untimed_records(alone)
    assert sweep(specs, out, seed_batch=2) == full  # all done: nothing runs


def test_a_field_sweep_of_seed_batches_resumes_and_matches_one_run_at_a_time(tmp_path):
    specs = paper.paper_specs(small(["madqrl", "random"], seeds=3, scenario="field"))[:3]
    assert {s.config["arm"] for s in specs} == {"madqrl"}
    out = tmp_path / "paper_runs.jsonl"
    first = sweep(specs[1:2], out, seed_batch=1)  # a sweep cut off early
    full = sweep(specs, out, seed_batch=2)
    assert full[1] == first[0]  # kept, not rerun
    alone = sweep(specs, tmp_path / "alone.jsonl", seed_batch=1)
    assert untimed_records(full) == untimed_records(alone)


def test_the_cli_takes_a_seed_batch(tmp_path, monkeypatch, capsys):
    from smca.cli import main

    monkeypatch.chdir(tmp_path)
    args = ["experiment", "paper", "--scenario", "link", "--quick", "--workers", "1"]
    args += ["--arms", "madqrl,full-power", "--slots", "4", "--iterations", "1,2"]
    assert main([*args, "--seed-batch", "2", "--out", "two"]) == 0
    assert main([*args, "--seed-batch", "1", "--out", "one"]) == 0
    capsys.readouterr()
    two, one = (
        [json.loads(line) for line in (tmp_path / name / "paper_runs.jsonl").open()]
        for name in ("two", "one")
    )
    assert untimed_records(two) == untimed_records(one)
    summary = json.loads((tmp_path / "two/paper_summary.json").read_text())
    assert summary["meta"]["seed_batch"] == 2
    with pytest.raises(SystemExit) as exited:
        main([*args, "--seed-batch", "0", "--out", "bad"])
    assert exited.value.code == 2 and "--seed-batch" in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()


def test_the_confirmations_link_claims_run_through_the_batch(monkeypatch):
    from smca_experiments import confirm
    from smca_experiments.specs import make_specs

    from fungus_world.link import LinkConfig

    config = {
        "experiment": "paper-link",
        "scenario": "link",
        "preset": "paper",
        "arm": "madqrl",
        "iterations": 2,
        "settings": LinkConfig(slots=5).model_dump(mode="json"),
    }
    specs = make_specs("confirm", [config], [11, 12])
    calls = []
    real = paper.run_seeds
    monkeypatch.setattr(paper, "run_seeds", lambda group: calls.append(len(group)) or real(group))
    batched = confirm.run_seeds(specs)
    assert calls == [2]  # one batch of both seeds
    assert [untimed(r) for r in batched] == [untimed(confirm.run_one(s)) for s in specs]


def test_a_device_is_named_in_the_configs_so_its_runs_stay_apart():
    cpu = paper.paper_specs(small(["madqrl", "random"], seeds=1))
    gpu = paper.paper_specs(small(["madqrl", "random"], seeds=1), device="cuda")
    assert all("device" not in s.config for s in cpu)  # the CPU's keys as before
    assert [s.config["device"] for s in gpu] == ["cuda", "cuda"]
    assert {s.key for s in cpu}.isdisjoint(s.key for s in gpu)
    field = paper.paper_specs(small(["random", "full-power"], 1, "field"), device="cuda")
    with pytest.raises(ValueError, match="CPU only"):
        paper.run_seeds(field[:1])
