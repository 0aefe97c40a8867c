"""Mistakes in world and mind configs that used to pass silently: each is one line naming
the culprit (and the fix), exit 2."""

from __future__ import annotations

import json

import pytest


def refused(done) -> str:
    assert done.returncode == 2, done.stdout
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    return lines[0]


def test_a_misspelt_kind_in_a_world_config_is_refused(smca, tmp_path):
    (tmp_path / "world.toml").write_text("[kinds.standard_fungis]\ncount = 30\n")
    line = refused(smca("run", "classic", "--config", "world.toml", "--cycles", "5"))
    assert "world.toml" in line and "'standard_fungis' is not a kind" in line
    assert "did you mean 'standard_fungus'?" in line and "a new kind needs" in line


def test_a_new_kind_with_a_count_and_an_effect_is_added(smca, tmp_path):
    (tmp_path / "world.toml").write_text("[kinds.uranium]\ncount = 2\nscore = 9\n")
    done = smca("run", "classic", "--config", "world.toml", "--cycles", "5", "--json", "o.json")
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "o.json").read_text())["summary"]
    assert summary["available_value"] == 10 + 4 * 5 + 4 * 3 + 2 * 9


@pytest.mark.parametrize(
    ("agent", "named"),
    [
        ('{ type = "SeekKind", name = "gold", kinds = "golden_ore" }', 'kinds = ["golden_ore"]'),
        ('{ type = "AvoidHarm", kinds = "bad_fungus" }', 'kinds = ["bad_fungus"]'),
        (
            '{ type = "SeekKind", name = "gold", kinds = ["golden_ores"] }',
            "'gold' names the kind 'golden_ores', which this world has not (did you mean "
            "'golden_ore'?)",
        ),
    ],
)
def test_kind_names_in_a_mind_config_are_checked(smca, tmp_path, agent, named):
    (tmp_path / "mind.toml").write_text(
        f'base = "reactive"\n[layers.reactive]\nprepend = [{agent}]\n'
    )
    line = refused(smca("run", "classic", "--mind-config", "mind.toml", "--cycles", "5"))
    assert "mind.toml" in line and named in line


def test_a_mind_that_leaves_agents_unreachable_says_how_to_fix_it(smca, tmp_path):
    (tmp_path / "mind.toml").write_text(
        'base = "deliberative"\n[layers.deliberative]\nagents = ["BDIEat"]\n'
    )
    line = refused(smca("run", "classic", "--mind-config", "mind.toml", "--cycles", "5"))
    assert "not reachable from the top layer: seek_crystal (reactive)" in line
    assert 'the layer above (bdi_eat): dominates = [..., "seek_crystal"]' in line
