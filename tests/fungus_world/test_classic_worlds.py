"""Worlds of many seeds as one batch: each world's run is the run it makes alone."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fungus_world.classic import (
    FungusWorld,
    WorldConfig,
    WorldsSimulation,
    WorldStack,
    run_worlds,
)
from fungus_world.hosting import Simulation, mind_seeds, run_minds
from smca.core import Layer, Mind, Proposal
from smca.minds import LADDER, build_mind
from smca.reactive import ReactiveAgent, reactive_agents
from smca.reflexive import reflexive_agents

SEEDS = (3, 11, 12)


def metrics_json(metrics) -> str:
    robots = [robot.as_dict() for robot in metrics.robots]
    totals = (metrics.cycles, metrics.collected_value, metrics.available_value)
    return json.dumps([totals, robots], sort_keys=True)


def minds_of(name: str, seed: int, robots: int):
    return [build_mind(name, seed=s) for s in mind_seeds(seed, robots)]


def alone(config, name, seed, cycles=None):
    """What one world of ``seed`` gives when run by itself: records, metrics, states."""
    world = FungusWorld(config, seed=seed)
    minds = minds_of(name, seed, config.robots)
    simulation = Simulation(world, minds, batch=False)
    simulation.run(cycles)
    simulation.end()
    return simulation.records, world, minds


def assert_each_world_runs_as_alone(config, name, seeds, cycles=None, batch=True):
    worlds = [FungusWorld(config, seed=seed) for seed in seeds]
    minds = [minds_of(name, seed, config.robots) for seed in seeds]
    simulation = WorldsSimulation(worlds, minds, batch=batch)
    simulation.run(cycles)
    simulation.end()
    for w, seed in enumerate(seeds):
        records, world, its_minds = alone(config, name, seed, cycles)
        assert simulation.records[w] == records, f"seed {seed}: records differ"
        assert metrics_json(worlds[w].metrics) == metrics_json(world.metrics)
        assert worlds[w]._rng.bit_generator.state == world._rng.bit_generator.state
        for mine, reference in zip(minds[w], its_minds, strict=True):
            assert mine.state.rng.bit_generator.state == reference.state.rng.bit_generator.state
        np.testing.assert_array_equal(worlds[w].grid, world.grid)
        np.testing.assert_array_equal(worlds[w].occupancy, world.occupancy)
    return simulation


@pytest.mark.parametrize("name", LADDER)
def test_every_standard_mind_in_worlds_of_one_robot_as_the_ladder_runs_them(name):
    config = WorldConfig.scaled(20, 1, max_cycles=150)
    simulation = assert_each_world_runs_as_alone(config, name, SEEDS)
    assert simulation.batched == (name != "metacognition")  # it reads the trace


@pytest.mark.parametrize("name", ["reactive", "deliberative", "metacognition"])
def test_worlds_of_several_robots_that_die_at_different_cycles(name):
    config = WorldConfig.scaled(16, 6, max_cycles=120)
    simulation = assert_each_world_runs_as_alone(config, name, (0, 1, 2, 5))
    lengths = {len(records) for records in simulation.records}
    assert len(lengths) > 1  # some worlds ended before others and stopped


def test_a_batch_of_many_rows_runs_each_world_as_alone():
    # 180 rows a cycle: the seekers' search drops rows that are done and the window bits
    # copy rows as items from these sizes on, which smaller batches do not reach.
    config = WorldConfig.scaled(30, 60, max_cycles=60)
    assert_each_world_runs_as_alone(config, "reactive", SEEDS)


def test_revived_robots_shifted_patches_and_a_stack_of_one():
    config = WorldConfig.scaled(
        18,
        5,
        max_cycles=70,
        respawn_dead=True,
        clusters=2,
        cluster_radius=2,
        shifts=[{"cycle": 20, "relocate": ["standard_fungus"]}, {"cycle": 30, "food_regrowth": 0}],
    )
    assert_each_world_runs_as_alone(config, "reactive", (4, 9))
    assert_each_world_runs_as_alone(config, "learning", (4,))


def test_robot_by_robot_in_worlds_gives_the_same_runs():
    config = WorldConfig.scaled(16, 3, max_cycles=80)
    simulation = assert_each_world_runs_as_alone(config, "learning", (0, 1), batch=False)
    assert not simulation.batched


def test_run_worlds_equals_run_minds_per_seed():
    config = WorldConfig.scaled(20, 4, max_cycles=100)
    together = run_worlds(config, "reactive", SEEDS)
    for seed, metrics in zip(SEEDS, together, strict=True):
        world = FungusWorld(config, seed=seed)
        expected = run_minds(world, minds_of("reactive", seed, config.robots), batch=False)
        assert metrics_json(metrics) == metrics_json(expected)
    by_function = run_worlds(config, lambda seed: minds_of("reactive", seed, 4), SEEDS[:1])
    assert metrics_json(by_function[0]) == metrics_json(together[0])


def test_stacked_worlds_are_read_not_stepped():
    config = WorldConfig.scaled(12, 3)
    worlds = [FungusWorld(config, seed=s) for s in (0, 1)]
    stack = WorldStack(worlds)
    assert np.shares_memory(worlds[1]._cells, stack._cells_flat)
    assert len(worlds[0].percepts()) == 3
    with pytest.raises(RuntimeError, match="WorldStack"):
        worlds[0].step([None] * 3)
    with pytest.raises(RuntimeError, match="WorldStack"):
        worlds[0].reset()
    with pytest.raises(ValueError, match="one stack only"):
        WorldStack(worlds[:1])
    with pytest.raises(ValueError, match="one config"):
        WorldStack([FungusWorld(config, seed=0), FungusWorld(WorldConfig.scaled(13, 3), seed=0)])
    with pytest.raises(ValueError, match="at least one world"):
        WorldStack([])


def test_worlds_refuse_wrong_minds():
    config = WorldConfig.scaled(12, 2)
    mind = build_mind("reactive", seed=0)
    with pytest.raises(ValueError, match="2 robots but 1 minds"):
        WorldsSimulation([FungusWorld(config, seed=0)], [[mind]])
    with pytest.raises(ValueError, match="appears twice"):
        WorldsSimulation([FungusWorld(config, seed=0)], [[mind, mind]])
    with pytest.raises(ValueError, match="lists of minds"):
        WorldsSimulation([FungusWorld(config, seed=0)], [])


class Squint(ReactiveAgent):
    """A user's agent without a twin that asks the body for another perception radius
    every few cycles (one robot in two), so the worlds' robots see at several radii."""

    def propose(self, percept, state):
        robot = percept.extras["robot"]
        if (percept.cycle + robot) % 5 == 0:
            radius = 1 + (percept.cycle + robot) % 4
            return Proposal.tune("squint", {"body.perception_radius": radius})
        return None


def squinting_minds(seed: int, robots: int):
    return [
        Mind(
            [
                Layer("reflexive", reflexive_agents()),
                Layer("reactive", [Squint(), *reactive_agents()]),
            ],
            seed=s,
        )
        for s in mind_seeds(seed, robots)
    ]


def test_robots_asking_for_other_radii_in_batch():
    config = WorldConfig.scaled(16, 4, max_cycles=60, min_radius=1, max_radius=4)
    seeds = (0, 1, 2)
    worlds = [FungusWorld(config, seed=seed) for seed in seeds]
    simulation = WorldsSimulation(worlds, [squinting_minds(s, 4) for s in seeds], batch=True)
    simulation.run()
    assert simulation.batched
    for w, seed in enumerate(seeds):
        world = FungusWorld(config, seed=seed)
        reference = Simulation(world, squinting_minds(seed, 4), batch=False)
        reference.run()
        assert simulation.records[w] == reference.records
        assert metrics_json(worlds[w].metrics) == metrics_json(world.metrics)
        np.testing.assert_array_equal(worlds[w].radius, world.radius)
    assert len({int(r) for w in worlds for r in w.radius}) > 1


def test_the_readme_worlds_example_runs_as_shown():
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    blocks = [b.split("```", 1)[0] for b in readme.split("```python\n")[1:]]
    example = next(b for b in blocks if "run_worlds(" in b)
    namespace: dict = {}
    exec(compile(example, "README worlds example", "exec"), namespace)
    metrics, config = namespace["metrics"], WorldConfig.scaled(50, 100)
    assert len(metrics) == 10
    assert metrics_json(metrics[7]) == metrics_json(
        run_minds(FungusWorld(config, seed=7), minds_of("reactive", 7, config.robots))
    )


def _count_words_ahead(monkeypatch) -> list[int]:
    """A count of the draws made from words drawn ahead (smca.batch.ahead)."""
    import smca.batch.ahead as ahead

    drawn = [0]
    original = ahead.WordsAhead.next64

    def next64(self, members):
        drawn[0] += len(members)
        return original(self, members)

    monkeypatch.setattr(ahead.WordsAhead, "next64", next64)
    return drawn


def test_a_large_batch_draws_ahead_and_leaves_each_world_as_alone(monkeypatch):
    # 3 x 70 minds: over AHEAD_MIN, so the guards' and wanderers' draws come from words
    # drawn ahead, and every mind's generator is settled where drawing alone leaves it.
    drawn = _count_words_ahead(monkeypatch)
    config = WorldConfig.scaled(24, 70, max_cycles=40)
    assert_each_world_runs_as_alone(config, "reactive", SEEDS)
    assert drawn[0] > 1000


@pytest.mark.parametrize("name", ["reflexive", "reactive", "deliberative"])
def test_standard_minds_with_words_drawn_ahead_run_as_alone(name, monkeypatch):
    monkeypatch.setattr("smca.batch.state.AHEAD_MIN", 1)
    drawn = _count_words_ahead(monkeypatch)
    config = WorldConfig.scaled(
        16, 6, max_cycles=80, respawn_dead=True, hazard_density=2.0, energy_start=60.0
    )
    simulation = assert_each_world_runs_as_alone(config, name, (0, 1, 2, 5))
    mixed = simulation.plan is None or any(g.plan.mixed for g in simulation.plan.groups)
    assert (drawn[0] > 0) == (not mixed)  # a group asking agents robot by robot is not held


class Last(Mind):
    """A mind that keeps its generator's state as it hears of its end."""

    def end(self, died: bool) -> None:
        self.state_at_end = (died, self.state.rng.bit_generator.state)
        super().end(died)


def test_a_mind_hears_of_its_end_with_its_generator_in_place(monkeypatch):
    monkeypatch.setattr("smca.batch.state.AHEAD_MIN", 1)
    drawn = _count_words_ahead(monkeypatch)
    config = WorldConfig.scaled(14, 6, max_cycles=90, energy_start=40.0)

    def minds(seed):
        return [
            Last(
                [Layer("reflexive", reflexive_agents()), Layer("reactive", reactive_agents())],
                seed=s,
            )
            for s in mind_seeds(seed, config.robots)
        ]

    batched = [minds(seed) for seed in SEEDS]
    simulation = WorldsSimulation([FungusWorld(config, seed=s) for s in SEEDS], batched)
    simulation.run()
    simulation.end()
    alone_run = Simulation(FungusWorld(config, seed=SEEDS[0]), minds(SEEDS[0]), batch=True)
    alone_run.run()
    alone_run.end()
    assert drawn[0] > 0
    for w, seed in enumerate(SEEDS):
        reference = minds(seed)
        Simulation(FungusWorld(config, seed=seed), reference, batch=False).run()
        ends = [mind.state_at_end for mind in batched[w]]
        assert any(died for died, _ in ends)  # some heard of their death mid-run
        assert ends == [mind.state_at_end for mind in reference]
    assert [m.state_at_end for m in alone_run.minds] == [m.state_at_end for m in batched[0]]
