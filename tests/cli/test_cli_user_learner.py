"""``smca run classic --save/--load`` with a mind whose learner is a user's registered
class."""

from __future__ import annotations

import json
import shutil
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

MIND = """
name = "bandit"
base = "learning"

[[layers.learning.agents]]
type = "user_bandit:BanditController"
learner = { kind = "full_bandit", n_actions = 7 }
"""


def test_save_and_load_a_mind_with_a_registered_user_learner(smca, tmp_path):
    shutil.copy(REPO / "tests" / "learning" / "user_bandit.py", tmp_path / "user_bandit.py")
    (tmp_path / "bandit.toml").write_text(MIND)
    env = {"PYTHONPATH": str(tmp_path)}
    run = ("run", "classic", "--mind-config", "bandit.toml", "--cycles", "60")
    saved = smca(*run, "--save", "bandit.smca", env=env)
    assert saved.returncode == 0, saved.stderr
    with zipfile.ZipFile(tmp_path / "bandit.smca") as archive:
        manifest = json.loads(archive.read("manifest.json"))
        learner = manifest["minds"][0]["agents"]["q_learner"]["learner"]
        stored = json.loads(archive.read(learner["member"]))
    assert learner["class"] == "FullBandit" and learner["kind"] == "full_bandit"
    assert stored["steps"] > 0
    loaded = smca(*run, "--load", "bandit.smca", env=env)
    assert loaded.returncode == 0, loaded.stderr
    other = smca("run", "classic", "--mind", "learning", "--load", "bandit.smca", env=env)
    assert other.returncode == 2
    assert "'bandit'" in other.stderr and len(other.stderr.strip().splitlines()) == 1
