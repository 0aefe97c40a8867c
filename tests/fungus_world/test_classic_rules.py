"""The rules of one cycle, each in a hand-drawn world: eating, metabolism, death, moves."""

from __future__ import annotations

import numpy as np
import pytest

from fungus_world import FungusWorld, WorldConfig
from smca.core.action import Action, Move

E, W, S, N = (Action(m) for m in (Move.E, Move.W, Move.S, Move.N))
STAY = Action()


def world(layout: str, seed: int = 0, **changes) -> FungusWorld:
    """A hand-drawn world in which nothing respawns."""
    base = WorldConfig(
        kinds={
            name: {"respawn_rate": 0.0}
            for name in ("standard_fungus", "small_fungus", "bad_fungus", "medicine")
        },
        **changes,
    )
    return FungusWorld.from_layout(layout, base, seed=seed)


@pytest.mark.parametrize(
    ("glyph", "energy", "diseased", "score"),
    [
        ("f", 50 + 10 - 2, False, 0),
        ("s", 50 + 5 - 2, False, 0),
        ("b", 50 - 10 - 2 - 1, True, 0),
        ("o", 50 - 2, False, 1),
        ("g", 50 - 2, False, 5),
        ("c", 50 - 2, False, 3),
    ],
)
def test_entering_a_cell_applies_its_kind(glyph, energy, diseased, score):
    w = world(f"0{glyph}")
    result = w.step([E])
    assert w.positions.tolist() == [[0, 1]]
    assert w.energy[0] == energy and w.diseased[0] == diseased and w.score[0] == score
    assert w.grid[0, 1] == 0, "the item is consumed"
    assert result.entered[0] == w.legend[w.table.names[result.entered[0]]] != 0
    assert result.score_gained[0] == score and result.energy_change[0] == energy - 50


def test_medicine_cures_before_metabolism():
    w = world("0bm")
    w.step([E])
    assert w.diseased[0] and w.energy[0] == 37
    w.step([E])
    assert not w.diseased[0] and w.energy[0] == 37 - 2
    assert w.metrics.robots[0].cycles_diseased == 1


def test_energy_is_capped_on_eating():
    w = world("0f", energy_start=95)
    w.step([E])
    assert w.energy[0] == 100 - 2


@pytest.mark.parametrize(
    ("action", "changes", "cost"),
    [
        (STAY, {}, 1),
        (E, {}, 2),
        (W, {}, 2),  # into the border: refused, still paid
        (Action(decision_cost=0.5), {}, 1.5),
        (Action(decision_cost=0.5), {"charge_decision_cost": False}, 1),
        (STAY, {"base_cost": 0.25}, 0.25),
        (E, {"move_cost": 3}, 4),
    ],
)
def test_metabolism(action, changes, cost):
    w = world("0..", **changes)
    w.step([action])
    assert w.energy[0] == pytest.approx(50 - cost)


def test_disease_costs_every_cycle():
    w = world("0b..")
    w.step([E])
    before = w.energy[0]
    w.step([STAY])
    assert w.energy[0] == before - 2


def test_death_at_zero():
    w = world("0.", energy_start=3)
    w.step([STAY])
    w.step([STAY])
    assert w.alive[0] and not w.done
    result = w.step([STAY])
    assert result.died[0] and not w.alive[0] and w.energy[0] == 0
    assert result.done and w.done and w.percepts() == []
    assert w.occupancy[0, 0] == -1
    assert w.metrics.robots[0].life_expectancy == 3
    with pytest.raises(RuntimeError):
        w.step([STAY])


def test_dead_robots_neither_act_nor_block():
    w = world("01", energy_start=1.5)
    result = w.step([STAY, Action(decision_cost=1)])
    assert result.died.tolist() == [False, True]
    assert [p.extras["robot"] for p in w.percepts()] == [0]
    result = w.step([E, W])  # robot 1's action is ignored
    assert result.moved.tolist() == [True, False]
    assert w.positions.tolist() == [[0, 1], [0, 1]], "a dead robot keeps its last cell"


def test_respawn_dead_revives():
    w = world("0...", energy_start=1, respawn_dead=True)
    result = w.step([STAY])
    assert result.died[0] and w.alive[0] and w.energy[0] == 1
    assert w.metrics.robots[0].deaths == 1 and not w.done


def test_blocked_moves_fail():
    w = world("0#\n..")
    result = w.step([E])
    assert result.failed[0] and not result.moved[0]
    assert w.positions.tolist() == [[0, 0]] and w.energy[0] == 48
    w.step([N])  # border
    assert w.positions.tolist() == [[0, 0]]
    m = w.metrics.robots[0]
    assert (m.moves, m.failed_moves) == (0, 2)
    assert w.percepts()[0].extras["move_failed"]


def test_two_robots_wanting_one_cell_one_wins():
    winners = set()
    for seed in range(20):
        w = world("0.1", seed=seed)
        result = w.step([E, W])
        assert result.moved.sum() == 1 and result.failed.sum() == 1
        assert [0, 1] in w.positions.tolist()
        winners.add(int(np.flatnonzero(result.moved)[0]))
    assert winners == {0, 1}, "the winner is drawn at random"


def test_a_staying_robot_keeps_its_cell():
    for seed in range(10):
        w = world("01.", seed=seed)
        result = w.step([E, STAY])
        assert not result.moved.any() and w.positions.tolist() == [[0, 0], [0, 1]]


def test_swaps_are_refused():
    w = world("01")
    result = w.step([E, W])
    assert not result.moved.any() and result.failed.all()
    w = world("0.\n.1")
    result = w.step([Action(Move.SE), Action(Move.NW)])
    assert not result.moved.any()


def test_a_chain_of_followers_all_move():
    w = world("0123.")
    result = w.step([E, E, E, E])
    assert result.moved.all()
    assert w.positions.tolist() == [[0, 1], [0, 2], [0, 3], [0, 4]]
    assert [w.occupancy[0, c] for c in range(5)] == [-1, 0, 1, 2, 3]


def test_a_chain_behind_a_block_stays_entirely():
    w = world("0123#")
    result = w.step([E, E, E, E])
    assert not result.moved.any()
    assert w.positions.tolist() == [[0, 0], [0, 1], [0, 2], [0, 3]]


def test_a_rotation_moves_everyone():
    w = world("01\n32")
    result = w.step([E, S, W, N])
    assert result.moved.all()
    assert w.positions.tolist() == [[0, 1], [1, 1], [1, 0], [0, 0]]


def test_a_follower_stays_when_the_leader_loses():
    for seed in range(10):
        w = world("01.2", seed=seed)
        result = w.step([E, E, W])
        # Robot 1 and 2 contest cell (0, 2); robot 0 moves only if robot 1 won.
        assert result.moved[0] == result.moved[1]
        assert len({tuple(p) for p in w.positions.tolist()}) == 3


def test_heading_follows_the_last_attempted_move():
    w = world("0#.")
    w.step([E])
    assert w.percepts()[0].heading is Move.E
    w.step([STAY])
    assert w.percepts()[0].heading is Move.E


def test_efficiency_is_collected_over_available():
    w = world("0og.")
    w.step([E])
    metrics = w.metrics
    assert metrics.available_value == 6 and metrics.collected_value == 1
    assert metrics.efficiency == pytest.approx(1 / 6)
    w.step([E])
    assert w.metrics.efficiency == 1.0
    assert w.metrics.summary()["efficiency"] == 1.0


def test_respawned_value_counts_as_available():
    none = {name: {"count": 0, "respawn_rate": 0.0} for name in WorldConfig().kinds}
    kinds = {**none, "ore": {"respawn_rate": 3.0, "count": 2}}
    cfg = WorldConfig(size=6, robots=1, block_fraction=0.0, kinds=kinds)
    w = FungusWorld(cfg, seed=3)
    placed = int((w.grid == w.legend["ore"]).sum())
    for _ in range(3):
        w.step([STAY])
    ores = int((w.grid == w.legend["ore"]).sum())
    assert ores > placed
    assert w.metrics.available_value == ores


def test_metrics_record_eating_and_traces():
    w = world("0fbs.o")
    for _ in range(5):
        w.step([E])
    m = w.metrics.robots[0]
    assert dict(m.fungus_eaten) == {"standard_fungus": 1, "small_fungus": 1, "bad_fungus": 1}
    assert m.bad_fungus_eaten == 1 and m.resources_collected["ore"] == 1 and m.score == 1
    assert m.moves == 5 and m.life_expectancy == 5 and m.alive
    trace = m.energy_trace
    # Diseased from the bad fungus on: 3 a cycle.
    assert trace[0] == 50 and trace.tolist()[1:] == [58, 45, 47, 44, 41]
    summary = w.metrics.summary()
    assert summary["eaten_standard_fungus_mean"] == 1 and summary["collected_ore_mean"] == 1
    assert all(isinstance(v, int | float) for v in summary.values())
    assert m.as_dict()["energy_trace"][0] == 50


def test_energy_trace_can_be_off():
    w = world("0.", record_energy_trace=False)
    w.step([STAY])
    assert w.metrics.energy_trace is None and w.metrics.robots[0].energy_trace is None


def test_step_needs_one_action_per_robot():
    w = world("01")
    with pytest.raises(ValueError):
        w.step([STAY])
    with pytest.raises(ValueError):
        w.step([Action(decision_cost=-1), STAY])


def test_step_batch_matches_step():
    a, b = world("0.f.\n.1..", seed=4), world("0.f.\n.1..", seed=4)
    for moves in ([3, 1], [3, 3], [0, 7]):
        a.step([Action(Move(m)) for m in moves])
        b.step_batch(np.array(moves))
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.energy, b.energy)


def test_max_cycles_ends_the_run():
    w = world("0.", max_cycles=2)
    w.step([STAY])
    assert w.step([STAY]).done and w.done
