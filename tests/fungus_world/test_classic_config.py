"""WorldConfig: defaults, loading from TOML and JSON, one-line errors naming field and file."""

from __future__ import annotations

import json

import pytest

from fungus_world import ConfigError, WorldConfig
from fungus_world.classic import DEFAULT_KINDS, KindSpec


def test_defaults_follow_the_notes_table():
    cfg = WorldConfig()
    assert cfg.shape == (20, 20)
    assert cfg.robots == 1
    assert cfg.counts() == {
        "block": 40,
        "standard_fungus": 12,
        "small_fungus": 12,
        "bad_fungus": 6,
        "ore": 10,
        "golden_ore": 4,
        "crystal": 4,
        "medicine": 3,
    }
    kinds = cfg.kinds
    assert kinds["standard_fungus"].energy_delta == 10 and kinds["small_fungus"].energy_delta == 5
    assert kinds["bad_fungus"].energy_delta == -10 and kinds["bad_fungus"].diseases
    assert kinds["medicine"].cures
    assert [kinds[k].score for k in ("ore", "golden_ore", "crystal")] == [1, 5, 3]
    assert kinds["ore"].respawn_rate == 0 and kinds["standard_fungus"].respawn_rate == 0.02
    assert (cfg.energy_start, cfg.energy_cap) == (50, 100)
    assert (cfg.base_cost, cfg.move_cost, cfg.disease_cost) == (1, 1, 1)
    assert (cfg.radius, cfg.min_radius, cfg.max_radius, cfg.max_cycles) == (3, 1, 5, 500)
    assert cfg.charge_decision_cost and not cfg.respawn_dead and cfg.record_energy_trace


def test_loads_from_toml(tmp_path):
    path = tmp_path / "world.toml"
    path.write_text(
        "size = 12\nrobots = 3\nheight = 8\n\n[kinds.ore]\ncount = 7\n\n"
        "[kinds.stone]\ncount = 2\nblocks = true\n"
    )
    cfg = WorldConfig.from_file(path)
    assert cfg.shape == (8, 12) and cfg.robots == 3
    assert cfg.kinds["ore"] == KindSpec(count=7, score=1.0)  # the rest of ore kept
    assert cfg.kinds["stone"].blocks and list(cfg.kinds)[-1] == "stone"
    assert cfg.kinds["crystal"] == DEFAULT_KINDS["crystal"]


def test_loads_from_json_and_a_section(tmp_path):
    path = tmp_path / "run.json"
    path.write_text(json.dumps({"world": {"size": 10, "max_cycles": 50}}))
    cfg = WorldConfig.from_file(path, section="world")
    assert cfg.size == 10 and cfg.max_cycles == 50
    again = WorldConfig.from_mapping(json.loads(json.dumps(cfg.model_dump())))
    assert again == cfg


def _one_line_error(call) -> str:
    with pytest.raises(ConfigError) as info:
        call()
    message = str(info.value)
    assert "\n" not in message
    return message


def test_bad_value_names_file_and_field(tmp_path):
    path = tmp_path / "world.toml"
    path.write_text("size = 0\n")
    message = _one_line_error(lambda: WorldConfig.from_file(path))
    assert message == f"{path}: size: Input should be greater than 0"


def test_unknown_field_is_named(tmp_path):
    path = tmp_path / "world.toml"
    path.write_text("size = 10\ncolour = 'red'\n\n[kinds.ore]\nshine = 1\n")
    message = _one_line_error(lambda: WorldConfig.from_file(path))
    assert message.startswith(f"{path}: ")
    assert "colour: Extra inputs are not permitted" in message
    assert "kinds.ore.shine: Extra inputs are not permitted" in message


def test_not_toml(tmp_path):
    path = tmp_path / "world.toml"
    path.write_text("size = = 3\n[broken\n")
    message = _one_line_error(lambda: WorldConfig.from_file(path))
    assert message.startswith(f"{path}: not valid TOML: ")


def test_not_json_and_unknown_format(tmp_path):
    path = tmp_path / "world.json"
    path.write_text("{size: 3")
    assert _one_line_error(lambda: WorldConfig.from_file(path)).startswith(
        f"{path}: not valid JSON: "
    )
    other = tmp_path / "world.yaml"
    other.write_text("size: 3")
    assert "unknown config format" in _one_line_error(lambda: WorldConfig.from_file(other))


def test_missing_file(tmp_path):
    path = tmp_path / "nowhere.toml"
    assert _one_line_error(lambda: WorldConfig.from_file(path)) == f"{path}: no such file"


def test_missing_section(tmp_path):
    path = tmp_path / "run.toml"
    path.write_text("[other]\nsize = 3\n")
    assert "no [world] table" in _one_line_error(lambda: WorldConfig.from_file(path, "world"))


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"size": 4, "robots": 20}, "robots:"),
        ({"radius": 9}, "radius:"),
        ({"energy_start": 200}, "energy_start:"),
        ({"block_fraction": 1.0}, "block_fraction:"),
        ({"kinds": {"empty": {"count": 1}}}, "kinds:"),
        ({"kinds": {"ore": {"blocks": True}}}, "kinds.ore:"),
    ],
)
def test_cross_field_errors_name_the_field(changes, field):
    message = _one_line_error(lambda: WorldConfig.from_mapping(changes, source="w.toml"))
    assert message.startswith(f"w.toml: {field}")


def test_constructor_raises_config_error_too():
    assert _one_line_error(lambda: WorldConfig(size=0)) == "size: Input should be greater than 0"
    assert isinstance(ConfigError("x"), ValueError)


def test_updated_validates_and_merges_kinds():
    cfg = WorldConfig(kinds={"stone": {"blocks": True, "count": 3}})
    changed = cfg.updated(robots=2, kinds={"ore": {"count": 1}})
    assert changed.robots == 2 and changed.kinds["ore"].count == 1 and "stone" in changed.kinds
    with pytest.raises(ConfigError):
        cfg.updated(size=-1)


def test_scaled_keeps_the_default_density():
    cfg = WorldConfig.scaled(200, 50)
    assert cfg.shape == (200, 200) and cfg.robots == 50
    assert cfg.counts()["ore"] == 1000 and cfg.counts()["block"] == 4000
    assert cfg.kinds["standard_fungus"].respawn_rate == pytest.approx(2.0)
    assert cfg.kinds["golden_ore"].score == 5
    small = WorldConfig.scaled(10, 1, max_cycles=7)
    assert small.counts()["standard_fungus"] == 3 and small.max_cycles == 7
