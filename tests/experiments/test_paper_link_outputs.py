"""The link experiment's metrics, headroom, baselines and memory verdicts, each checked on
a hand-built case, and the table over mu behaving as random on a small run."""

import math

import numpy as np
import pytest
from smca_experiments.paper_config import PaperExperiment
from smca_experiments.paper_summary import metric_value, summarise_paper

from fungus_world.link import LinkConfig, run_link, window_summary


def test_link_slot_metrics_on_hand_built_slots():
    arrays = {
        "delivered_bits": np.array([8000.0, 0.0, 4000.0, 0.0]),
        "transmit_energy_j": np.array([8.0, 8.0, 6.0, 0.0]),  # the last slot is silent
        "motion_energy_j": np.array([0.0, 77.0, 0.0, 0.0]),
        "delivered": np.array([True, False, True, False]),
        "power_level": np.array([50, 50, 30, 0]),
        "utility_a": np.zeros(4),
        "utility_b": np.zeros(4),
        "sinr_db": np.zeros(4),
        "move": np.array([0, 3, 0, 0]),
    }
    s = window_summary(arrays, idle_energy_per_slot_j=100.0)
    assert s["transmit_energy_j"] == 22.0 and s["motion_energy_j"] == 77.0
    assert s["radio_energy_efficiency"] == pytest.approx(12000 / 99.0)  # its definition
    assert s["robot_energy_j"] == 99.0 + 400.0
    assert s["energy_efficiency"] == pytest.approx(12000 / 499.0)
    assert s["delivery_ratio"] == 0.5  # 2 of 4 messages (one a slot)
    assert s["success_rate"] == pytest.approx(2 / 3)  # per attempt: the silent slot is none


def _per(transmit, move, robot, delivered, attempts, created, bits, memory=None):
    n = len(transmit)
    return {
        "delivered_bits": bits,
        "radio_energy_j": [t + m for t, m in zip(transmit, move, strict=True)],
        "transmit_energy_j": transmit,
        "move_energy_j": move,
        "robot_energy_j": robot,
        "messages_created": created,
        "messages_delivered": delivered,
        "attempts": attempts,
        "link_moves": [0] * n,
        "memory_bytes": memory or [0] * n,
    }


def test_energies_apart_and_success_per_attempt_on_hand_built_iterations():
    per = _per([10.0, 30.0], [0.0, 77.0], [200.0, 300.0], [1, 3], [2, 4], [4, 4], [8.0, 8.0])
    assert metric_value(per, "transmit_energy_j", 0, 2) == 20.0  # J per iteration
    assert metric_value(per, "move_energy_j", 1, 2) == 77.0
    assert metric_value(per, "robot_energy_j", 0, 2) == 250.0
    assert metric_value(per, "radio_energy_efficiency", 0, 2) == pytest.approx(16 / 117)
    assert metric_value(per, "success_rate", 0, 2) == pytest.approx(4 / 6)
    assert metric_value(per, "delivery_ratio", 0, 2) == pytest.approx(4 / 8)
    old = {k: v for k, v in per.items() if k != "move_energy_j"}  # records before the split
    assert math.isnan(metric_value(old, "move_energy_j", 0, 2))


def _record(arm, seed, per, learners=None):
    return {
        "config": {"arm": arm},
        "seed": seed,
        "result": {"per_iteration": per, "learners": learners or [], "diverged": False},
    }


def _mad_learner(fixed, k):
    return {
        "robot": "A",
        "task": "transmitter",
        "agent": "power",
        "decisions": 10 * k,
        "acted": True,
        "memory_bytes": fixed,
        "finite": True,
        "memory_breakdown": {"parameters": fixed, "replay": 0, "replay_filled": 0},
        "decisions_per_iteration": [10] * k,
        "transition_bytes": 100,
    }


def test_headroom_baselines_and_memory_against_capacity_on_hand_built_runs():
    arms = ["madqrl", "qlearning", "full-power", "random", "oracle"]
    experiment = PaperExperiment(scenario="link", seeds=3, iterations=[1, 2], arms=arms)
    records = []
    for seed in range(3):

        def per(bits, memory=None):
            return _per(
                [10.0, 10.0], [0.0, 0.0], [20.0, 20.0], [1, 1], [2, 2], [2, 2], bits, memory
            )

        records.append(_record("full-power", seed, per([100.0, 100.0])))
        records.append(_record("oracle", seed, per([300.0 + seed, 300.0 + seed])))
        records.append(_record("madqrl", seed, per([150.0, 200.0]), [_mad_learner(100, 2)]))
        records.append(_record("qlearning", seed, per([50.0 + seed, 50.0], [1500, 2500])))
        records.append(_record("random", seed, per([50.0, 50.0 + seed])))
    s = summarise_paper(records, experiment)
    head = s["headroom"]["cumulative"]["1"]  # oracle - full power: (200, 201, 202) / 10 J
    assert head["diff"] == pytest.approx(20.1) and head["n"] == 3 and head["p"] < 0.001
    assert head["percent_of_full_power"] == pytest.approx(201.0)
    assert s["headroom"]["window"]["2"]["share_won"]["madqrl"] == pytest.approx(10.0 / 20.1)
    mu = s["mu_table_vs_random"]["radio_energy_efficiency"]["cumulative"]["2"]
    assert mu["diff"] == pytest.approx(0.0) and mu["indistinguishable"]
    mem = s["memory_vs_capacity"]
    assert mem["bytes"]["madqrl"]["500"]["1"] == 100 + 500 * 100  # a ring allocates all
    assert mem["bytes"]["madqrl"]["unbounded"]["2"] == 100 + 20 * 100  # 20 transitions held
    assert mem["bytes"]["qlearning"]["2"] == 2500
    assert mem["verdict"]["unbounded"]["2"].startswith("reproduced")
    assert mem["verdict"]["500"]["1"].startswith("reversed")


def test_the_table_over_mu_meets_almost_every_state_once_so_it_chooses_at_random():
    cfg = LinkConfig.preset("paper", {"slots": 50})
    table = run_link(cfg, "qlearning", seed=7, iterations=3)
    for learner in table.learners:
        # a row per state visited: nearly one per decision, so nearly every greedy choice
        # is among untried (zero) values, broken at random
        assert learner.visited_states >= 0.9 * learner.steps
    compact = run_link(cfg, "qlearning-compact", seed=7, iterations=3).learners[1]
    assert compact.steps == 150 and compact.config.table == "dense"
