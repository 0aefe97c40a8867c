"""A world's cycle runs with Python's cyclic collector held off (smca.collector), and the
hosts give it back as they found it: on after a cycle, after an agent's error, and off
for a caller who turned it off; a user's hook between cycles runs with it on."""

from __future__ import annotations

import gc

import pytest

from fungus_world.classic import FungusWorld, WorldConfig, WorldsSimulation
from fungus_world.hosting import Simulation
from smca.core import AgentError, Layer, Mind
from smca.reactive import ReactiveAgent, reactive_agents
from smca.reflexive import reflexive_agents

CONFIG = WorldConfig.scaled(20, 12)


class Probe(ReactiveAgent):
    """Notes, each time it is asked, whether the collector is on; abstains (or raises)."""

    def __init__(self, seen: list[bool], fail: bool = False) -> None:
        super().__init__()
        self.seen, self.fail = seen, fail

    def propose(self, percept, state):
        self.seen.append(gc.isenabled())
        if self.fail:
            raise RuntimeError("probe failed")
        return None


def probed(seen: list[bool], robots: int, seed: int, fail: bool = False) -> list[Mind]:
    return [
        Mind(
            [
                Layer("reflexive", reflexive_agents()),
                Layer("reactive", [Probe(seen, fail), *reactive_agents()]),
            ],
            seed=seed * 100 + i,
        )
        for i in range(robots)
    ]


@pytest.fixture(autouse=True)
def collector_on():
    was = gc.isenabled()
    gc.enable()
    yield
    if not was:
        gc.disable()


def one_world(seen: list[bool], batch: bool) -> Simulation:
    return Simulation(
        FungusWorld(CONFIG, seed=1), probed(seen, CONFIG.robots, 1), batch=batch, record=False
    )


def two_worlds(seen: list[bool]) -> WorldsSimulation:
    minds = [probed(seen, CONFIG.robots, seed) for seed in (2, 3)]
    worlds = [FungusWorld(CONFIG, seed=s) for s in (2, 3)]
    return WorldsSimulation(worlds, minds, batch=True, record=False)


HOSTS = {
    "one world in batch": lambda seen: one_world(seen, batch=True),
    "one world robot by robot": lambda seen: one_world(seen, batch=False),
    "a stack of worlds": two_worlds,
}


@pytest.mark.parametrize("host", list(HOSTS))
def test_a_cycle_runs_with_the_collector_off_and_gives_it_back(host):
    seen: list[bool] = []
    simulation = HOSTS[host](seen)
    for _ in range(3):
        simulation.step()
        assert gc.isenabled()
    assert seen and not any(seen)


def test_the_hook_between_cycles_runs_with_the_collector_on():
    seen: list[bool] = []
    hooked: list[bool] = []
    simulation = Simulation(
        FungusWorld(CONFIG, seed=4),
        probed(seen, CONFIG.robots, 4),
        on_cycle=lambda world, minds, result: hooked.append(gc.isenabled()),
        record=False,
    )
    simulation.step()
    simulation.step()
    assert hooked == [True, True]
    assert seen and not any(seen)


@pytest.mark.parametrize("batch", [True, False])
def test_an_agent_error_leaves_the_collector_on(batch):
    simulation = Simulation(
        FungusWorld(CONFIG, seed=5),
        probed([], CONFIG.robots, 5, fail=True),
        batch=batch,
        record=False,
    )
    with pytest.raises(AgentError, match="probe failed"):
        simulation.step()
    assert gc.isenabled()


def test_a_caller_who_turned_the_collector_off_finds_it_off():
    seen: list[bool] = []
    simulation = Simulation(
        FungusWorld(CONFIG, seed=6), probed(seen, CONFIG.robots, 6), batch=True, record=False
    )
    gc.disable()
    simulation.step()
    assert not gc.isenabled()
    gc.enable()
    simulation.step()
    assert gc.isenabled()
