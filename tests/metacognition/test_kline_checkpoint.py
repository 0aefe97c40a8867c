"""K-lines read from a checkpoint are the K-lines a run can make: signatures of
situations the agent meets, controllers it has, no more lines than situations."""

from __future__ import annotations

import json
import zipfile
from collections import Counter

import pytest

from smca.checkpoint import load_minds, save_minds
from smca.learning import CheckpointError
from smca.metacognition.situation import SITUATIONS
from smca.minds import build_mind


def schema_of(mind):
    return next(agent for agent in mind.agents() if hasattr(agent, "kline_vocabulary"))


def saved_with_klines(tmp_path, klines) -> str:
    mind = build_mind("metacognition", seed=0)
    path = tmp_path / "meta.smca"
    save_minds([mind], path)
    with zipfile.ZipFile(path) as archive:
        members = {name: archive.read(name) for name in archive.namelist()}
    manifest = json.loads(members["manifest.json"])
    manifest["minds"][0]["agents"][schema_of(mind).name]["klines"] = klines
    members["manifest.json"] = json.dumps(manifest).encode()
    with zipfile.ZipFile(path, "w") as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return path


def test_every_signature_a_run_makes_is_a_known_situation():
    from fungus_world.classic import FungusWorld, WorldConfig
    from fungus_world.hosting import run_minds

    minds = [build_mind("metacognition", seed=seed) for seed in range(4)]
    world = FungusWorld(WorldConfig(size=12, robots=4, max_cycles=300), seed=3)
    run_minds(world, minds, cycles=300, batch=False)
    made = {signature for mind in minds for signature in schema_of(mind).klines}
    assert made and made <= SITUATIONS


def test_klines_a_run_could_make_load(tmp_path):
    signature = sorted(SITUATIONS)[0]
    path = saved_with_klines(tmp_path, [[list(signature), {"bdi_eat": 3}]])
    mind = build_mind("metacognition", seed=1)
    load_minds([mind], path)
    assert schema_of(mind).klines == {signature: Counter({"bdi_eat": 3})}


@pytest.mark.parametrize(
    ("klines", "message"),
    [
        ([[["x" * 5000], {}]], "which no situation is"),
        ([[[], {}]] * (len(SITUATIONS) + 1), "more than the"),
        ([[list(sorted(SITUATIONS)[0]), {"someone_else": 1}]], "which it does not control"),
    ],
)
def test_klines_no_run_makes_are_refused_before_any_robot_gets_them(tmp_path, klines, message):
    path = saved_with_klines(tmp_path, klines)
    minds = [build_mind("metacognition", seed=seed) for seed in range(3)]
    with pytest.raises(CheckpointError, match=message) as caught:
        load_minds(minds, path)
    assert len(str(caught.value)) < 300  # the file's text is cut, not echoed whole
    assert all(schema_of(mind).klines == {} for mind in minds)


def test_the_monitor_window_enters_the_world_estimate_and_is_bounded():
    from fungus_world.classic import WorldConfig
    from fungus_world.classic.footprint import check_minds_fit, minds_parts
    from fungus_world.errors import ConfigError
    from smca.limits import MiB, use_limits

    minds = [build_mind("metacognition", seed=seed) for seed in range(50)]
    for mind in minds:
        mind.adjust("monitor.window", 10_000)
    assert minds_parts(minds, 20, 20)["window"] == 50 * 10_000 * 320
    with use_limits(max_world_bytes=64 * MiB), pytest.raises(ConfigError, match="window"):
        check_minds_fit(WorldConfig(size=20, robots=50), minds)
    with pytest.raises(ValueError, match="10000"):
        minds[0].adjust("monitor.window", 10_001)
