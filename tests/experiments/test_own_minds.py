"""A researcher's own minds in the ladder and the ladder map: run on the same seeds as the
standard minds, paired against the standard mind of their top layer, resumable by the
content of their configs."""

from __future__ import annotations

from pathlib import Path

import pytest
from smca_experiments.ladder import run_ladder
from smca_experiments.own_minds import load_own_minds

from smca.core import MindError
from smca.minds import LADDER

GOLD = Path(__file__).resolve().parents[2] / "examples" / "gold_digger.toml"


def test_a_copy_of_a_standard_mind_pairs_to_exactly_zero(tmp_path):
    (tmp_path / "copy.toml").write_text('name = "copy"\nbase = "reactive"\n')
    own = load_own_minds([tmp_path / "copy.toml"], taken=LADDER)
    assert own[0].counterpart == "reactive"
    result = run_ladder(
        tmp_path / "out", minds=["reactive"], own_minds=own, seeds=3, cycles=40,
        train_episodes=0, workers=1, progress=False,
    )  # fmt: skip
    assert list(result["minds"]) == ["reactive", "copy"]
    paired = result["own_comparisons"]["copy"]
    assert paired["against"] == "reactive"
    for metric in ("life_expectancy", "efficiency"):
        assert paired[metric]["diff"] == 0 and paired[metric]["n"] == 3  # same seeds, same runs
    assert result["minds"]["copy"] == result["minds"]["reactive"]


def test_own_minds_resume_by_their_content(tmp_path):
    mind = tmp_path / "mine.toml"
    mind.write_text('name = "mine"\nbase = "reactive"\n[decision_costs]\nreactive = 0.5\n')
    runs = tmp_path / "out" / "ladder_runs.jsonl"

    def sweep():
        own = load_own_minds([mind, GOLD], taken=LADDER)
        return run_ladder(
            tmp_path / "out", minds=[], own_minds=own, seeds=2, cycles=30,
            train_episodes=0, workers=1, progress=False,
        )  # fmt: skip

    first = sweep()
    assert list(first["minds"]) == ["mine", "gold_digger"] and first["own_comparisons"] == {}
    lines = runs.read_text().splitlines()
    assert len(lines) == 4
    sweep()  # unchanged files: everything resumes
    assert runs.read_text().splitlines() == lines
    mind.write_text('name = "mine"\nbase = "reactive"\n[decision_costs]\nreactive = 0.25\n')
    sweep()  # a changed file is a new mind: its runs are run again
    assert len(runs.read_text().splitlines()) == 6


def test_names_may_not_collide():
    with pytest.raises(MindError, match="'gold_digger' is taken"):
        load_own_minds([GOLD, GOLD], taken=LADDER)


@pytest.mark.parametrize("rule", [True, False])
def test_an_own_mind_pays_by_the_sweeps_charging_rule(tmp_path, rule):
    from smca_experiments.ladder import ladder_specs, trained_mind

    (tmp_path / "meta.toml").write_text(
        f'name = "meta"\nbase = "metacognition"\ncharge_bypassed_layers = {str(not rule).lower()}\n'
    )
    own = load_own_minds([tmp_path / "meta.toml"], taken=LADDER)
    specs = ladder_specs(
        ["metacognition"], 1, 5, 2, 0, charge_bypassed_layers=rule, own=own
    )  # fmt: skip
    minds = {s.config["mind"]: trained_mind(s)[0] for s in specs}
    assert minds["meta"].charge_bypassed_layers is minds["metacognition"].charge_bypassed_layers
    assert minds["meta"].charge_bypassed_layers is rule
