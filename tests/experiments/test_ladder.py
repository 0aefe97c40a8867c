"""The ladder experiment: minds over seeds, summaries on disk, resumable."""

from __future__ import annotations

import csv
import json

import pytest
from smca_experiments.ladder import ladder_specs, run_ladder, run_one


def test_one_run_is_deterministic_and_measures_the_robot():
    spec = ladder_specs(["reactive"], seeds=1, cycles=60, root_seed=3, train_episodes=1)[0]
    first, second = run_one(spec), run_one(spec)
    assert first == second
    assert 0 < first["life_expectancy"] <= 60
    assert 0.0 <= first["efficiency"] <= 1.0


def test_sweep_writes_summaries_and_resumes(tmp_path):
    result = run_ladder(
        tmp_path, minds=["reflexive", "reactive"], seeds=3, cycles=40, workers=1, progress=False
    )
    assert set(result["minds"]) == {"reflexive", "reactive"}
    summary = json.loads((tmp_path / "ladder_summary.json").read_text())
    assert summary["minds"]["reactive"]["life_expectancy"]["n"] == 3
    rows = list(csv.DictReader((tmp_path / "ladder_summary.csv").open()))
    assert [row["mind"] for row in rows] == ["reflexive", "reactive"]
    assert (tmp_path / "ladder.png").stat().st_size > 1000
    lines = (tmp_path / "ladder_runs.jsonl").read_text().splitlines()
    assert len(lines) == 6
    again = run_ladder(
        tmp_path, minds=["reflexive", "reactive"], seeds=3, cycles=40, workers=1, progress=False
    )
    assert again["minds"] == result["minds"]
    assert len((tmp_path / "ladder_runs.jsonl").read_text().splitlines()) == 6


def test_minds_that_keep_nothing_between_lives_skip_training_with_the_same_result():
    from smca.minds import LADDER, build_mind, learns

    assert [learns(build_mind(name)) for name in LADDER] == [False] * 3 + [True] * 3
    trained, untrained = (
        run_one(ladder_specs(["deliberative"], 1, 60, 5, train_episodes=t)[0]) for t in (3, 0)
    )
    assert trained == untrained


def test_learners_are_measured_without_exploring():
    from smca_experiments.ladder import _stop_exploring

    from smca.minds import build_mind

    mind = build_mind("metacognition")
    learner = mind.agent("q_learner")
    assert learner.learner.current_epsilon == 1.0  # the schedule starts at 1
    _stop_exploring(mind)
    assert learner.epsilon == 0.0 and learner.learner.current_epsilon == 0.0
    spec = ladder_specs(["learning"], 1, 40, 2, train_episodes=1)[0]
    assert run_one(spec) == run_one(spec)


def test_decision_costs_and_world_reach_the_run():
    from smca_experiments.specs import RunSpec

    world = {"food_abundance": 0.0, "food_regrowth": 0.0}
    spec = ladder_specs(["deliberative"], 1, 30, 4, world=world)[0]
    free = RunSpec(
        spec.experiment, {**spec.config, "decision_costs": {"deliberative": 0}}, spec.seed
    )
    assert run_one(free)["decision_cost"] == 0 < run_one(spec)["decision_cost"]
    assert run_one(spec)["fungus_eaten"] == 0  # no food in that world


def test_controller_settings_reach_the_controller_and_others_are_refused():
    from smca_experiments.ladder import _override_controllers

    from smca.learning.controller import ControllerLearner
    from smca.minds import build_mind

    mind = build_mind("metacontrol", seed=1)
    _override_controllers(mind, {"hold": 3, "view": "sight"})
    controllers = [a for a in mind.agents() if isinstance(a, ControllerLearner)]
    assert controllers and all(c.hold == 3 and c.view == "sight" for c in controllers)
    with pytest.raises(ValueError, match="hold or view"):
        _override_controllers(mind, {"alpha": 0.5})
    with pytest.raises(ValueError, match="view must be"):
        _override_controllers(mind, {"view": "smell"})
