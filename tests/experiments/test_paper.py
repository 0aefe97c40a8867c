"""The paper experiment's settings and summary: TOML over a preset reaching the learner,
metrics as ratios of sums, windows, paired tests against a hand computation, memory
flags, verdicts. Built on hand-made records: no runs."""

from __future__ import annotations

import math

import pytest
from smca_experiments.paper import paper_specs
from smca_experiments.paper_config import PaperExperiment, quick
from smca_experiments.paper_summary import metric_value, summarise_paper, verdict

from fungus_world import ConfigError
from fungus_world.link import LinkScenario


def _per(bits, radio_j, created, delivered, attempts, memory) -> dict[str, list]:
    n = len(bits)
    return {
        "delivered_bits": list(bits),
        "radio_energy_j": list(radio_j),
        "robot_energy_j": [2 * e for e in radio_j],
        "messages_created": list(created),
        "messages_delivered": list(delivered),
        "attempts": list(attempts),
        "link_moves": [0] * n,
        "memory_bytes": list(memory),
    }


def _record(arm: str, seed: int, per: dict, learners=None) -> dict:
    return {
        "config": {"arm": arm},
        "seed": seed,
        "result": {"per_iteration": per, "learners": learners or [], "diverged": False},
    }


def test_a_toml_file_over_a_preset_reaches_the_learner(tmp_path):
    path = tmp_path / "paper.toml"
    path.write_text(
        'preset = "tuned"\nscenario = "link"\nseeds = 3\niterations = [4, 2]\n\n'
        "[link]\nslots = 20\n[link.learning.madqrl]\nlearning_rate = 0.0004\n"
    )
    experiment = PaperExperiment.load(str(path), {"seeds": 5, "arms": None})
    assert experiment.seeds == 5 and experiment.iterations == [2, 4]  # the flag wins
    config = experiment.scenario_config()
    assert config.slots == 20 and config.power_levels == 10  # the tuned preset under it
    learner = LinkScenario(config, "madqrl", seed=0).learner_b
    assert learner.learning_rate == 0.0004 and learner.config.optimizer == "adam"
    specs = paper_specs(experiment)
    assert len(specs) == 6 * 5 and {s.config["arm"] for s in specs} >= {"madqrl", "random"}
    assert specs[0].config["settings"]["learning"]["madqrl"]["learning_rate"] == 0.0004
    small = quick(experiment)
    assert small.seeds == 2 and small.iterations == [1] and small.scenario_config().slots == 5
    path.write_text("[link]\nslots = 0\n")
    with pytest.raises(ConfigError, match=r"paper.toml: .*slots"):
        PaperExperiment.load(str(path), {"scenario": "link"})
    with pytest.raises(ConfigError, match="unknown arm"):
        PaperExperiment(arms=["madqrl", "sarsa"])
    # seeds not given: the scenario's default, sized to 10 minutes on 2 cores
    assert PaperExperiment().seeds == 6 and PaperExperiment(scenario="link").seeds == 7
    assert PaperExperiment.load(None, {"scenario": "link", "seeds": None}).seeds == 7


def test_metrics_are_ratios_of_sums_over_cumulative_and_window_ranges():
    per = _per(
        bits=[100.0, 300.0, 0.0],
        radio_j=[10.0, 10.0, 20.0],
        created=[4, 4, 2],
        delivered=[1, 3, 0],
        attempts=[2, 4, 0],
        memory=[10, 20, 30],
    )
    assert metric_value(per, "radio_energy_efficiency", 0, 3) == pytest.approx(400.0 / 40.0)
    assert metric_value(per, "radio_energy_efficiency", 1, 3) == pytest.approx(300.0 / 30.0)
    assert metric_value(per, "energy_efficiency", 0, 2) == pytest.approx(400.0 / 40.0)
    assert metric_value(per, "delivery_ratio", 0, 3) == pytest.approx(4 / 10)
    assert metric_value(per, "delivery_ratio", 2, 3) == 0.0  # created, never delivered
    assert metric_value(per, "success_rate", 0, 3) == pytest.approx(4 / 6)
    assert metric_value(per, "memory_bytes", 0, 2) == 20.0  # at the window's end


def test_paired_differences_and_verdicts_against_a_hand_computation():
    experiment = PaperExperiment(
        scenario="link", seeds=4, iterations=[1, 2], arms=["madqrl", "qlearning", "random"]
    )
    records = []
    madqrl_bits = [[10, 20], [20, 30], [30, 40], [40, 50]]
    for seed in range(4):
        one = _per(madqrl_bits[seed], [1, 1], [2, 2], [2, 2], [2, 2], [100, 100])
        records.append(_record("madqrl", seed, one))
        # Q-learning: bits lower by 1, 1, 2, 2 over the two iterations; more memory
        lower = [1, 1, 2, 2][seed] / 2
        two = _per(
            [b - lower for b in madqrl_bits[seed]], [1, 1], [2, 2], [1, 2], [2, 2], [400, 800]
        )
        records.append(_record("qlearning", seed, two))
        three = _per([0, 0], [1, 1], [2, 2], [0, 0], [0, 0], [0, 0])
        records.append(_record("random", seed, three))
    s = summarise_paper(records, experiment)
    assert s["arms"] == ["madqrl", "qlearning", "random"] and s["n"] == 4
    pair = s["paired"]["madqrl"]["qlearning"]["radio_energy_efficiency"]["2"]
    # cumulative bits/J differences per seed: (1, 1, 2, 2) / 2 * 2 iterations / 2 J
    se = math.sqrt((1 / 3) / 4) / 2
    assert pair["diff"] == pytest.approx(0.75) and pair["n"] == 4
    assert pair["high"] - pair["diff"] == pytest.approx(3.182446305284263 * se)
    assert pair["p"] == pytest.approx(0.013846832988859026, rel=1e-9)
    back = s["paired"]["qlearning"]["madqrl"]["radio_energy_efficiency"]["2"]
    assert back["diff"] == pytest.approx(-0.75) and back["p"] == pytest.approx(pair["p"])
    assert set(s["paired"]["random"]) == {"madqrl", "qlearning"}
    # proportions: bootstrap intervals inside [0, 1]
    d = s["stats"]["qlearning"]["delivery_ratio"]["2"]
    assert 0.0 <= d["low"] <= d["mean"] <= d["high"] <= 1.0 and d["interval"] == "bootstrap"
    assert s["window_stats"]["qlearning"]["delivery_ratio"]["2"]["mean"] == 1.0
    # the claims: memory reproduced (less), energy reproduced (more); numbers as ours
    claims = s["claims"]
    assert claims["memory"]["at"]["2"]["verdict"] == "reproduced"
    assert claims["memory"]["at"]["2"]["ours_percent"] == pytest.approx((800 - 100) / 800 * 100)
    assert claims["energy"]["overall"] == "reproduced"
    assert claims["learning"]["at"]["1"]["paper_percent"] is None  # not a paper iteration
    assert verdict({"diff": -1.0, "p": 0.01}, s_metric("delivery_ratio")) == "reversed"
    assert verdict({"diff": 1.0, "p": 0.2}, s_metric("delivery_ratio")) == "not reproduced"


def s_metric(key: str):
    from smca_experiments.paper_summary import METRIC

    return METRIC[key]


def test_learners_that_never_act_are_flagged_and_left_out_of_memory():
    experiment = PaperExperiment(
        scenario="field", seeds=2, iterations=[1], arms=["madqrl", "random"]
    )
    acting = {
        "task": "levelling",
        "agent": "power",
        "acted": True,
        "decisions_per_iteration": [5],
        "memory_breakdown": {"parameters": 1000, "replay": 400, "replay_filled": 40},
    }
    idle = {
        "task": "sowing",
        "agent": "power",
        "acted": False,
        "decisions_per_iteration": [0],
        "memory_breakdown": {"parameters": 1000, "replay": 400},
    }
    per = _per([1], [1], [1], [1], [1], [1400])
    records = [_record("madqrl", s, per, [acting, idle]) for s in range(2)]
    records += [_record("random", s, _per([0], [1], [1], [0], [1], [0])) for s in range(2)]
    mem = summarise_paper(records, experiment)["memory_breakdown"]["madqrl"]
    assert mem["total_bytes"] == 1400 and mem["parts"]["replay_filled"] == 40
    assert mem["never_acting"] == {"sowing power": 2}


def test_longer_link_windows_pair_madqrl_with_full_power_per_seed():
    from smca_experiments.link_longer import windows

    def run(arm, seed, bits):
        return {"arm": arm, "seed": seed, "bits": bits, "energy": [1.0, 1.0, 2.0]}

    runs = [
        run("madqrl", 1, [1.0, 3.0, 4.0]),
        run("madqrl", 2, [2.0, 2.0, 8.0]),
        run("full-power", 1, [2.0, 2.0, 2.0]),
        run("full-power", 2, [2.0, 2.0, 2.0]),
    ]
    first, last = windows(runs, [(1, 2), (2, 3)])
    assert first["madqrl"] == 2.0 and first["full_power"] == 2.0 and first["diff"] == 0.0
    # iterations 2-3: seed 1 (3 + 4) / 3 - 4 / 3 = 1, seed 2 10 / 3 - 4 / 3 = 2
    assert last["diff"] == pytest.approx(1.5) and last["n"] == 2
    half = 12.706204736 * math.sqrt(0.5) / math.sqrt(2)  # t(0.975, 1) x sd / sqrt(n)
    assert last["low"] == pytest.approx(1.5 - half) and last["high"] == pytest.approx(1.5 + half)


def test_link_diagnosis_oracle_walks_inside_the_disc_to_a_spot_no_worse():
    import numpy as np
    from smca_experiments.link_diagnosis import FixedPolicy, fixed_and_oracle, pilot

    from fungus_world.link import LinkConfig

    cfg = LinkConfig(slots=5)
    run = FixedPolicy(cfg, seed=3, level=cfg.power_levels, oracle=True)
    a, b, _ = run._place()
    power = float(cfg.radio.tx_power_dbm(cfg.power_levels))
    spot = b + sum((run._steps[m] for m in run.plan), np.zeros(2))
    assert len(run.plan) <= 4 and np.hypot(*(spot - b)) <= cfg.roam_radius_m + 1e-9
    start = float(run.channel.mean_received_power_dbm(a, b, power))
    assert float(run.channel.mean_received_power_dbm(a, spot, power)) >= start
    out = fixed_and_oracle([3], 1, cfg)
    assert out["fixed"]["1"][0]["moves"] == 0 and out["oracle"][0]["moves"] == len(run.plan)
    rows = pilot({"slots": 5}, [3], 2)
    assert rows[0]["finite"] == [True, True] and set(rows[0]) >= {"1-2", "seed"}


def test_a_field_records_iterations_give_the_runs_own_metrics():
    """What the summary reads from a field record (sums over iterations) is what the run
    measured in total."""
    from smca_experiments.paper import _field_run

    from fungus_world.field import FieldConfig, run_field

    settings = {
        "rows": 6,
        "cols": 6,
        "chargers": 1,
        "slots": 8,
        "tasks": [
            {"name": "ploughing", "robots": 2, "base_slots": 2},
            {"name": "sowing", "robots": 2, "base_slots": 1},
        ],
        "edges": [["ploughing", "sowing"]],
    }
    per = _field_run(settings, "random", 3, 2)["per_iteration"]
    total = run_field(FieldConfig.from_mapping(settings), "random", seed=3, iterations=2).total
    assert total.transmissions_attempted > total.transmissions_succeeded > 0
    assert total.repositions > 0
    for key in ("radio_energy_efficiency", "energy_efficiency", "delivery_ratio", "success_rate"):
        assert metric_value(per, key, 0, 2) == pytest.approx(getattr(total, key)), key
    for key in ("transmit_energy_j", "move_energy_j", "robot_energy_j"):
        assert metric_value(per, key, 0, 2) == pytest.approx(getattr(total, key) / 2), key


def test_decisions_are_a_mean_over_the_learners_of_one_name():
    """A field task has several robots: its learners' decisions are averaged, not summed."""
    from smca_experiments.paper_summary import _decisions

    def learner(robot: int, per_iteration: list[int]) -> dict:
        return {
            "robot": robot,
            "task": "levelling",
            "agent": "transmit_power_learner",
            "decisions_per_iteration": per_iteration,
        }

    runs = {
        "random": [
            {"learners": [learner(0, [30, 30]), learner(1, [30, 10])]},
            {"learners": [learner(0, [30, 30]), learner(1, [10, 10])]},
        ]
    }
    row = _decisions(runs, ["random"], [1, 2], {})["random"]["levelling transmit_power_learner"]
    assert row["1"] == pytest.approx((30 + 30 + 30 + 10) / 4)
    assert row["2"] == pytest.approx((60 + 40 + 60 + 20) / 4)
