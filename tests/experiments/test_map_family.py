"""The ladder map's family: duplicates of the default collapse, unchanged minds are flagged."""

from __future__ import annotations

import pytest
from smca_experiments.ladder import paired_comparisons
from smca_experiments.map_family import correct_map

MINDS = ["reflexive", "reactive", "deliberative"]
LIVES = {"reflexive": [1.0, 2.0, 3.0, 4.0], "reactive": [9.0, 12.0, 10.0, 15.0]}


def records(condition, lives):
    return [
        {"config": {"condition": condition, "mind": mind}, "seed": s, "result": result(v)}
        for mind, values in lives.items()
        for s, v in enumerate(values)
    ]


def result(life):
    return {"life_expectancy": life, "efficiency": life / 100}


def condition(name, recs, default=False, robustness_of=None):
    by_mind = {}
    for r in recs:
        by_mind.setdefault(r["config"]["mind"], {})[r["seed"]] = r["result"]
    return {
        "name": name,
        "default": default,
        "robustness_of": robustness_of,
        "comparisons": paired_comparisons(by_mind, MINDS),
    }


def test_duplicates_collapse_and_an_unchanged_upper_mind_is_flagged():
    base = {**LIVES, "deliberative": [20.0, 22.0, 21.0, 30.0]}
    default = records("default", base)
    # "same": every mind as in the default; "moved": the deliberative mind unchanged while
    # reactive, below it, changed; "near": a robustness check of the default
    same = records("same", base)
    moved = records("moved", {**base, "reactive": [8.0, 13.0, 11.0, 14.0]})
    near = records("near", {**base, "deliberative": [20.0, 23.0, 21.0, 30.0]})
    conditions = [
        condition("default", default, default=True),
        condition("same", same),
        condition("moved", moved),
        condition("near", near, robustness_of="default"),
    ]
    families = correct_map(conditions, default + same + moved + near, MINDS, seeds=4)
    # default 4 tests + moved 4 (deliberative's are not duplicates: reactive changed);
    # "same" adds none; "near" is its own family, where only deliberative's tests differ
    assert families["primary"]["tests"] == 8 and families["robustness"]["tests"] == 2
    same_test = conditions[1]["comparisons"]["deliberative"]["life_expectancy"]
    default_test = conditions[0]["comparisons"]["deliberative"]["life_expectancy"]
    assert same_test["duplicate_of_default"] and same_test["p_holm"] == default_test["p_holm"]
    assert conditions[2]["runs_equal_to_default"] == {
        "reflexive": 4,
        "reactive": 0,
        "deliberative": 4,
    }
    assert any("deliberative's runs equal" in flag for flag in conditions[2]["flags"])
    assert conditions[3]["comparisons"]["deliberative"]["life_expectancy"]["family"] == "robustness"
    assert conditions[3]["comparisons"]["reactive"]["life_expectancy"]["duplicate_of_default"]
    for c in conditions:
        for metrics in c["comparisons"].values():
            for test in metrics.values():
                assert test["p_holm"] >= test["p"] - 1e-15
                assert test["q_bh"] <= test["p_holm"] + 1e-15
    assert default_test["p_holm"] == pytest.approx(min(1.0, default_test["p_holm"]))
