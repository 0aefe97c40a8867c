"""The BDI mind in the classic Fungus World: remembering, planning around walls, surviving."""

from __future__ import annotations

import pytest

pytest.importorskip("fungus_world.classic")

from fungus_world import FungusWorld, WorldConfig  # noqa: E402
from fungus_world.hosting import run_minds  # noqa: E402
from smca.deliberative.intentions import reconsiderations
from smca.deliberative.planning import mind_planner

# A long wall between the robot and a standard fungus 3 cells east: in view, but the
# reactive seeker cannot reach it inside its window; A* goes round through unseen rows.
WALLED_FUNGUS = """
............
....#.......
....#.......
....#.......
..0.#f......
....#.......
....#.......
....#.......
............
"""

# A row of bad fungus with one gap between the robot and the food.
BAD_ROW = """
..........
....0.....
..........
bbbbbbbb.b
..........
....f.....
"""

STILL = {
    name: {"respawn_rate": 0.0}
    for name in ("standard_fungus", "small_fungus", "bad_fungus", "medicine")
}


def run(make_mind, layout: str, cycles: int, energy: float = 25.0, seed: int = 0):
    config = WorldConfig(energy_start=energy, kinds=STILL)
    world = FungusWorld.from_layout(layout, config, seed=seed)
    world.reset()
    mind = make_mind(seed)
    metrics = run_minds(world, [mind], cycles=cycles).summary()
    return metrics, mind


def test_hungry_it_plans_around_a_wall_the_reactive_seeker_cannot_see_past(bdi_mind):
    metrics, mind = run(bdi_mind, WALLED_FUNGUS, cycles=14)
    assert metrics["eaten_standard_fungus_mean"] == 1
    reasons = [t.entries[0].reason for t in mind.trace]
    assert reasons[0].startswith("hungry (energy 25 < 30): standard fungus at (4, 5)")
    assert any("A* step" in r for r in reasons)
    planner = mind_planner(mind.state)
    assert 0 < planner.builds <= len(mind.trace)  # at most one grid per cycle's beliefs


def test_it_goes_through_the_gap_and_never_eats_bad_fungus(bdi_mind):
    metrics, mind = run(bdi_mind, BAD_ROW, cycles=12)
    assert metrics["eaten_bad_fungus_mean"] == 0 and metrics["cycles_diseased_mean"] == 0
    assert metrics["eaten_standard_fungus_mean"] == 1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_in_the_default_world_it_lives_collects_and_stays_healthy(bdi_mind, seed):
    world = FungusWorld(WorldConfig(), seed=seed)
    world.reset(seed)
    mind = bdi_mind(seed)
    metrics = run_minds(world, [mind]).summary()
    assert metrics["eaten_bad_fungus_mean"] == 0
    assert metrics["life_expectancy_mean"] >= 80
    assert metrics["efficiency"] >= 0.5
    assert any(r.outcome == "done" for r in reconsiderations(mind.state))
