"""A learner kind named ``"module:name"`` in a mind config: the module is imported by the
rule of ``"module:Class"`` agent types and must register the kind; every mistake is one
line naming it."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

import smca.learning.registry as registry
from smca.core import MindError
from smca.learning import make_learner
from smca.mindconfig import mind_spec_from_mapping

HERE = Path(__file__).resolve().parent


def mind_with(kind: str):
    return mind_spec_from_mapping(
        {
            "base": "learning",
            "layers": {
                "learning": {
                    "agents": [
                        {"type": "ControllerLearner", "learner": {"kind": kind, "n_actions": 7}},
                        "ValueLearner",
                    ]
                }
            },
        }
    )


@pytest.fixture
def user_folder(tmp_path, monkeypatch):
    """A working folder with the user's module ``lab_bandits.py``, registering lab_bandit
    (the registry and the imported modules are as before once the test ends)."""
    source = (HERE / "user_bandit.py").read_text().replace('"full_bandit"', '"lab_bandit"')
    (tmp_path / "lab_bandits.py").write_text(source)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(registry, "_REGISTERED", dict(registry._REGISTERED))
    yield tmp_path
    sys.modules.pop("lab_bandits", None)


def test_module_and_name_import_the_module_and_build_its_learner(user_folder):
    assert "lab_bandits" not in sys.modules
    mind = mind_with("lab_bandits:lab_bandit").build(seed=0)
    learner = mind.agent("q_learner").learner
    assert type(learner).__name__ == "FullBandit" and learner.n_actions == 7
    assert type(learner).__module__ == "lab_bandits"
    # once imported, the plain name finds it too
    assert type(make_learner({"kind": "lab_bandit", "n_actions": 2})) is type(learner)


def test_a_name_the_module_does_not_register_is_named(user_folder):
    with pytest.raises(MindError, match="registers no learner kind 'bandit'.*'lab_bandit'"):
        mind_with("lab_bandits:bandit").build(seed=0)


def test_a_module_outside_the_working_folder_is_not_imported(user_folder):
    with pytest.raises(MindError, match="learner kind 'no_such_module:x': no module"):
        make_learner({"kind": "no_such_module:x", "n_actions": 2})


def test_a_standard_library_module_is_refused_unimported(user_folder):
    with pytest.raises(MindError, match="standard library"):
        make_learner({"kind": "antigravity:x", "n_actions": 2})


def test_an_unknown_plain_kind_is_one_line_with_the_fix(user_folder):
    with pytest.raises(MindError) as caught:
        mind_with("softmaxx").build(seed=0)
    text = str(caught.value)
    assert "\n" not in text and "https://" not in text and "type=" not in text
    assert "'softmaxx'" in text and 'kind = "module:name"' in text
