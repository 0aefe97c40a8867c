"""What smca accepts when loading it saves and loads again, and what it saves it loads;
members are staged once per load; tensors must own their storage; summaries are strict
JSON."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from smca.checkpoint import load_minds, save_minds
from smca.files import BoundedZip
from smca.learning import (
    CheckpointError,
    MADQRLConfig,
    MADQRLLearner,
    StateQuantiser,
    TabularQConfig,
    TabularQLearner,
)
from smca.learning.checkpoint import COUNT_MAX, check_runtime, check_tensor_storage
from smca.learning.uniform import UniformChoice
from smca.minds import build_mind

OBSERVATION = np.array([-70.0, 10.0])


def _tabular() -> TabularQLearner:
    q = StateQuantiser(low=[-100.0, -10.0], high=[-40.0, 30.0], bins=[6, 4])
    return TabularQLearner(TabularQConfig(n_actions=3, quantiser=q))


def _madqrl() -> MADQRLLearner:
    config = MADQRLConfig(
        n_actions=3, window=2, grid_side=4, conv1_channels=2, conv2_channels=2,
        hidden_units=4, replay_capacity=8, batch_size=2,
    )  # fmt: skip
    return MADQRLLearner(config)


@pytest.mark.parametrize("build", [_tabular, _madqrl, lambda: UniformChoice(3)])
def test_the_largest_step_count_loaded_is_saved_and_loaded_again(tmp_path, build):
    learner = build()
    learner.steps = COUNT_MAX
    first, second = tmp_path / "first", tmp_path / "second"
    learner.save(first)
    loaded = type(learner).load(first)
    assert loaded.steps == COUNT_MAX
    for _ in range(3):  # the run goes on past the largest count
        loaded.act(OBSERVATION)
        loaded.observe(OBSERVATION, 1, 1.0, OBSERVATION)
    loaded.save(second)
    assert type(learner).load(second).steps == COUNT_MAX


def test_a_step_count_past_an_int64_is_refused():
    runtime = {"steps": COUNT_MAX, "learn_slots": 0}
    assert check_runtime(runtime, runtime) == runtime
    for bad in (COUNT_MAX + 1, -1, 1.0, True, "3"):
        with pytest.raises(CheckpointError, match="not a count of steps"):
            check_runtime({**runtime, "steps": bad}, runtime)


def test_every_mind_saved_loads_into_a_fresh_one(tmp_path):
    from smca.minds import LADDER

    for name in LADDER:
        path = tmp_path / f"{name}.smca"
        save_minds([build_mind(name, seed=1)], path)
        fresh = [build_mind(name, seed=2)]
        load_minds(fresh, path)
        save_minds(fresh, tmp_path / f"{name}-again.smca")
        load_minds([build_mind(name, seed=3)], tmp_path / f"{name}-again.smca")


def test_a_learner_member_is_staged_once_for_many_robots(tmp_path, monkeypatch):
    path = tmp_path / "learning.smca"
    save_minds([build_mind("learning", seed=0)], path)
    calls = []
    extract = BoundedZip.extract
    monkeypatch.setattr(
        BoundedZip,
        "extract",
        lambda self, name, target, names=None: (
            calls.append(name) or extract(self, name, target, names)
        ),
    )
    minds = [build_mind("learning", seed=seed) for seed in range(8)]
    load_minds(minds, path)
    assert calls == ["minds/0/learners/q_learner"]
    learners = {id(mind.agent("q_learner").learner) for mind in minds}
    assert len(learners) == 8  # each robot still learns on its own


def test_a_tensor_must_own_the_storage_its_shape_claims():
    check_tensor_storage({"a": torch.zeros(4, 3), "b": [torch.zeros(2)[1:]], "c": 3})
    with pytest.raises(CheckpointError, match="view over"):
        check_tensor_storage({"replay": {"states": torch.zeros(1, 3).expand(1000, 3)}})
    with pytest.raises(CheckpointError, match="max_array_bytes"):
        check_tensor_storage({"states": torch.zeros(1, 36).expand(200_000_000, 36)})


def _strict(text: str):
    def refuse(name: str):
        raise ValueError(f"{name} in strict JSON")

    return json.loads(text, parse_constant=refuse)


def test_json_summaries_are_strict_json(tmp_path):
    from smca_experiments.report import write_json

    write_json(
        tmp_path / "x.json", {"nan": math.nan, "inf": [np.float32(np.inf)], "n": np.int64(3)}
    )
    assert _strict((tmp_path / "x.json").read_text()) == {"nan": None, "inf": [None], "n": 3}
    smca = Path(sys.executable).with_name("smca")
    done = subprocess.run(
        [str(smca), "run", "classic", "--cycles", "5", "--robots", "1", "--json", "out.json"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=1800,
    )
    assert done.returncode == 0, done.stderr
    summary = _strict((tmp_path / "out.json").read_text())["summary"]
    assert summary["cycles"] == 5
