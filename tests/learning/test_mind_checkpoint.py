"""Whole-mind checkpoints: round trip, atomic writes, and refusal of bad or hostile files."""

from __future__ import annotations

import json
import os
import pickle
import zipfile

import numpy as np
import pytest

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import run_minds
from smca.checkpoint import VERSION, load_minds, save_minds
from smca.learning import CheckpointError
from smca.minds import build_mind


def trained_mind(seed: int = 0):
    mind = build_mind("metacognition", seed=seed)
    for episode in range(2):
        mind.reset(seed=episode)
        run_minds(FungusWorld(WorldConfig(), seed=100 + episode), [mind], 60)
    mind.agent("schema_training").klines[("low", "well", "ore")] = __import__(
        "collections"
    ).Counter({"bdi_collect_ore": 7})
    mind.agent("affect_norms").hunger_threshold = 0.65
    return mind


def q_table(mind):
    learner = mind.agent("q_learner").learner
    return np.array([learner.q_values(np.array(s, float)) for s in np.ndindex(3, 2, 6)])


def test_round_trip_restores_learner_klines_and_parameters(tmp_path):
    mind = trained_mind()
    path = tmp_path / "mind.smca"
    save_minds([mind], path)
    fresh = build_mind("metacognition", seed=0)
    assert not np.array_equal(q_table(fresh), q_table(mind))
    load_minds([fresh], path)
    assert np.array_equal(q_table(fresh), q_table(mind))
    assert fresh.agent("q_learner").learner.steps == mind.agent("q_learner").learner.steps
    assert fresh.agent("schema_training").klines == mind.agent("schema_training").klines
    assert fresh.agent("affect_norms").hunger_threshold == 0.65


def test_one_saved_mind_loads_into_every_robot(tmp_path):
    path = tmp_path / "mind.smca"
    save_minds([trained_mind()], path)
    team = [build_mind("metacognition", seed=s) for s in range(3)]
    load_minds(team, path)
    assert all(np.array_equal(q_table(team[0]), q_table(m)) for m in team[1:])


def test_a_team_checkpoint_needs_as_many_robots(tmp_path):
    path = tmp_path / "team.smca"
    save_minds([build_mind("learning", seed=s) for s in range(2)], path)
    with pytest.raises(CheckpointError, match="holds 2 minds, but 3 robots"):
        load_minds([build_mind("learning", seed=s) for s in range(3)], path)


def test_a_crash_while_writing_leaves_the_old_file(tmp_path, monkeypatch):
    path = tmp_path / "mind.smca"
    save_minds([build_mind("learning", seed=0)], path)
    before = path.read_bytes()
    mind = trained_mind()

    def crash(self, target):
        raise OSError("disk full")

    monkeypatch.setattr(type(mind.agent("q_learner").learner), "save", crash)
    with pytest.raises(OSError, match="disk full"):
        save_minds([mind], path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["mind.smca"]


def test_a_mismatched_mind_is_refused_and_left_alone(tmp_path):
    path = tmp_path / "mind.smca"
    save_minds([trained_mind()], path)
    other = build_mind("learning", seed=0)
    table = q_table(other)
    with pytest.raises(CheckpointError, match="differs from the 'learning' mind"):
        load_minds([other], path)
    assert np.array_equal(q_table(other), table)


def rewrite_manifest(path, change):
    with zipfile.ZipFile(path) as archive:
        members = {name: archive.read(name) for name in archive.namelist()}
    manifest = json.loads(members["manifest.json"])
    change(manifest)
    members["manifest.json"] = json.dumps(manifest).encode()
    with zipfile.ZipFile(path, "w") as archive:
        for name, data in members.items():
            archive.writestr(name, data)


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda p: p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 2]), "not a readable"),
        (lambda p: p.write_bytes(b"\x00garbage" * 50), "not a readable"),
        (lambda p: rewrite_manifest(p, lambda m: m.update(version=VERSION + 1)), "version"),
        (lambda p: rewrite_manifest(p, lambda m: m.update(format="other")), "not an smca mind"),
        (
            lambda p: rewrite_manifest(
                p, lambda m: m["minds"][0]["agents"]["q_learner"]["learner"].update(member="x")
            ),
            "missing",
        ),
    ],
)
def test_damaged_files_raise_one_clear_error(tmp_path, damage, message):
    path = tmp_path / "mind.smca"
    save_minds([trained_mind()], path)
    damage(path)
    with pytest.raises(CheckpointError, match=message):
        load_minds([build_mind("metacognition", seed=0)], path)


class _RunsACommand:
    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def test_a_hostile_pickle_is_refused_and_never_runs(tmp_path):
    marker = tmp_path / "ran"
    evil = tmp_path / "evil.smca"
    evil.write_bytes(pickle.dumps(_RunsACommand(marker)))
    with pytest.raises(CheckpointError):
        load_minds([build_mind("learning", seed=0)], evil)
    assert not marker.exists()


def test_a_hostile_learner_member_is_refused_and_never_runs(tmp_path):
    marker = tmp_path / "ran"
    path = tmp_path / "mind.smca"
    save_minds([build_mind("learning", seed=0)], path)
    with zipfile.ZipFile(path) as archive:
        manifest = archive.read("manifest.json")
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("manifest.json", manifest)
        archive.writestr("minds/0/learners/q_learner", pickle.dumps(_RunsACommand(marker)))
    with pytest.raises(CheckpointError):
        load_minds([build_mind("learning", seed=0)], path)
    assert not marker.exists()
