"""World conditions: scarcity and regrowth, hazards, patches, and shifts during an episode.

Each field is checked on what the world does: counts at reset, respawn rates, where items
are placed and grow back, and that a shift changes the world at the cycle and in the way
its config says, and at no other.
"""

from __future__ import annotations

import numpy as np
import pytest

from fungus_world import FungusWorld, WorldConfig
from fungus_world.classic import WorldShift
from fungus_world.errors import ConfigError

FOOD = ("standard_fungus", "small_fungus")
STILL = {"energy_start": 100.0, "base_cost": 0.0, "move_cost": 0.0}
"""A robot that stays put and never dies: only the world changes the grid."""


def count(world: FungusWorld, kind: str) -> int:
    return int((world.grid == world.legend[kind]).sum())


def cells_of(world: FungusWorld, kinds) -> set[tuple[int, int]]:
    codes = [world.legend[k] for k in kinds]
    return {tuple(c) for c in np.argwhere(np.isin(world.grid, codes)).tolist()}


def stay(world: FungusWorld, cycles: int) -> None:
    for _ in range(cycles):
        world.step([None] * world.n_robots)


def within(cells, centres, radius: int) -> bool:
    centres = np.asarray(centres)
    return all((np.abs(centres - np.array(cell)).max(axis=1) <= radius).any() for cell in cells)


# -- scarcity, regrowth, hazards ----------------------------------------------------------


def test_defaults_are_the_kind_table():
    config = WorldConfig()
    assert config.counts() == {
        name: (40 if spec.count is None else spec.count) for name, spec in config.kinds.items()
    }
    assert config.respawn_rates() == {n: s.respawn_rate for n, s in config.kinds.items()}
    assert config.clustered() == () and config.shifts == ()


@pytest.mark.parametrize("abundance", [0.0, 0.25, 0.5, 2.0])
def test_food_abundance_scales_only_the_food_placed_at_reset(abundance):
    world = FungusWorld(WorldConfig(food_abundance=abundance), seed=3)
    for kind in FOOD:
        assert count(world, kind) == round(12 * abundance)
    assert count(world, "bad_fungus") == 6 and count(world, "ore") == 10
    assert world.metrics.available_value == WorldConfig().counts()["ore"] + 4 * 5 + 4 * 3


def test_food_regrowth_scales_the_food_respawn_rates_and_zero_means_none_grows():
    rates = WorldConfig(food_regrowth=0.5).respawn_rates()
    assert rates["standard_fungus"] == rates["small_fungus"] == pytest.approx(0.01)
    assert rates["bad_fungus"] == 0.01 and rates["medicine"] == 0.005
    world = FungusWorld(WorldConfig(food_regrowth=0.0, **STILL), seed=1)
    food = cells_of(world, FOOD)
    stay(world, 300)
    assert cells_of(world, FOOD) == food
    grows = FungusWorld(WorldConfig(food_regrowth=5.0, **STILL), seed=1)
    stay(grows, 100)
    assert len(cells_of(grows, FOOD)) > len(food) + 20


@pytest.mark.parametrize("density", [0.0, 0.5, 3.0])
def test_hazard_density_scales_bad_fungus_count_and_respawn(density):
    config = WorldConfig(hazard_density=density)
    world = FungusWorld(config, seed=2)
    assert count(world, "bad_fungus") == round(6 * density)
    assert config.respawn_rates()["bad_fungus"] == pytest.approx(0.01 * density)
    assert all(count(world, kind) == 12 for kind in FOOD)


# -- patches ------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_clustered_items_lie_and_grow_back_inside_the_patches(seed):
    config = WorldConfig(
        clusters=3, cluster_radius=1, clustered_kinds=FOOD, food_regrowth=10.0, **STILL
    )
    world = FungusWorld(config, seed=seed)
    centres = world.patch_centres
    assert centres.shape == (3, 2)
    food = cells_of(world, FOOD)
    assert within(food, centres, 1)
    # 24 fungus fit in three 3x3 patches only if the patches hold them; the rest spill over
    assert len(food) == 24
    stay(world, 40)
    grown = cells_of(world, FOOD) - food
    assert grown and within(grown, centres, 1)
    # kinds that are not clustered stay spread out
    assert not within(cells_of(world, ("ore", "golden_ore", "crystal")), centres, 1)


def test_spillover_from_full_patches_is_placed_and_counted():
    config = WorldConfig(clusters=1, cluster_radius=1, **STILL)
    world = FungusWorld(config, seed=0)
    placed = sum(count(world, kind) for kind in config.clustered())
    assert placed == sum(config.counts()[kind] for kind in config.clustered())
    patch = {
        (r, c)
        for r in range(world.patch_centres[0][0] - 1, world.patch_centres[0][0] + 2)
        for c in range(world.patch_centres[0][1] - 1, world.patch_centres[0][1] + 2)
    }
    items = cells_of(world, config.clustered())
    assert patch & {(r, c) for r in range(20) for c in range(20)} <= items | {
        tuple(p) for p in world.positions.tolist()
    } | {tuple(c) for c in np.argwhere(world.grid == world.legend["block"]).tolist()}


def test_a_clustered_world_is_mostly_bare_and_differs_from_a_uniform_one():
    uniform = FungusWorld(WorldConfig(), seed=5)
    patchy = FungusWorld(WorldConfig(clusters=2, cluster_radius=2), seed=5)
    window = 7  # the default perception window

    def bare_windows(world):
        items = np.isin(world.grid, [world.legend[k] for k in world.config.clustered() or FOOD])
        sums = np.lib.stride_tricks.sliding_window_view(items, (window, window)).sum(axis=(2, 3))
        return float((sums == 0).mean())

    assert bare_windows(patchy) > 0.3 > bare_windows(uniform)


# -- shifts -------------------------------------------------------------------------------


def still_world(**changes) -> FungusWorld:
    kinds = {name: {"respawn_rate": 0.0} for name in FOOD + ("bad_fungus", "medicine")}
    return FungusWorld(WorldConfig(kinds=kinds, **STILL, **changes), seed=9)


@pytest.mark.parametrize("at", [1, 7, 30])
def test_food_moves_at_the_cycle_the_shift_names_and_not_before(at):
    world = still_world(shifts=[WorldShift(cycle=at, relocate=FOOD)])
    food, others = cells_of(world, FOOD), cells_of(world, ("ore", "bad_fungus", "block"))
    for cycle in range(1, at):
        stay(world, 1)
        assert world.cycle == cycle and cells_of(world, FOOD) == food
    stay(world, 1)
    assert world.cycle == at
    moved = cells_of(world, FOOD)
    assert moved != food and len(moved) == len(food)
    assert [count(world, kind) for kind in FOOD] == [12, 12]
    assert cells_of(world, ("ore", "bad_fungus", "block")) == others
    stay(world, 10)
    assert cells_of(world, FOOD) == moved  # once only


def test_in_a_clustered_world_relocated_food_grows_in_new_patches():
    world = FungusWorld(
        WorldConfig(
            clusters=2,
            cluster_radius=1,
            clustered_kinds=FOOD,
            food_abundance=0.5,
            shifts=[WorldShift(cycle=5, relocate=FOOD)],
            **STILL,
        ),
        seed=4,
    )
    before = world.patch_centres
    stay(world, 5)
    after = world.patch_centres
    assert not np.array_equal(before, after)
    assert within(cells_of(world, FOOD), after, 1)


def test_a_shift_in_a_world_without_free_ground_still_draws_its_patches():
    """Every cell but the robot's holds medicine: the moved kind's new patches lie under
    items (without them the clustered kinds would grow anywhere)."""
    empty = {"count": 0, "respawn_rate": 0.0}
    kinds = {kind: empty for kind in (*FOOD, "bad_fungus", "ore", "golden_ore", "crystal")}
    config = WorldConfig.from_mapping(
        {
            "size": 3, "block_fraction": 0.0, **STILL, "clusters": 2, "cluster_radius": 0,
            "clustered_kinds": ["medicine", "standard_fungus"],
            "kinds": {**kinds, "medicine": {"count": 8, "respawn_rate": 0.5}},
            "shifts": [{"cycle": 2, "relocate": ["standard_fungus"]}],
        }
    )  # fmt: skip
    world = FungusWorld(config, seed=0)
    assert count(world, "medicine") == 8
    stay(world, 3)
    assert world.patch_centres.shape == (2, 2)


def test_regrowth_shifts_change_the_rates_at_their_cycles():
    world = FungusWorld(
        WorldConfig(
            food_regrowth=4.0,
            shifts=[
                WorldShift(cycle=10, food_regrowth=0.0),
                WorldShift(cycle=20, food_regrowth=1.0),
            ],
            **STILL,
        ),
        seed=0,
    )
    assert world.respawn_rates["standard_fungus"] == pytest.approx(0.08)
    stay(world, 9)
    assert world.respawn_rates["standard_fungus"] == pytest.approx(0.08)
    stay(world, 1)
    assert world.respawn_rates["standard_fungus"] == 0.0
    assert world.respawn_rates["bad_fungus"] == pytest.approx(0.01)
    food = cells_of(world, FOOD)
    stay(world, 9)
    assert cells_of(world, FOOD) == food  # nothing grew while the rate was 0
    stay(world, 1)
    assert world.respawn_rates["standard_fungus"] == pytest.approx(0.02)
    world.reset()
    assert world.respawn_rates["standard_fungus"] == pytest.approx(0.08)  # each episode anew


def test_a_shifting_world_is_deterministic():
    config = WorldConfig(clusters=3, shifts=[WorldShift(cycle=4, relocate=FOOD)], **STILL)
    a, b = FungusWorld(config, seed=8), FungusWorld(config, seed=8)
    stay(a, 6)
    stay(b, 6)
    assert np.array_equal(a.grid, b.grid)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"clustered_kinds": ["gold"]}, "clustered_kinds"),
        ({"clustered_kinds": ["block"]}, "clustered_kinds"),
        ({"shifts": [{"cycle": 5, "relocate": ["unobtainium"]}]}, "relocate"),
        ({"shifts": [{"cycle": 9}, {"cycle": 5}]}, "increasing"),
        ({"shifts": [{"cycle": 0}]}, "cycle"),
        ({"food_abundance": -1}, "food_abundance"),
        ({"clusters": -2}, "clusters"),
    ],
)
def test_bad_conditions_get_one_clear_message(changes, message):
    with pytest.raises(ConfigError, match=message):
        WorldConfig.from_mapping(changes)


def test_conditions_load_from_toml(tmp_path):
    path = tmp_path / "world.toml"
    path.write_text(
        "food_abundance = 0.5\nclusters = 3\n"
        '[[shifts]]\ncycle = 100\nrelocate = ["standard_fungus"]\nfood_regrowth = 0.5\n'
    )
    config = WorldConfig.from_file(path)
    assert config.food_abundance == 0.5 and config.clusters == 3
    assert config.shifts == (
        WorldShift(cycle=100, relocate=("standard_fungus",), food_regrowth=0.5),
    )
