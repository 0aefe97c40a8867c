"""The Simulation: a world and its minds, stepped cycle by cycle, recorded, ended once."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import Simulation, mind_seeds, run_minds
from smca.core import Layer, Mind
from smca.minds import build_mind
from smca.reactive import ReactiveAgent, reactive_agents
from smca.reflexive import reflexive_agents

CONFIG = WorldConfig.scaled(20, 12, max_cycles=80)


class Mortal(ReactiveAgent):
    """Abstains; notes how its episode ended (a user's agent without a batch twin)."""

    def __init__(self, log, robot, **kw):
        super().__init__(**kw)
        self.log, self.robot = log, robot

    def propose(self, percept, state):
        return None

    def on_end(self, state, died):
        self.log.append((self.robot, died, state.cycle))


def minds(seed=0, log=None):
    out = []
    for robot, s in enumerate(mind_seeds(seed, CONFIG.robots)):
        reactive = reactive_agents() if log is None else [Mortal(log, robot), *reactive_agents()]
        layers = [Layer("reflexive", reflexive_agents()), Layer("reactive", reactive)]
        out.append(Mind(layers, seed=s))
    return out


@pytest.mark.parametrize("batch", [True, False])
def test_run_minds_is_a_simulation_run_to_the_end(batch):
    world_a, world_b = FungusWorld(CONFIG, seed=3), FungusWorld(CONFIG, seed=3)
    metrics = run_minds(world_a, minds(3), batch=batch)
    simulation = Simulation(world_b, minds(3), batch=batch)
    assert simulation.batched is batch
    assert simulation.run().summary() == metrics.summary()
    np.testing.assert_array_equal(world_a.positions, world_b.positions)
    assert len(simulation.records) == world_b.cycle


def test_records_follow_the_world_cycle_by_cycle():
    simulation = Simulation(FungusWorld(CONFIG, seed=1), minds(1))
    results = [simulation.step() for _ in range(5)]
    assert [r["cycle"] for r in simulation.records] == [1, 2, 3, 4, 5]
    for record, result in zip(simulation.records, results, strict=True):
        assert record["died"] == int(result.died.sum())
        assert record["moved"] == int(result.moved.sum())
        assert record["eaten"] == int(np.count_nonzero(result.entered))
    last = simulation.records[-1]
    world = simulation.world
    assert last["alive"] == int(world.alive.sum())
    assert last["energy_mean"] == pytest.approx(float(world.energy[world.alive].mean()))
    simulation.run(3)
    assert len(simulation.records) == 8 and simulation.world.cycle == 8


def test_batch_and_one_by_one_keep_the_same_records():
    a = Simulation(FungusWorld(CONFIG, seed=2), minds(2), batch=True)
    b = Simulation(FungusWorld(CONFIG, seed=2), minds(2), batch=False)
    a.run()
    b.run()
    assert a.records == b.records and len(a.records) == a.world.cycle > 0


def test_every_mind_is_told_once_how_its_episode_ended():
    for batch in (True, False):
        log = []
        config = WorldConfig.scaled(20, 12, max_cycles=30)
        simulation = Simulation(FungusWorld(config, seed=4), _with(config, log), batch=batch)
        simulation.run()
        world = simulation.world
        assert sorted(robot for robot, *_ in log) == list(range(config.robots))
        for robot, died, _ in log:
            assert died is (not world.alive[robot])
        assert any(died for _, died, _ in log) and any(not died for _, died, _ in log)
        simulation.end()  # once only
        assert len(log) == config.robots


def _with(config, log):
    out = []
    for robot, s in enumerate(mind_seeds(4, config.robots)):
        reactive = [Mortal(log, robot), *reactive_agents()]
        out.append(
            Mind([Layer("reflexive", reflexive_agents()), Layer("reactive", reactive)], seed=s)
        )
    return out


def test_a_run_stopped_early_ends_when_asked():
    log = []
    simulation = Simulation(FungusWorld(CONFIG, seed=0), minds(0, log))
    simulation.run(10)
    assert not simulation.done and log == []
    simulation.end()
    assert len(log) == int(simulation.world.alive.sum()) and not any(d for _, d, _ in log)


def test_stepping_a_finished_run_is_refused():
    simulation = Simulation(
        FungusWorld(WorldConfig.scaled(20, 4, max_cycles=2), seed=0), minds(0)[:4]
    )
    simulation.run()
    with pytest.raises(RuntimeError, match="the run is over"):
        simulation.step()


def test_reporters_add_columns_and_to_pandas_gives_a_frame():
    simulation = Simulation(
        FungusWorld(CONFIG, seed=0),
        minds(0),
        reporters={"score": lambda sim: float(sim.world.score.sum())},
    )
    simulation.run(6)
    frame = simulation.to_pandas()
    assert list(frame["cycle"]) == [1, 2, 3, 4, 5, 6]
    assert {"alive", "energy_mean", "score"} <= set(frame.columns)
    assert frame["score"].iloc[-1] == float(simulation.world.score.sum())


def test_to_pandas_says_what_to_install(monkeypatch):
    simulation = Simulation(FungusWorld(CONFIG, seed=0), minds(0))
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match="pip install pandas"):
        simulation.to_pandas()


def test_a_simulation_checks_what_it_is_given():
    world = FungusWorld(CONFIG, seed=0)
    with pytest.raises(ValueError, match="12 robots but 3 minds"):
        Simulation(world, minds(0)[:3])
    with pytest.raises(ValueError, match="batch must be"):
        Simulation(world, minds(0), batch="yes")


def test_hooks_keep_traces_and_run_one_by_one():
    seen = []
    simulation = Simulation(
        FungusWorld(CONFIG, seed=0),
        [build_mind("reactive", seed=s) for s in mind_seeds(0, CONFIG.robots)],
        on_cycle=lambda world, ms, result: seen.append(ms[0].last_trace.cycle),
    )
    simulation.run(3)
    assert not simulation.batched and seen == [0, 1, 2]
