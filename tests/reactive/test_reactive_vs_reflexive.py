"""The reactive layer earns its place: over 20 seeds of the default world it collects
more, lives longer and eats less bad fungus than the reflexive mind alone."""

from __future__ import annotations

import numpy as np

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import mind_seeds, run_minds
from smca.minds import build_mind


def lives(mind_name: str, seeds: range) -> dict[str, np.ndarray]:
    collected, life, bad = [], [], []
    for seed in seeds:
        world = FungusWorld(WorldConfig(), seed=seed)
        (mind_seed,) = mind_seeds(seed, 1)
        metrics = run_minds(world, [build_mind(mind_name, seed=mind_seed)], 500)
        robot = metrics.robots[0]
        collected.append(metrics.collected_value)
        life.append(robot.life_expectancy)
        bad.append(robot.bad_fungus_eaten)
    return {"collected": np.array(collected), "life": np.array(life), "bad": np.array(bad)}


def test_reactive_collects_more_than_reflexive_over_20_seeds():
    seeds = range(20)
    reflexive, reactive = lives("reflexive", seeds), lives("reactive", seeds)
    assert reactive["collected"].mean() > 3 * reflexive["collected"].mean()
    assert (reactive["collected"] > reflexive["collected"]).sum() >= 17
    assert reactive["life"].mean() > reflexive["life"].mean()
    assert reactive["bad"].sum() == 0
