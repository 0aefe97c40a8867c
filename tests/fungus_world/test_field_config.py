"""FieldConfig: the task DAG, durations that depend on the cell, loading and one-line errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fungus_world import ConfigError
from fungus_world.field import (
    DEFAULT_TASKS,
    FieldConfig,
    FieldWorld,
    TaskSpec,
    build_map,
    duration_slots,
)


def _error(call) -> str:
    with pytest.raises(ConfigError) as info:
        call()
    message = str(info.value)
    assert "\n" not in message
    return message


def test_defaults_are_the_papers_field_and_pipeline():
    cfg = FieldConfig()
    assert cfg.size_m == 1000 and (cfg.rows, cfg.cols) == (20, 20) and cfg.cell_m == 50
    assert cfg.task_names == ("ploughing", "levelling", "manuring", "sowing")
    graph = cfg.pipeline()
    assert list(graph.edges) == [
        ("ploughing", "levelling"),
        ("levelling", "manuring"),
        ("manuring", "sowing"),
    ]
    assert cfg.n_robots == 8 and cfg.power_level == cfg.power_levels == 50  # eq. 1, L = 50
    assert cfg.slot_s == pytest.approx(50.0)  # one cell at 1 m/s
    assert cfg.radio.path_loss_model == "two_ray" and cfg.radio.foliage_enabled


def test_a_cyclic_pipeline_is_a_config_error():
    edges = [("ploughing", "levelling"), ("levelling", "sowing"), ("sowing", "ploughing")]
    message = _error(lambda: FieldConfig(edges=edges))
    assert message.startswith("edges: the task pipeline has a cycle")


@pytest.mark.parametrize(
    ("changes", "start"),
    [
        ({"edges": [("ploughing", "weeding")]}, "edges: 'weeding' is not a task"),
        ({"edges": [("sowing", "sowing")]}, "edges: 'sowing' cannot precede itself"),
        ({"tasks": [TaskSpec(name="a"), TaskSpec(name="a")], "edges": []}, "tasks: task names"),
        ({"tasks": [], "edges": []}, "tasks: the pipeline needs"),
        ({"rows": 1}, "rows: Input should be greater than or equal to 2"),
        ({"default_power_level": 51}, "default_power_level: must lie in 0..50"),
    ],
)
def test_bad_values_name_the_field(changes, start):
    assert _error(lambda: FieldConfig(**changes)).startswith(start)


def test_loads_a_user_pipeline_from_toml(tmp_path):
    path = tmp_path / "field.toml"
    path.write_text(
        "rows = 8\ncols = 6\nedges = [['ploughing', 'sowing']]\n\n"
        "[[tasks]]\nname = 'ploughing'\nrobots = 1\n\n"
        "[[tasks]]\nname = 'sowing'\nrobots = 3\nbase_slots = 2\n\n"
        "[radio]\nmax_tx_power_dbm = 15\n"
    )
    cfg = FieldConfig.from_file(path)
    assert cfg.task_names == ("ploughing", "sowing") and cfg.n_robots == 4
    assert cfg.tasks[1].base_slots == 2 and cfg.radio.max_tx_power_dbm == 15
    assert cfg.radio.path_loss_model == "two_ray"  # a [radio] table changes only its fields
    again = FieldConfig.from_mapping(json.loads(cfg.model_dump_json()))
    assert again == cfg


def test_file_errors_name_the_file_and_field(tmp_path):
    path = tmp_path / "field.toml"
    path.write_text("rows = 4\nedges = [['ploughing', 'levelling'], ['levelling', 'ploughing']]\n")
    assert _error(lambda: FieldConfig.from_file(path)).startswith(f"{path}: edges: the task")
    path.write_text("colour = 'green'\n")
    assert _error(lambda: FieldConfig.from_file(path)).startswith(f"{path}: colour: Extra")
    missing = tmp_path / "nope.json"
    assert _error(lambda: FieldConfig.from_file(missing)) == f"{missing}: no such file"


def test_wet_soil_ploughs_faster_as_documented():
    plough = DEFAULT_TASKS[0]
    assert plough.moisture_factor < 0
    moisture = np.linspace(0.0, 1.0, 11)
    slots = duration_slots(plough, moisture, 0.0)
    assert slots[0] == 9 and slots[5] == 6 and slots[-1] == 3  # 6 * (1 - (m - 0.5))
    assert np.all(np.diff(slots) <= 0)
    level = DEFAULT_TASKS[1]
    assert duration_slots(level, 0.5, 0.2) == 8  # 4 * (1 + 5 * 0.2)
    dry_fast = TaskSpec(name="x", base_slots=10, moisture_factor=2.0)
    assert duration_slots(dry_fast, 0.0, 0.0) == 1 and duration_slots(dry_fast, 1.0, 0.0) == 20


def test_the_map_durations_follow_each_cells_moisture_and_slope():
    cfg = FieldConfig(rows=12, cols=12)
    world = FieldWorld(cfg, seed=3)
    fmap = world.map
    for i, spec in enumerate(cfg.tasks):
        np.testing.assert_array_equal(
            fmap.durations[i], duration_slots(spec, fmap.moisture, fmap.slope)
        )
    wet = fmap.moisture > np.quantile(fmap.moisture, 0.75)
    dry = fmap.moisture < np.quantile(fmap.moisture, 0.25)
    assert fmap.durations[0][wet].mean() < fmap.durations[0][dry].mean()
    assert 0.0 <= fmap.moisture.min() and fmap.moisture.max() <= 1.0
    assert fmap.height_m.min() == 0.0 and fmap.height_m.max() > cfg.ridge_height_m


def test_the_map_is_fixed_by_the_seed_and_counts_match():
    cfg = FieldConfig()
    a = build_map(cfg, np.random.default_rng(1))
    b = build_map(cfg, np.random.default_rng(1))
    np.testing.assert_array_equal(a.cells, b.cells)
    np.testing.assert_array_equal(a.height_m, b.height_m)
    cells = 400
    assert (a.cells == 4).sum() == round(0.03 * cells)  # rocks
    assert (a.cells == 5).sum() == round(0.05 * cells)  # trees
    assert len(a.chargers) == cfg.chargers
