"""Hosting many robots in batch: the same moves every cycle, so the same metrics."""

from __future__ import annotations

import numpy as np
import pytest

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import AUTO_BATCH_MIN, mind_seeds, run_minds
from smca.core import Layer, Mind, Move, Proposal
from smca.minds import build_mind
from smca.reactive import ReactiveAgent, SeekMedicine, SeekOre, SeekStandardFungus, reactive_agents
from smca.reflexive import reflexive_agents


class MovesLog:
    """Every cycle's move and decision-cost arrays, however the robots were decided."""

    def __init__(self, world: FungusWorld) -> None:
        self.cycles: list[tuple[np.ndarray, np.ndarray]] = []
        step = world.step_batch

        def logged(moves, decision_cost=None, **kw):
            self.cycles.append((np.array(moves), np.array(decision_cost)))
            return step(moves, decision_cost, **kw)

        world.step_batch = logged


def run(config, make_mind, seed, batch, cycles=None, on_cycle=None):
    world = FungusWorld(config, seed=seed)
    log = MovesLog(world)
    minds = [make_mind(s) for s in mind_seeds(seed, config.robots)]
    metrics = run_minds(world, minds, cycles, batch=batch, on_cycle=on_cycle)
    return log.cycles, metrics, world, minds


def assert_same_run(config, make_mind, seed, **kw):
    alone, metrics_alone, world_alone, _ = run(config, make_mind, seed, batch=False, **kw)
    together, metrics, world, minds = run(config, make_mind, seed, batch=True, **kw)
    assert len(alone) == len(together) > 0
    for cycle, ((moves_a, costs_a), (moves_b, costs_b)) in enumerate(
        zip(alone, together, strict=True)
    ):
        np.testing.assert_array_equal(moves_b, moves_a, err_msg=f"moves differ at cycle {cycle}")
        np.testing.assert_array_equal(costs_b, costs_a, err_msg=f"costs differ at cycle {cycle}")
    assert metrics.summary() == metrics_alone.summary()
    np.testing.assert_array_equal(world.positions, world_alone.positions)
    return minds


@pytest.mark.parametrize("mind", ["reflexive", "reactive"])
@pytest.mark.parametrize(
    ("robots", "size", "cycles", "seeds"),
    [(1, 20, 300, (0, 1, 2)), (10, 20, 300, (0, 1)), (100, 30, 200, (0,))],
)
def test_batch_and_per_robot_choose_the_same_moves(mind, robots, size, cycles, seeds):
    config = WorldConfig.scaled(size, robots, max_cycles=cycles, respawn_dead=True)
    for seed in seeds:
        assert_same_run(config, lambda s: build_mind(mind, seed=s), seed)


def test_crowded_maze_with_ties_and_detours():
    config = WorldConfig.scaled(
        16, 60, block_fraction=0.3, max_cycles=150, respawn_dead=True, energy_start=100.0
    )
    assert_same_run(config, lambda s: build_mind("reactive", seed=s), 3)


def test_ill_and_hungry_robots_with_their_own_thresholds():
    # No AvoidHarm: robots eat bad fungus, fall ill and seek medicine.
    def make(seed):
        hungry = 40.0 + 10 * (seed.spawn_key[-1] % 5)
        reactive = [
            SeekMedicine(),
            SeekStandardFungus(hungry_below=hungry, avoid=()),
            SeekOre(avoid=()),
        ]
        layers = [Layer("reflexive", reflexive_agents()), Layer("reactive", reactive)]
        return Mind(layers, seed=seed)

    config = WorldConfig.scaled(
        20, 30, max_cycles=200, respawn_dead=True, kinds={"bad_fungus": {"count": 40}}
    )
    minds = assert_same_run(config, make, 4)
    assert len({m.agent("seek_standard_fungus").hungry_below for m in minds}) > 1
    world = FungusWorld(config, seed=4)
    run_minds(world, [make(s) for s in mind_seeds(4, config.robots)], batch=True)
    assert world.metrics.summary()["cycles_diseased_mean"] > 0


def test_robots_with_wide_windows_are_decided_one_by_one():
    config = WorldConfig.scaled(20, 12, max_cycles=60, max_radius=5)

    class WideWorld(FungusWorld):
        def __init__(self, *a, **kw):
            super().__init__(*a, **kw)
            for robot in range(0, self.n_robots, 3):
                self.set_radius(robot, 4)

    def run_wide(batch):
        world = WideWorld(config, seed=2)
        log = MovesLog(world)
        minds = [build_mind("reactive", seed=s) for s in mind_seeds(2, config.robots)]
        run_minds(world, minds, batch=batch)
        return log.cycles

    for (a, _), (b, _) in zip(run_wide(False), run_wide(True), strict=True):
        np.testing.assert_array_equal(a, b)


def test_mixed_minds_some_decided_one_by_one():
    class Eager(SeekOre):
        def propose(self, percept, state):
            return super().propose(percept, state)

    def make(seed):
        if seed.spawn_key[-1] % 2:
            return build_mind("reactive", seed=seed)
        layers = [Layer("reflexive", reflexive_agents()), Layer("reactive", [Eager()])]
        return Mind(layers, seed=seed)

    config = WorldConfig.scaled(20, 20, max_cycles=100)
    assert_same_run(config, make, 5)


class Counter(ReactiveAgent):
    """A user's agent without a twin that counts its cycles in the robot's state and
    sometimes acts on the count: it must be asked with the state a reset put in place."""

    def propose(self, percept, state):
        seen = state.memory["seen"] = state.memory.get("seen", 0) + 1
        if seen % 3 == 0 and int(percept.energy) % 2:
            return Proposal.act(Move.E, f"count {seen}")
        return None


def counting_mind(seed):
    layers = [
        Layer("reflexive", reflexive_agents()),
        Layer("reactive", [Counter(), *reactive_agents()]),
    ]
    return Mind(layers, seed=seed)


@pytest.mark.parametrize("make", [lambda s: build_mind("reactive", seed=s), counting_mind])
def test_hooks_see_the_same_run_and_may_change_parameters(make):
    def hook(world, minds, result):
        if result.cycle == 20:
            for mind in minds:
                mind.adjust("seek_standard_fungus.hungry_below", 95.0)
        if result.cycle in (10, 30):
            minds[result.cycle // 10].reset(seed=99)  # a fresh state and generator
            minds[0].reset()

    config = WorldConfig.scaled(20, 15, max_cycles=80)
    minds = assert_same_run(config, make, 6, on_cycle=hook)
    _, _, _, alone = run(config, make, 6, batch=False, on_cycle=hook)
    assert [m.state.memory for m in minds] == [m.state.memory for m in alone]


def counting_last_mind(seed):
    """The user's agent last in its layer: most cycles the twins decide before it is asked."""
    layers = [
        Layer("reflexive", reflexive_agents()),
        Layer("reactive", [*reactive_agents(), Counter()]),
    ]
    return Mind(layers, seed=seed)


@pytest.mark.parametrize("make", [counting_mind, counting_last_mind])
def test_hooks_may_read_and_write_the_robots_states_between_cycles(make):
    seen = []

    def hook(world, minds, result):
        for robot, mind in enumerate(minds):
            state, turn = mind.state, (robot + result.cycle) % 4
            if turn == 0:
                state.delegated = True  # stale by the next cycle, which begins anew
            elif turn == 1:
                state.scratch["hook"] = result.cycle
            elif turn == 2:  # reading fills a left-out state
                seen.append((len(state.avoid), state.scratch.get("at_border"), state.last_percept))

    config = WorldConfig.scaled(20, 15, max_cycles=60)
    assert_same_run(config, make, 4, on_cycle=hook)
    assert len(seen) > 100


def test_auto_batches_only_without_hooks():
    config = WorldConfig.scaled(20, 5, max_cycles=5)
    _, _, _, minds = run(config, lambda s: build_mind("reactive", seed=s), 0, batch="auto")
    assert all(m.last_trace is None for m in minds)
    seen = []
    _, _, _, minds = run(
        config,
        lambda s: build_mind("reactive", seed=s),
        0,
        batch="auto",
        on_cycle=lambda w, ms, r: seen.append(r.cycle),
    )
    assert seen == [1, 2, 3, 4, 5]
    assert all(m.last_trace is not None for m in minds)
    few = WorldConfig.scaled(20, AUTO_BATCH_MIN - 1, max_cycles=5)  # as fast one by one
    _, _, _, minds = run(few, lambda s: build_mind("reactive", seed=s), 0, batch="auto")
    assert all(m.last_trace is not None for m in minds)


def test_batch_must_be_true_false_or_auto():
    world = FungusWorld(WorldConfig(), seed=0)
    with pytest.raises(ValueError, match="batch must be"):
        run_minds(world, [build_mind("reactive", seed=0)], batch="yes")


def test_percept_batches_hold_what_percepts_hold():
    world = FungusWorld(WorldConfig.scaled(20, 10, max_radius=5), seed=1)
    for robot in (0, 9):  # the first and the last robot share a radius, the others not
        world.set_radius(robot, 5)
    world.step_batch(np.arange(10) % 9)
    percepts = {p.extras["robot"]: p for p in world.percepts()}
    batches = world.percept_batches()
    assert sorted(b.radius for b in batches) == [3, 5]
    assert sorted(np.concatenate([b.index for b in batches]).tolist()) == list(range(10))
    for batch in batches:
        for row in range(len(batch)):
            mine, theirs = batch.percept(row), percepts[int(batch.index[row])]
            for field in ("cycle", "position", "heading", "energy", "energy_cap", "diseased"):
                assert getattr(mine, field) == getattr(theirs, field)
            assert dict(mine.extras) == dict(theirs.extras)
            for field in ("window", "blocked", "robots"):
                np.testing.assert_array_equal(getattr(mine, field), getattr(theirs, field))


def test_hooks_see_the_generators_where_the_robots_draws_leave_them(monkeypatch):
    # Words are drawn ahead only over a run with nobody between its cycles: a hook that
    # reads and draws from the robots' generators sees them as robot by robot.
    monkeypatch.setattr("smca.batch.state.AHEAD_MIN", 1)
    seen: dict[bool, list] = {True: [], False: []}

    def watcher(batch):
        def hook(world, minds, result):
            seen[batch].append([m.state.rng.bit_generator.state for m in minds])
            if result.cycle % 7 == 0:
                minds[result.cycle % len(minds)].state.rng.random()

        return hook

    config = WorldConfig.scaled(20, 12, max_cycles=50)
    for batch in (True, False):
        run(config, lambda s: build_mind("reactive", seed=s), 3, batch, on_cycle=watcher(batch))
    assert len(seen[True]) > 20 and seen[True] == seen[False]


def test_run_minds_draws_ahead_and_settles_every_generator(monkeypatch):
    monkeypatch.setattr("smca.batch.state.AHEAD_MIN", 1)
    config = WorldConfig.scaled(20, 12, max_cycles=70)
    make = lambda s: build_mind("reactive", seed=s)  # noqa: E731
    minds = assert_same_run(config, make, 4)
    _, _, _, alone = run(config, make, 4, batch=False)
    assert [m.state.rng.bit_generator.state for m in minds] == [
        m.state.rng.bit_generator.state for m in alone
    ]
