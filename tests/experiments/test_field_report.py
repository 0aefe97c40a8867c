"""The field's report: headroom, share of it, energies apart; the tuning protocol."""

from __future__ import annotations

import pytest
from smca_experiments.field_report import field_markdown, field_summary
from smca_experiments.field_tuning import TRIES, summarise, tuning_specs


def _record(arm: str, seed: int, bits: float, radio_j: float, successes: int = 3) -> dict:
    iterations = 4
    per = {
        "delivered_bits": [bits] * iterations,
        "radio_energy_j": [radio_j] * iterations,
        "robot_energy_j": [radio_j * 10] * iterations,
        "transmit_energy_j": [radio_j * 0.75] * iterations,
        "move_energy_j": [radio_j * 0.25] * iterations,
        "repositions": [2] * iterations,
        "messages_created": [4] * iterations,
        "messages_delivered": [4] * iterations,
        "attempts": [4] * iterations,
        "successes": [successes] * iterations,
    }
    return {"config": {"arm": arm}, "seed": seed, "result": {"per_iteration": per}}


def test_headroom_and_share_on_a_hand_built_case():
    # full power 1 bit/J, the oracle 3, MADQRL 2 (+1: half the headroom), compact 1.5
    per_arm = {"full-power": 1.0, "oracle": 3.0, "madqrl": 2.0, "qlearning-compact": 1.5}
    records = []
    for seed, wobble in ((0, 0.0), (1, 0.1), (2, -0.1)):
        for arm, ee in per_arm.items():
            bonus = wobble if arm != "full-power" else 0.0
            records.append(_record(arm, seed, (ee + bonus) * 100.0, 100.0))
    summary = field_summary(records, list(per_arm), [2, 4])
    assert summary["window"] == [3, 4] and summary["n"] == 3
    head = summary["headroom"]["window"]
    assert head["diff"] == pytest.approx(2.0) and head["percent_of_full_power"] == pytest.approx(
        200
    )
    mine = summary["share_of_headroom"]["madqrl"]["window"]
    assert mine["share"] == pytest.approx(0.5)
    assert mine["minus_half_headroom"]["diff"] == pytest.approx(0.0, abs=1e-12)
    assert mine["minus_full_power"]["diff"] == pytest.approx(1.0)
    assert summary["share_of_headroom"]["qlearning-compact"]["window"]["share"] == pytest.approx(
        0.25
    )
    assert summary["madqrl_minus_compact"]["window"]["diff"] == pytest.approx(0.5)
    row = summary["arms"]["madqrl"]
    assert row["success_per_attempt_window"]["mean"] == pytest.approx(0.75)
    assert row["delivery_ratio_window"]["mean"] == 1.0  # at its ceiling: retried until delivered
    assert row["transmit_energy_j_per_iteration_window"]["mean"] == pytest.approx(75.0)
    assert row["move_energy_j_per_iteration_window"]["mean"] == pytest.approx(25.0)
    text = field_markdown(summary, {"madqrl": "MADQRL-SMCA"})
    assert "share of the headroom" in text and "| MADQRL-SMCA | 0.50 |" in text
    assert "n = 3 paired seeds" in text and "no correction" in text


def test_the_table_over_mu_against_random_is_tested_for_equivalence():
    # random 1 bit/J; the table over mu within 1% of it on every seed, then 10% above
    records = []
    for seed, wobble in enumerate((0.004, -0.006, 0.002, 0.008, -0.004)):
        records.append(_record("random", seed, 100.0, 100.0))
        records.append(_record("qlearning", seed, (1.0 + wobble) * 100.0, 100.0))
    close = field_summary(records, ["qlearning", "random"], [2, 4])["table_over_mu_vs_random"]
    assert close["window"]["margin"] == pytest.approx(0.05)
    assert close["window"]["p"] > 0.5 and close["window"]["p_equivalence"] < 0.001
    apart = [
        _record(r["config"]["arm"], r["seed"], 110.0 + r["seed"], 100.0)
        if r["config"]["arm"] == "qlearning"
        else r
        for r in records
    ]
    far = field_summary(apart, ["qlearning", "random"], [2, 4])
    assert far["table_over_mu_vs_random"]["window"]["p_equivalence"] > 0.5
    text = field_markdown(far, {})
    assert "two one-sided tests" in text and "5% of random's mean" in text


def test_the_tuning_gives_every_learner_arm_the_same_budget():
    assert {arm: len(tries) for arm, tries in TRIES.items()} == {
        "madqrl": 4,
        "qlearning-compact": 4,
        "qlearning": 4,
    }
    specs = tuning_specs([11, 12], 3)
    assert len(specs) == (12 + 2) * 2
    by = {(s.config["arm"], s.config["try"]) for s in specs}
    assert ("oracle", "reference") in by and ("full-power", "reference") in by
    compact = next(
        s
        for s in specs
        if s.config["try"].startswith("t3") and s.config["arm"] == "qlearning-compact"
    )
    table = compact.config["settings"]["minds"]["learning"]["qlearning_compact"]
    assert table["transmitter"]["gamma"] == 0.0 and table["receiver"]["gamma"] == 0.9
    assert table["alpha"] == 0.2
    records = [
        {
            "config": s.config,
            "seed": s.seed,
            "result": {
                "per_iteration": {
                    "delivered_bits": [2.0 if s.config["try"].startswith("m3") else 1.0] * 3,
                    "radio_energy_j": [1.0, 1.0, 1.0],
                },
                "cpu_seconds": 1.0,
                "diverged": False,
            },
        }
        for s in specs
    ]
    summary = summarise(records, 3)
    assert summary["chosen"]["madqrl"] == "m3 B units 60 dB, B step 0.0003"
    assert summary["results"]["madqrl"]["m3 B units 60 dB, B step 0.0003"]["mean"] == 2.0


def test_headroom_summary_pairs_every_variant_with_full_power():
    from smca_experiments.field_headroom import VARIANTS
    from smca_experiments.field_headroom import summarise as headroom

    records = []
    for seed in (1, 2):
        for variant in VARIANTS:
            ee = 2.0 if variant.startswith("oracle") else 1.0
            records.append(
                {
                    "variant": variant,
                    "seed": seed,
                    "delivered_bits": [ee * (10.0 + seed)] * 4,
                    "radio_energy_j": [10.0 + seed] * 4,
                    "repositions": [1] * 4,
                    "cpu_seconds": 0.1,
                }
            )
    out = headroom(records, 4)
    assert out["n"] == 2 and out["oracle"]["last_quarter"]["mean"] == 2.0
    assert out["oracle"]["last_quarter"]["minus_full_power"]["percent"] == pytest.approx(100.0)
    assert "minus_full_power" not in out["full-power"]["last_quarter"]


def test_diagnosis_summary_splits_steps_from_stays():
    from smca_experiments.field_diagnosis import summarise as diagnosis

    def row(stepped: bool, before: float, effect: float, gap: float | None) -> dict:
        return {
            "chose_step": stepped,
            "stepped": stepped,
            "task_move": False,
            "sinr_before_db": before,
            "sinr_after_db": before + 2.0,
            "mean_sinr_change_db": effect,
            "step_effect_db": effect if stepped else 0.0,
            "sender_level_change": 1,
            "q_gap": gap,
            "step_untried": False if stepped else None,
            "rate_after_mbps": 1.0,
        }

    rows = [row(True, -5.0, 2.0, 0.05), row(True, 3.0, 0.0, 0.3), row(False, 1.0, 0.0, None)]
    run = {"rows": rows, "energy_window": {"transmit": 300.0, "moves": 100.0}}
    out = diagnosis([run])
    assert out["receiver_decisions"] == 3 and out["step_share"] == pytest.approx(2 / 3)
    assert out["move_share_of_radio_energy"] == pytest.approx(0.25)
    assert out["stepped"]["step_effect_db"] == pytest.approx(1.0)
    assert out["low_sinr_stepped"]["decisions"] == 1 and out["stayed"]["decisions"] == 1
    assert out["q_gap_of_steps"]["share_below_0.1"] == pytest.approx(0.5)
