"""Per-robot records of a Simulation (Mesa's agent reporters): one row per robot that took
part in a cycle, values that agree with the world's own records, the same in batch and
robot by robot."""

from __future__ import annotations

import numpy as np
import pytest

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import Simulation, mind_seeds
from fungus_world.robot_records import ROBOT_FIELDS
from smca.minds import build_mind

CONFIG = WorldConfig.scaled(16, 6, max_cycles=90)


def simulation(seed=2, **kw):
    minds = [build_mind("reactive", seed=s) for s in mind_seeds(seed, CONFIG.robots)]
    return Simulation(FungusWorld(CONFIG, seed=seed), minds, **kw)


def test_one_row_per_robot_that_took_part_in_each_cycle():
    sim = simulation(robot_reporters={"energy": "energy", "alive": "alive"})
    alive_before = sim.world.alive
    while not sim.done:
        cycle_rows = len(sim.robot_records)
        result = sim.step()
        rows = sim.robot_records[cycle_rows:]
        assert [r["robot"] for r in rows] == np.flatnonzero(alive_before).tolist()
        assert {r["cycle"] for r in rows} == {result.cycle}
        died = {r["robot"] for r in rows if not r["alive"]}
        assert died == set(np.flatnonzero(result.died).tolist())
        alive_before = sim.world.alive
    assert any(not r["alive"] for r in sim.robot_records), "no robot died: pick another seed"


def test_energy_rows_match_the_worlds_energy_trace():
    sim = simulation(robot_reporters={"energy": "energy"})
    sim.run()
    trace = sim.metrics.energy_trace  # (cycles + 1, robots), row 0 the reset
    for row in sim.robot_records:
        assert row["energy"] == pytest.approx(trace[row["cycle"], row["robot"]])


def test_batch_and_robot_by_robot_give_the_same_rows():
    reporters = {"energy": "energy", "position": "position", "score": "score"}
    batched, alone = (
        simulation(batch=True, robot_reporters=reporters),
        simulation(batch=False, robot_reporters=reporters),
    )
    batched.run(), alone.run()
    assert batched.batched and not alone.batched
    assert batched.robot_records.rows == alone.robot_records.rows


def test_dominant_reads_the_traces_and_decides_robot_by_robot():
    sim = simulation(robot_reporters={"dominant": "dominant"})
    assert not sim.batched
    sim.step()
    first = sim.robot_records[0]
    entry = sim.minds[0].last_trace.dominant
    assert first["dominant"] == f"{entry.level}:{entry.agent}"
    assert all(r["dominant"].split(":")[0] in ("reflexive", "reactive") for r in sim.robot_records)
    with pytest.raises(ValueError, match="batch=False"):
        simulation(batch=True, robot_reporters={"dominant": "dominant"})


def test_a_function_reporter_gets_the_simulation_and_the_robot():
    seen = []

    def distance_to_centre(simulation, robot):
        seen.append(robot)
        row, col = simulation.world.positions[robot]
        return abs(int(row) - 8) + abs(int(col) - 8)

    sim = simulation(robot_reporters={"to_centre": distance_to_centre, "position": "position"})
    sim.run(5)
    for row in sim.robot_records:
        r, c = row["position"]
        assert row["to_centre"] == abs(r - 8) + abs(c - 8)
    assert len(seen) == len(sim.robot_records)


def test_to_pandas_is_indexed_by_cycle_and_robot():
    pandas = pytest.importorskip("pandas")
    sim = simulation(robot_reporters={"energy": "energy", "heading": "heading"})
    sim.run(4)
    frame = sim.robot_records.to_pandas()
    assert isinstance(frame, pandas.DataFrame)
    assert list(frame.index.names) == ["cycle", "robot"] and list(frame.columns) == [
        "energy",
        "heading",
    ]
    assert len(frame) == len(sim.robot_records)
    assert frame.loc[(1, 0), "energy"] == sim.robot_records.of_robot(0)[0]["energy"]


def test_bad_reporters_are_named():
    with pytest.raises(ValueError, match="unknown field 'energie'.*energy"):
        simulation(robot_reporters={"e": "energie"})
    with pytest.raises(TypeError, match="'e' must be a field name or a function"):
        simulation(robot_reporters={"e": 3})
    with pytest.raises(ValueError, match="'cycle'"):
        simulation(robot_reporters={"cycle": "energy"})
    assert {"energy", "position", "dominant", "alive"} <= set(ROBOT_FIELDS)


def test_without_robot_reporters_nothing_is_collected():
    sim = simulation()
    sim.run(3)
    assert len(sim.robot_records) == 0


def test_the_readme_example_runs_as_shown():
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    blocks = [b.split("```", 1)[0] for b in readme.split("```python\n")[1:]]
    first, records = blocks[0], next(b for b in blocks if "robot_reporters" in b)
    namespace: dict = {}
    exec(compile(first, "README first example", "exec"), namespace)
    exec(compile(records, "README robot records", "exec"), namespace)
    rows = namespace["simulation"].robot_records
    assert rows[0]["cycle"] == 1 and set(rows[0]) == {
        "cycle",
        "robot",
        "energy",
        "position",
        "dominant",
        "east_half",
    }
