"""The link's tuning protocol: the same budget and endpoint for every learner arm."""

from __future__ import annotations

import pytest
from smca_experiments.claims import load_registry
from smca_experiments.link_tuning import (
    ENDPOINT,
    LEARNER_ARMS,
    SETTINGS_KEY,
    SHORT,
    choose,
    summarise,
    tuning_specs,
)
from smca_experiments.specs import spawn_seeds


def test_the_endpoint_protocol_scores_the_registered_endpoint_on_its_own_seeds():
    registry = load_registry()
    claim = next(c for c in registry.claims if c.id == "link-vs-full-power")
    assert (ENDPOINT.window_start, ENDPOINT.iterations) == (claim.window_start, claim.iteration)
    assert ENDPOINT.root in registry.seeds.development_roots
    assert ENDPOINT.root != registry.seeds.confirmation_root
    assert not set(ENDPOINT.seed_list()) & set(SHORT.seed_list())
    assert not set(ENDPOINT.seed_list()) & set(spawn_seeds(0, 30))  # the default run's root
    sizes = {len(ENDPOINT.grids[arm]) for arm in LEARNER_ARMS}
    assert sizes == {6}  # the same number of tries for every learner arm


def test_every_try_names_each_robots_settings_so_the_preset_does_not_leak_in():
    for arm in LEARNER_ARMS:
        for table in ENDPOINT.grids[arm].values():
            own = table[SETTINGS_KEY[arm]]
            for role in ("transmitter", "receiver"):
                assert set(own[role]) >= {"gamma", "step"}
            settings = ENDPOINT.settings(table).learning
            built = getattr(settings, SETTINGS_KEY[arm])
            for role in ("transmitter", "receiver"):
                for key, value in own[role].items():
                    assert getattr(getattr(built, role), key) == value


def test_the_specs_hold_only_what_each_arm_reads():
    specs = tuning_specs(ENDPOINT)
    assert len(specs) == (6 * 3 + 2) * ENDPOINT.seeds
    madqrl = next(s for s in specs if s.config["arm"] == "madqrl")
    assert set(madqrl.config["settings"]["learning"]) == {
        "madqrl",
        "transmitter_epsilon",
        "receiver_epsilon",
    }
    full = next(s for s in specs if s.config["arm"] == "full-power")
    assert full.config["settings"]["learning"] == {}
    assert {s.config["iterations"] for s in specs} == {100}


def test_the_rule_takes_the_best_mean_and_gives_a_tie_to_the_first_listed():
    names = list(ENDPOINT.grids["madqrl"])
    means = {name: 1.0e6 for name in names}
    means[names[3]] = 1.2e6
    assert choose(ENDPOINT, means, "madqrl") == names[3]
    means[names[1]] = 1.2e6 * 0.995  # within 1% of the best: tied, listed first
    assert choose(ENDPOINT, means, "madqrl") == names[1]
    means[names[1]] = 1.2e6 * 0.98
    assert choose(ENDPOINT, means, "madqrl") == names[3]
    assert choose(SHORT, {"m1 preset": 1.0, "m3 B step 0.003": 1.001}, "madqrl") == (
        "m3 B step 0.003"
    )  # the earlier protocol: the plain best mean


def test_summarise_pairs_each_try_with_full_power():
    per = {
        "delivered_bits": [10.0] * 100,
        "radio_energy_j": [1.0] * 100,
        "link_moves": [2.0] * 100,
        "mean_power_level": [40.0] * 100,
    }
    records = []
    for spec in tuning_specs(ENDPOINT):
        config = spec.config
        gain = 2.0 if config["try"].startswith(("m2", "t3")) else 1.0
        bits = [b * (gain if config["arm"] != "full-power" else 1.0) for b in per["delivered_bits"]]
        result = {"per_iteration": {**per, "delivered_bits": bits}, "diverged": False}
        records.append({"config": config, "seed": spec.seed, "result": result})
    summary = summarise(ENDPOINT, records)
    assert summary["chosen"]["madqrl"].startswith("m2")
    assert summary["chosen"]["qlearning-compact"].startswith("t3")
    row = summary["results"]["madqrl"][summary["chosen"]["madqrl"]]
    assert row["mean"] == pytest.approx(20.0)
    assert row["minus_full_power"]["mean"] == pytest.approx(10.0)
    assert row["minus_full_power"]["positive_seeds"] == ENDPOINT.seeds
    assert row["moves_per_iteration"] == pytest.approx(2.0)
    assert summary["endpoint"].startswith("radio_energy_efficiency over iterations 76-100")


def test_the_paper_preset_carries_the_committed_tuning_picks():
    import json
    from pathlib import Path

    import smca_experiments

    from fungus_world.link import LinkConfig

    folder = Path(smca_experiments.__file__).parent / "results/pilots/link-tuning-100"
    summary = json.loads((folder / "tuning.json").read_text())
    assert summary["protocol"] == "endpoint" and summary["iterations"] == ENDPOINT.iterations
    preset = LinkConfig().learning
    for arm in LEARNER_ARMS:
        name = summary["chosen"][arm]
        means = {n: row["mean"] for n, row in summary["results"][arm].items()}
        assert len(means) == len(ENDPOINT.grids[arm]) and choose(ENDPOINT, means, arm) == name
        key = SETTINGS_KEY[arm]
        picked = ENDPOINT.settings(ENDPOINT.grids[arm][name]).learning
        assert getattr(preset, key) == getattr(picked, key), arm
