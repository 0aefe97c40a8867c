"""The power calculation: the link's sd pooled with its tuning's picked configurations."""

from __future__ import annotations

import json
import math

import pytest
import smca_experiments.claims_power as claims_power
from smca_experiments.claims import load_registry
from smca_experiments.claims_power import picked_records, pooled_sd, power_table


def test_pooled_sd_weights_each_sample_by_its_degrees_of_freedom():
    assert pooled_sd([(3, 1.0), (5, 2.0)]) == pytest.approx(math.sqrt((2 * 1 + 4 * 4) / 6))
    assert pooled_sd([(7, 3.0)]) == pytest.approx(3.0)


def _record(arm: str, tried: str, seed: int, bits: float) -> dict:
    per = {"delivered_bits": [bits] * 100, "radio_energy_j": [1.0] * 100}
    return {
        "key": f"{arm}-{tried}-{seed}",
        "experiment": "x",
        "config": {"arm": arm, "try": tried},
        "seed": seed,
        "result": {"per_iteration": per},
        "wall_seconds": 0.0,
    }


def _write(path, records) -> None:
    path.write_text("".join(json.dumps(r) + "\n" for r in records))


def test_picked_records_keep_each_arms_chosen_try_and_the_references(tmp_path):
    assert picked_records(tmp_path) == []  # no tuning.json: nothing to pool
    runs = [
        _record("madqrl", "m1", 1, 5.0),
        _record("madqrl", "m2", 1, 6.0),
        _record("qlearning", "t1", 1, 4.0),
        _record("full-power", "reference", 1, 3.0),
    ]
    _write(tmp_path / "tuning_runs.jsonl", runs)
    (tmp_path / "tuning.json").write_text(json.dumps({"chosen": {"madqrl": "m2"}}))
    kept = sorted((r["config"]["arm"], r["config"]["try"]) for r in picked_records(tmp_path))
    assert kept == [("full-power", "reference"), ("madqrl", "m2")]


def test_the_link_sizes_on_the_larger_of_its_own_sd_and_the_pooled_one(tmp_path, monkeypatch):
    registry = load_registry()
    claim = next(c for c in registry.claims if c.id == "link-vs-full-power")
    one = registry.model_copy(
        update={"families": {"link": registry.families["link"]}, "claims": (claim,)}
    )
    # default run: differences 10, 12, 14 (sd 2); tuning: 0, 20 (sd about 14.1)
    default = [_record("full-power", "-", s, 100.0) for s in range(3)]
    default += [_record("madqrl", "-", s, 110.0 + 2 * s) for s in range(3)]
    _write(tmp_path / "paper_runs.jsonl", default)
    tuning = tmp_path / "tuning"
    tuning.mkdir()
    runs = [_record("full-power", "reference", s, 100.0) for s in (7, 8)]
    runs += [_record("madqrl", "m2", 7, 100.0), _record("madqrl", "m2", 8, 120.0)]
    runs += [_record("madqrl", "m1", 7, 500.0), _record("madqrl", "m1", 8, 900.0)]
    _write(tuning / "tuning_runs.jsonl", runs)
    (tuning / "tuning.json").write_text(json.dumps({"chosen": {"madqrl": "m2"}}))
    monkeypatch.setitem(claims_power.SOURCES, "paper-link", tmp_path / "paper_runs.jsonl")
    monkeypatch.setitem(claims_power.TUNING, "paper-link", tuning)

    (row,) = power_table(one)
    assert (row["dev_n"], row["tune_n"]) == (3, 2)
    assert row["dev_mean_diff"] == pytest.approx(12.0)
    assert row["dev_sd"] == pytest.approx(2.0)
    assert row["tune_mean_diff"] == pytest.approx(10.0)  # the unchosen m1 is left out
    assert row["tune_sd"] == pytest.approx(math.sqrt(200.0))
    assert row["pooled_sd"] == pytest.approx(math.sqrt((2 * 4 + 1 * 200) / 3))
    assert row["sd_used"] == pytest.approx(row["pooled_sd"])

    runs[2:4] = [_record("madqrl", "m2", 7, 111.0), _record("madqrl", "m2", 8, 113.0)]
    _write(tuning / "tuning_runs.jsonl", runs)  # a tighter tuning: the default's sd stays
    (row,) = power_table(one)
    assert row["pooled_sd"] < 2.0 and row["sd_used"] == pytest.approx(2.0)

    (tuning / "tuning.json").unlink()  # no tuning: the default run's sd alone
    (row,) = power_table(one)
    assert row["sd_used"] == pytest.approx(2.0) and "tune_n" not in row
    assert row["needed_n"] < 5  # an effect of six sd is seen with few seeds
