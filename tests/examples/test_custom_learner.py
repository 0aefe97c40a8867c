"""examples/custom_learner.py and the mind config beside it: a learner of one's own, named
from a mind config by ``module:name``, run, saved and loaded through the real command."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from smca.testing import check_learner

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def smca_in_examples(smca_command: list[str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*smca_command, *args],
        cwd=EXAMPLES,
        capture_output=True,
        text=True,
        timeout=1800,
        env={**os.environ, "COLUMNS": "200"},
    )


def test_the_mind_config_runs_saves_and_loads_the_learner(tmp_path):
    command = [str(Path(sys.executable).with_name("smca"))]
    if not Path(command[0]).exists():
        pytest.skip("the smca console script is not installed (pip install -e .)")
    run = ("run", "classic", "--mind-config", "custom_learner.toml", "--cycles", "120")
    saved = smca_in_examples(command, *run, "--save", str(tmp_path / "m.smca"))
    assert saved.returncode == 0, saved.stderr
    with zipfile.ZipFile(tmp_path / "m.smca") as archive:
        manifest = json.loads(archive.read("manifest.json"))
        learner = manifest["minds"][0]["agents"]["q_learner"]["learner"]
        stored = json.loads(archive.read(learner["member"]))
    assert (learner["class"], learner["kind"]) == ("SoftmaxQLearner", "softmax")
    assert stored["steps"] > 0 and stored["table"]
    loaded = smca_in_examples(command, *run, "--load", str(tmp_path / "m.smca"))
    assert loaded.returncode == 0, loaded.stderr


def test_the_learner_keeps_the_protocol_and_round_trips(tmp_path, monkeypatch):
    monkeypatch.chdir(EXAMPLES)
    from smca.learning import make_learner

    learner = make_learner({"kind": "custom_learner:softmax", "n_actions": 3, "seed": 1})
    check_learner(learner, np.array([1.0, 0.0, 2.0]))
    observation = np.array([1.0, 0.0, 2.0])
    for _ in range(30):
        action = learner.act(observation)
        learner.observe(observation, action, 1.0 if action == 2 else -1.0, observation)
    assert learner.greedy(observation) == 2
    learner.epsilon = 0.0  # a layer that stops its exploring makes it greedy
    assert {learner.act(observation) for _ in range(20)} == {2}
    learner.save(tmp_path / "softmax.json")
    again = type(learner).load(tmp_path / "softmax.json")
    assert np.array_equal(again.q_values(observation), learner.q_values(observation))
    assert again.steps == learner.steps
    # once its module is imported, the plain registered name builds it too
    assert type(make_learner({"kind": "softmax", "n_actions": 2})) is type(learner)


def test_the_script_runs_both_learners():
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / "custom_learner.py")],
        capture_output=True,
        text=True,
        timeout=1800,
        env={**os.environ, "PYTHONPATH": str(EXAMPLES.parent)},
    )
    assert done.returncode == 0, done.stderr[-3000:]
    lines = done.stdout.strip().splitlines()
    assert lines[0].startswith("softmax   learner SoftmaxQLearner")
    assert lines[1].startswith("qlearning learner TabularQLearner")
