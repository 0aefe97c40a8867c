"""Run digests: every standard mind on three classic worlds, decided in batch and robot by
robot, gives one digest of its moves, decision costs, final metrics and generator states,
and that digest is the committed one. A change to the engine that alters any robot's
move, cost or random draw in any of these runs shows here, with the run it altered."""

from __future__ import annotations

import hashlib
import json
import warnings

import numpy as np
import pytest

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import mind_seeds, run_minds
from smca.minds import LADDER, build_mind

WORLDS = {
    "default": WorldConfig.scaled(20, 8, max_cycles=60),
    "crowded_maze": WorldConfig.scaled(
        14, 20, block_fraction=0.3, max_cycles=40, respawn_dead=True, energy_start=100.0
    ),
    "hazardous_patches": WorldConfig.scaled(
        20,
        10,
        max_cycles=60,
        hazard_density=3.0,
        clusters=4,
        food_abundance=0.6,
        respawn_dead=True,
    ),
}
SEED = 3

EXPECTED = {
    ("default", "reflexive"): "97a9b0f03e97b388",
    ("default", "reactive"): "08b920243f727f13",
    ("default", "deliberative"): "0672a7590f420e56",
    ("default", "learning"): "d1a6c60f4f2b3ffa",
    ("default", "metacontrol"): "2b8c497d0c45b8fc",
    ("default", "metacognition"): "0d0eb75ef4d5afb1",
    ("crowded_maze", "reflexive"): "55626998d80e9b7f",
    ("crowded_maze", "reactive"): "1d8b516c0468c69e",
    ("crowded_maze", "deliberative"): "303d67904cdc3129",
    ("crowded_maze", "learning"): "481cb47dd2073d91",
    ("crowded_maze", "metacontrol"): "0f4f04c133b0ecd2",
    ("crowded_maze", "metacognition"): "9e82781f28b6c9ea",
    ("hazardous_patches", "reflexive"): "13c239819375709d",
    ("hazardous_patches", "reactive"): "9ae90bdda351feca",
    ("hazardous_patches", "deliberative"): "9abec58be9756532",
    ("hazardous_patches", "learning"): "aef610325ca94ac5",
    ("hazardous_patches", "metacontrol"): "f86770d307947895",
    ("hazardous_patches", "metacognition"): "46514943c646f437",
}
"""(world, mind) -> the digest of its run, computed from the per-robot path under the
default charging rule (bypassed layers pay, ``Mind.charge_bypassed_layers``): with
``charge_bypassed_layers=False`` every run gives the digest it had before that rule, and
the metacognition mind's are the ones the rule changed (its K-lines bypass layers)."""


def digest(world_name: str, mind_name: str, batch: bool) -> str:
    config = WORLDS[world_name]
    world = FungusWorld(config, seed=SEED)
    sha = hashlib.sha256()
    step = world.step_batch

    def logged(moves, decision_cost=None, **kw):
        sha.update(np.asarray(moves, dtype=np.int64).tobytes())
        sha.update(np.asarray(decision_cost, dtype=float).tobytes())
        return step(moves, decision_cost, **kw)

    world.step_batch = logged
    minds = [build_mind(mind_name, seed=s) for s in mind_seeds(SEED, config.robots)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the metacognition mind is decided robot by robot
        metrics = run_minds(world, minds, batch=batch)
    sha.update(json.dumps(metrics.summary(), sort_keys=True).encode())
    for mind in minds:
        sha.update(json.dumps(mind.state.rng.bit_generator.state, sort_keys=True).encode())
    return sha.hexdigest()[:16]


@pytest.mark.parametrize("mind", LADDER)
@pytest.mark.parametrize("world", WORLDS)
def test_batch_and_per_robot_runs_have_the_committed_digest(world, mind):
    alone = digest(world, mind, batch=False)
    assert digest(world, mind, batch=True) == alone, f"{world}, {mind}: batch differs"
    assert alone == EXPECTED[world, mind], f"{world}, {mind}: the run changed"
