"""The ladder's seeds run as one batch of worlds: every record the one a seed gets alone."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from smca_experiments.ladder import ladder_specs, run_ladder, run_one, run_seeds
from smca_experiments.own_minds import load_own_minds

from smca.minds import LADDER

GOLD = Path(__file__).resolve().parents[2] / "examples" / "gold_digger.toml"


def records(out: Path) -> dict[str, dict]:
    lines = (out / "ladder_runs.jsonl").read_text().splitlines()
    return {r["key"]: r["result"] for r in map(json.loads, lines)}


@pytest.mark.parametrize("mind", LADDER)
def test_each_seed_of_a_batch_gets_the_record_it_gets_alone(mind):
    specs = ladder_specs([mind], seeds=5, cycles=70, root_seed=7, train_episodes=2)
    batched = run_seeds(specs)
    assert batched == [run_one(spec) for spec in specs]
    assert run_seeds(specs[2:3]) == batched[2:3]  # a batch of one seed


def test_a_batch_holds_one_config():
    specs = ladder_specs(["reflexive", "reactive"], seeds=1, cycles=10, root_seed=7)
    with pytest.raises(ValueError, match="share one config"):
        run_seeds(specs)


def test_own_minds_and_other_worlds_batch_too():
    own = load_own_minds([GOLD], taken=LADDER)
    world = {"clusters": 2, "cluster_radius": 2, "respawn_dead": True}
    specs = ladder_specs([], 4, 60, 7, 1, world, own=own)
    assert run_seeds(specs) == [run_one(spec) for spec in specs]


def test_a_sweep_resumed_under_another_seed_batch_gives_the_same_records(tmp_path):
    options = {"minds": ["reactive", "learning"], "cycles": 40, "train_episodes": 1}
    run_ladder(tmp_path / "a", seeds=2, seed_batch=1, workers=1, progress=False, **options)
    resumed = run_ladder(
        tmp_path / "a", seeds=5, seed_batch=4, workers=1, progress=False, **options
    )
    once = run_ladder(tmp_path / "b", seeds=5, seed_batch=1, workers=1, progress=False, **options)
    assert records(tmp_path / "a") == records(tmp_path / "b")
    assert resumed["minds"] == once["minds"] and resumed["comparisons"] == once["comparisons"]
    assert len(records(tmp_path / "a")) == 10
