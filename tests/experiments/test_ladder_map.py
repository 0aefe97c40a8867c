"""The ladder map: a declared grid, paired statistics per condition, and its files."""

from __future__ import annotations

import math

import pytest
from smca_experiments.ladder_map import (
    GRID,
    UPPER_LAYERS,
    LadderGrid,
    RunSize,
    heat_map,
    load_grid,
    map_specs,
    markdown_report,
    summarise_map,
    wins,
)

from fungus_world.classic import WorldConfig
from fungus_world.errors import ConfigError
from smca.minds import LADDER

TINY = LadderGrid(
    conditions=[
        {"name": "plain", "default": True},
        {"name": "lean", "world": {"food_abundance": 0.5}, "decision_costs": {"metacontrol": 0}},
    ]
)


def records_for(grid: LadderGrid, size: RunSize, value) -> list[dict]:
    """Fake finished runs: ``value(condition, mind, seed index)`` -> (life, efficiency)."""
    out = []
    for spec in map_specs(grid, size, LADDER):
        seed_index = sorted({s.seed for s in map_specs(grid, size, LADDER)}).index(spec.seed)
        life, efficiency = value(spec.config["condition"], spec.config["mind"], seed_index)
        result = {
            "life_expectancy": life,
            "efficiency": efficiency,
            "resources_collected": 1,
            "decision_cost": 0.0,
        }
        out.append({"config": spec.config, "seed": spec.seed, "result": result})
    return out


def test_the_committed_grid_is_declared_with_the_default_world_and_six_or_more_conditions():
    grid = load_grid(GRID)
    assert len(grid.conditions) >= 6
    (default,) = [c for c in grid.conditions if c.default]
    assert default.world == {} and default.decision_costs is None
    for condition in grid.conditions:
        WorldConfig.from_mapping(condition.world)
        assert condition.description
    assert grid.full.seeds >= 20


def test_specs_pair_every_mind_on_the_same_seeds_in_every_condition():
    size = RunSize(seeds=3, cycles=20, train_episodes=1)
    specs = map_specs(TINY, size, LADDER)
    assert len(specs) == 2 * len(LADDER) * 3
    seeds = {(s.config["condition"], s.config["mind"]): set() for s in specs}
    for s in specs:
        seeds[(s.config["condition"], s.config["mind"])].add(s.seed)
    assert len({frozenset(v) for v in seeds.values()}) == 1
    lean = [s for s in specs if s.config["condition"] == "lean"][0]
    assert lean.config["world"] == {"food_abundance": 0.5}
    assert lean.config["decision_costs"] == {"metacontrol": 0}
    plain = [s for s in specs if s.config["condition"] == "plain"][0]
    assert "world" not in plain.config and "decision_costs" not in plain.config


def test_a_condition_can_keep_the_learners_exploring_in_the_measured_life():
    grid = LadderGrid(
        conditions=[
            {"name": "plain", "default": True},
            {"name": "exploring", "explore_when_measured": True},
        ]
    )
    specs = map_specs(grid, RunSize(seeds=2, cycles=20, train_episodes=1), LADDER)
    by_condition = {s.config["condition"]: s.config for s in specs}
    assert by_condition["exploring"]["explore_when_measured"] is True
    assert "explore_when_measured" not in by_condition["plain"]


def test_paired_statistics_per_condition_match_a_hand_computation():
    size = RunSize(seeds=4, cycles=20, train_episodes=0)
    lives = {
        "reflexive": [10.0, 10.0, 10.0, 10.0],
        "reactive": [15.0, 16.0, 15.0, 16.0],
        "deliberative": [1.0, 2.0, 4.0, 3.0],
        "learning": [3.0, 5.0, 4.0, 8.0],
        "metacontrol": [10.0, 10.0, 10.0, 10.0],
        "metacognition": [10.0, 10.0, 10.0, 10.0],
    }

    def value(condition, mind, i):
        life = lives[mind][i]
        efficiency = 0.5 if mind != "metacontrol" else [0.6, 0.7, 0.5, 0.9][i]
        return (life + (1.0 if condition == "lean" else 0.0), efficiency)

    summary = summarise_map(TINY, size, records_for(TINY, size, value), LADDER)
    assert [c["name"] for c in summary["conditions"]] == ["plain", "lean"]
    for condition in summary["conditions"]:
        assert set(condition["comparisons"]) == set(UPPER_LAYERS)
        learning = condition["comparisons"]["learning"]["life_expectancy"]
        # differences 2, 3, 0, 5: mean 2.5, standard error sqrt(13/12), 3 degrees of freedom
        theta = math.atan(2.5 / math.sqrt(13 / 12) / math.sqrt(3))
        p = 2 * (0.5 - (theta + math.sin(theta) * math.cos(theta)) / math.pi)
        assert learning["diff"] == pytest.approx(2.5) and learning["p"] == pytest.approx(p)
        half = 3.182446305284263 * math.sqrt(13 / 12)
        assert learning["low"] == pytest.approx(2.5 - half)
        assert learning["high"] == pytest.approx(2.5 + half)
        meta = condition["comparisons"]["metacontrol"]["efficiency"]
        assert meta["diff"] == pytest.approx(0.175) and meta["interval"] == "t"
        # differences 0.1, 0.2, 0, 0.4: the paired t interval, the same method as its p
        half = 3.182446305284263 * math.sqrt(0.0291666 / 4)
        assert meta["low"] == pytest.approx(0.175 - half, abs=1e-4)
        assert meta["family"] == "primary" and not meta["duplicate_of_default"]
        assert condition["comparisons"]["metacognition"]["efficiency"]["diff"] == pytest.approx(
            -0.175
        )
        assert condition["minds"]["learning"]["life_expectancy"]["n"] == 4
    lean = summary["conditions"][1]
    assert lean["world"] == {"food_abundance": 0.5} and not lean["default"]
    # reactive gains 5, 6, 5, 6 and metacontrol 7, 5, 6, 2 cycles: both p < 0.05 raw, but
    # over the family of 20 tests only reactive's survives Holm; learning's 2, 3, 0, 5 has
    # p = 0.096 and metacontrol's efficiency gain p = 0.13: no win there either
    meta_life = summary["conditions"][0]["comparisons"]["metacontrol"]["life_expectancy"]
    assert meta_life["p"] < 0.05 <= meta_life["p_holm"] and not meta_life["survives"]
    assert summary["families"]["primary"]["tests"] == 20
    won = wins(summary)
    assert won["reactive"] == ["plain", "lean"]
    assert won["deliberative"] == won["learning"] == won["metacontrol"] == []
    assert won["metacognition"] == []


def test_report_and_heat_map_name_every_condition(tmp_path):
    size = RunSize(seeds=3, cycles=20, train_episodes=0)
    summary = summarise_map(
        TINY,
        size,
        records_for(TINY, size, lambda c, m, i: (10.0 + i * LADDER.index(m), 0.5)),
        LADDER,
    )
    summary["grid"] = "tiny.toml"
    text = markdown_report(summary)
    for name in ("plain (default)", "lean"):
        assert name in text
    assert "n = 3" in text and "Student-t" in text and "Holm" in text
    png = heat_map(tmp_path / "map.png", summary)
    assert png.stat().st_size > 5000


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        ({"conditions": []}, "conditions"),
        ({"conditions": [{"name": "a"}]}, "default"),
        ({"conditions": [{"name": "a", "default": True}, {"name": "a"}]}, "distinct"),
        ({"conditions": [{"name": "a b", "default": True}]}, "name"),
        ({"conditions": [{"name": "a", "default": True, "world": {"clusters": -1}}]}, "clusters"),
        (
            {"conditions": [{"name": "a", "default": True, "decision_costs": {"brain": 1}}]},
            "brain",
        ),
        ({"full": {"seeds": 1}, "conditions": [{"name": "a", "default": True}]}, "seeds"),
    ],
)
def test_a_bad_grid_gets_one_clear_message(grid, message):
    with pytest.raises(ConfigError, match=message):
        LadderGrid.from_mapping(grid)
