"""The registry of claims: its seeds, its rules, and the verdicts it gives."""

from __future__ import annotations

import math

import pytest
from smca_experiments.claims import (
    REGISTRY,
    Registry,
    development_seeds,
    git_blob,
    load_registry,
    overlap,
)
from smca_experiments.confirm import analyse_claim, correct, verdict
from smca_experiments.specs import spawn_seeds

from fungus_world.errors import ConfigError


def test_the_project_registry_keeps_its_confirmation_seeds_apart():
    registry = load_registry()
    assert registry.seeds.confirmation_root == 20261223
    assert set(range(100)) <= set(registry.seeds.development_roots)
    assert set(range(9000, 9008)) <= set(registry.seeds.pilot_seeds)
    assert overlap(registry) == set()
    largest = max(f.n for f in registry.families.values())
    confirmation = spawn_seeds(registry.seeds.confirmation_root, largest)
    assert len(set(confirmation)) == largest
    assert not set(confirmation) & development_seeds(registry.seeds)


def registry(**changes) -> Registry:
    data = {
        "seeds": {"confirmation_root": 50, "development_roots": [0, 1], "checked_per_root": 10},
        "families": {"f": {"description": "one family", "n": 5}},
        "claims": [
            {
                "id": "one",
                "statement": "reactive outlives reflexive",
                "family": "f",
                "experiment": "ladder",
                "a": "reactive",
                "b": "reflexive",
                "metric": "life_expectancy",
                "direction": "greater",
            }
        ],
    }
    for key, value in changes.items():
        data[key] = value
    return Registry.from_mapping(data)


def test_the_disjointness_check_finds_a_clash():
    clash = spawn_seeds(50, 5)[2]
    bad = registry(
        seeds={"confirmation_root": 50, "development_roots": [0], "pilot_seeds": [clash]}
    )
    assert overlap(bad) == {clash}
    with pytest.raises(ConfigError, match="confirmation root is also a development root"):
        registry(seeds={"confirmation_root": 1, "development_roots": [0, 1]})


def test_a_claim_needs_a_known_family_and_a_fitting_endpoint():
    good = registry().claims[0].model_dump()
    with pytest.raises(ConfigError, match="no family"):
        registry(claims=[{**good, "family": "g"}])
    with pytest.raises(ConfigError, match="metric"):
        registry(claims=[{**good, "metric": "radio_energy_efficiency"}])
    with pytest.raises(ConfigError, match="declared twice"):
        registry(claims=[good, good])
    paper = {**good, "experiment": "paper-link", "a": "madqrl", "b": "random"}
    with pytest.raises(ConfigError, match="iteration"):
        registry(claims=[{**paper, "metric": "delivery_ratio"}])
    with pytest.raises(ConfigError, match="window_start"):
        registry(claims=[{**paper, "metric": "delivery_ratio", "scope": "window", "iteration": 10}])


@pytest.mark.parametrize(
    ("diff", "p_holm", "direction", "expected"),
    [
        (2.0, 0.01, "greater", "confirmed"),
        (-2.0, 0.01, "greater", "reversed"),
        (-2.0, 0.01, "less", "confirmed"),
        (2.0, 0.01, "less", "reversed"),
        (2.0, 0.05, "greater", "not confirmed"),  # alpha is strict
        (2.0, math.nan, "greater", "not confirmed"),
        (0.0, 0.001, "greater", "reversed"),  # significant but not in the declared direction
    ],
)
def test_the_verdict_rule(diff, p_holm, direction, expected):
    assert verdict(diff, p_holm, direction, 0.05) == expected


def test_a_deterministic_difference_is_decided_by_its_sign():
    assert verdict(-5.0, None, "less", 0.05, deterministic=True) == "confirmed"
    assert verdict(5.0, None, "less", 0.05, deterministic=True) == "reversed"
    assert verdict(0.0, None, "less", 0.05, deterministic=True) == "not confirmed"


def test_holm_runs_over_the_declared_family_with_unrun_claims_at_p_one():
    base = registry().claims[0].model_dump()
    two = registry(claims=[base, {**base, "id": "two", "a": "deliberative"}])
    rows = [analyse_claim(two.claims[0], two, [5.0, 6.0, 7.0, 8.0, 9.0], [1.0, 1.5, 1.0, 2.0, 1.0])]
    correct(rows, two)
    row = rows[0]
    assert row["m"] == 2 and row["not_run_in_family"] == ["two"]
    assert row["p_holm"] == pytest.approx(2 * row["p"])  # Holm with the other at p = 1
    assert row["q_bh"] == pytest.approx(2 * row["p"])
    assert row["verdict"] == "confirmed"
    assert row["percent_of_baseline"] == pytest.approx((7.0 - 1.3) / 1.3 * 100)


def test_the_registry_hash_is_gits():
    assert git_blob(b"") == "e69de29bb2d1d6434b8b29ae775ad8c2e48c5391"
    assert git_blob(b"hello\n") == "ce013625030ba8dba906f756967f9e9ca394464a"
    assert REGISTRY.name == "claims.toml"


def test_development_sweeps_refuse_the_confirmation_root():
    from smca_experiments.claims import ReservedSeedError
    from smca_experiments.ladder import ladder_specs
    from smca_experiments.paper import paper_specs
    from smca_experiments.paper_config import PaperExperiment

    with pytest.raises(ReservedSeedError, match="confirmation root"):
        ladder_specs(["reactive"], 2, 10, 20261223)
    experiment = PaperExperiment(scenario="link", seeds=2, root_seed=20261223)
    with pytest.raises(ReservedSeedError):
        paper_specs(experiment)
    assert ladder_specs(["reactive"], 2, 10, 2)  # a development root is fine


def test_a_paper_claims_endpoint_is_its_window_or_its_cumulative_sum():
    from smca_experiments.claims import Claim
    from smca_experiments.confirm import claim_values

    per = {"delivered_bits": [10.0, 20.0, 30.0, 40.0], "radio_energy_j": [1.0, 1.0, 2.0, 2.0]}
    record = {"result": {"per_iteration": per}}
    base = {
        "id": "x",
        "statement": "s",
        "family": "f",
        "experiment": "paper-link",
        "a": "madqrl",
        "b": "full-power",
        "metric": "radio_energy_efficiency",
        "direction": "greater",
    }
    window = Claim(**base, scope="window", iteration=4, window_start=3)
    cumulative = Claim(**base, scope="cumulative", iteration=2)
    assert claim_values(window, record) == pytest.approx(70.0 / 4.0)
    assert claim_values(cumulative, record) == pytest.approx(30.0 / 2.0)
    assert "iterations 3-4" in window.endpoint()


def two_families(**family_g) -> Registry:
    base = registry().claims[0].model_dump(exclude_unset=True)
    return registry(
        families={
            "f": {"description": "one family", "n": 5},
            "g": {"description": "another", "n": 3, **family_g},
        },
        claims=[base, {**base, "id": "two", "family": "g", "a": "deliberative"}],
    )


def test_a_familys_hash_changes_with_its_own_definition_only():
    from smca_experiments.claims import family_hashes

    before = family_hashes(two_families())
    assert before["f"] != before["g"]
    edited = family_hashes(two_families(n=4))
    assert edited["f"] == before["f"] and edited["g"] != before["g"]
    statement = two_families().model_dump(exclude_unset=True)
    statement["claims"][1]["statement"] = "the deliberative mind outlives the reflexive one"
    assert family_hashes(Registry.from_mapping(statement))["f"] == before["f"]
    assert family_hashes(Registry.from_mapping(statement))["g"] != before["g"]
    # pending says whether the default run selects a family, not what it claims
    assert family_hashes(two_families(pending="not yet")) == before
    moved = two_families().model_dump(exclude_unset=True)
    moved["seeds"]["confirmation_root"] = 51
    assert family_hashes(Registry.from_mapping(moved))["f"] != before["f"]


def _legacy_record(config: dict, seed: int) -> dict:
    from smca_experiments.specs import RunSpec

    spec = RunSpec("confirm", config, seed)
    return {
        "key": spec.key,
        "experiment": "confirm",
        "config": spec.config,
        "seed": seed,
        "result": {"life_expectancy": seed % 97},
        "wall_seconds": 0.5,
    }


def test_records_made_under_a_whole_registry_hash_are_refused_then_upgraded(tmp_path):
    import json

    from smca_experiments.claims import family_hashes
    from smca_experiments.confirm import RegistryMismatchError, check_same_families
    from smca_experiments.confirm_upgrade import upgrade

    old = tmp_path / "old.toml"
    old.write_text(
        """
[seeds]
confirmation_root = 50
development_roots = [0]
checked_per_root = 10

[families.f]
description = "one family"
n = 2

[[claims]]
id = "one"
statement = "reactive outlives reflexive"
family = "f"
experiment = "ladder"
a = "reactive"
b = "reflexive"
metric = "life_expectancy"
direction = "greater"
"""
    )
    blob = git_blob(old.read_bytes())
    out = tmp_path / "out"
    out.mkdir()
    base = {"experiment": "ladder", "condition": "default", "cycles": 25, "registry": blob}
    records = [
        _legacy_record({**base, "mind": mind}, seed)
        for mind in ("reactive", "reflexive")
        for seed in spawn_seeds(50, 2)
    ]
    runs = out / "confirm_runs.jsonl"
    runs.write_text("".join(json.dumps(r) + "\n" for r in records))
    hashes = family_hashes(load_registry(old))
    with pytest.raises(RegistryMismatchError, match="whole-registry hash"):
        check_same_families(out, hashes)

    assert upgrade(out, old) == {"f": 4}
    upgraded = [json.loads(line) for line in runs.read_text().splitlines()]
    assert [r["result"] for r in upgraded] == [r["result"] for r in records]
    for record in upgraded:
        assert "registry" not in record["config"]
        assert record["config"]["family"] == "f"
        assert record["config"]["family_hash"] == hashes["f"]
    check_same_families(out, hashes)  # now reused under the same definition
    with pytest.raises(RegistryMismatchError, match="another definition"):
        check_same_families(out, {"f": "0" * 40})

    stray = tmp_path / "stray"
    stray.mkdir()
    other = {**base, "mind": "deliberative"}  # no claim of the registry needs it
    (stray / "confirm_runs.jsonl").write_text(json.dumps(_legacy_record(other, 7)) + "\n")
    with pytest.raises(RegistryMismatchError, match="not of one"):
        upgrade(stray, old)
    old.write_text(old.read_text() + "\n# edited\n")
    with pytest.raises(RegistryMismatchError, match="was made under registry blob"):
        upgrade(stray, old)
