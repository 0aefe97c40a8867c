"""FieldWorld: pipeline order per the DAG, radio coordination, energy, percepts, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from fungus_world.field import KIND_NAMES, LEGEND, FieldConfig, FieldWorld, TaskSpec, field_mind
from fungus_world.radio import RadioConfig, move_energy_j, slot_transmit_energy_j
from smca.core import Action, Move

QUIET = RadioConfig(
    shadowing_sigma_db=0.0, fading_model="none", foliage_enabled=False, n_power_levels=10
)
"""A channel without randomness in the received power: outcomes follow the link budget."""


def _tasks(*names: str, robots: int = 1, base: int = 1) -> list[TaskSpec]:
    return [TaskSpec(name=n, robots=robots, base_slots=base) for n in names]


def _scripted(**changes) -> FieldConfig:
    base = dict(
        transmission="packet",
        size_m=250.0,
        rows=5,
        cols=5,
        rock_fraction=0.0,
        tree_fraction=0.0,
        chargers=0,
        terrain_relief_m=0.0,
        ridge_height_m=0.0,
        tasks=_tasks("ploughing", "levelling"),
        edges=[("ploughing", "levelling")],
        radio=QUIET,
    )
    base.update(changes)
    return FieldConfig(**base)


def _stay(world: FieldWorld, level: int | None = None) -> list[Action]:
    return [Action(Move.STAY, power_level=level) for _ in range(world.n_robots)]


# --- coordination over the radio ---------------------------------------------------------


def test_a_successor_learns_of_a_ready_cell_only_from_a_delivered_message():
    world = FieldWorld(_scripted(), seed=0)
    world.place_robots([(0, 0), (4, 4)])  # plougher, leveller
    world.step(_stay(world, level=0))  # ploughs (0, 0) in one slot; nothing sent yet
    assert world.task_done[0, 0, 0]
    assert [(m.to_kind, m.task, m.cell) for m in world.pending(0)] == [(1, 0, (0, 0))]
    assert world.ready_true(1)[0, 0] and not world.ready_known(1)[0, 0]
    leveller = world.percepts()[1]
    assert not leveller.sees("task") and leveller.extras["nearest_task"] is None

    world.step(_stay(world, level=0))  # level 0: silent, the message waits for free
    assert world.metrics.transmissions_attempted == 0 and len(world.pending(0)) == 1

    step = world.step(_stay(world, level=10))
    assert step.transmitted[0] and step.delivered[0]
    assert world.ready_known(1)[0, 0] and world.pending(0) == []
    percept = world.percepts()
    assert percept[1].extras["nearest_task"] == (-4, -4)
    assert percept[0].radio.delivered and percept[0].extras["pending_messages"] == 0
    assert world.metrics.delivered_bits == QUIET.packet_bits


def test_a_slot_transmission_streams_for_the_whole_slot():
    cfg = _scripted(transmission="slot", radio=QUIET.model_copy(update={"circuit_power_w": 0.5}))
    world = FieldWorld(cfg, seed=0)
    world.place_robots([(0, 0), (4, 4)])
    world.step(_stay(world))  # ploughs (0, 0)
    step = world.step(_stay(world, level=10))
    assert step.transmitted[0] and step.delivered[0]
    m = world.metrics
    assert cfg.bits_per_slot == int(cfg.slot_s * 3e6 // 8000) * 8000
    assert m.delivered_bits == pytest.approx(cfg.bits_per_slot)  # a clean link: all of it
    full = 0.1 * cfg.slot_s / QUIET.pa_efficiency + 0.5 * cfg.slot_s
    assert m.transmit_energy_j == pytest.approx(full)
    assert m.radio_energy_efficiency == pytest.approx(cfg.bits_per_slot / full)
    receiver = world.percepts()[1].extras
    assert receiver["heard"] and receiver["reception"].delivered and receiver["incoming"] == 0


def test_a_silent_robot_has_delivery_ratio_zero():
    world = FieldWorld(_scripted(), seed=0)
    world.place_robots([(0, 0), (4, 4)])
    world.step(_stay(world))  # ploughs (0, 0): one message created
    assert world.percepts()[1].extras["incoming"] == 1  # it waits for the leveller
    for _ in range(5):
        world.step(_stay(world, level=0))
    m = world.metrics
    assert m.messages_created == 1 and m.messages_delivered == 0
    assert m.delivery_ratio == 0.0 and m.transmissions_attempted == 0 and m.success_rate == 0.0
    assert m.radio_energy_efficiency == 0.0


def test_failed_transmissions_are_retried_every_slot_and_cost_energy_each_time():
    weak = QUIET.model_copy(update={"max_tx_power_dbm": -60.0})
    world = FieldWorld(_scripted(radio=weak), seed=0)
    world.place_robots([(0, 0), (4, 4)])
    world.step(_stay(world))  # ploughs (0, 0); the message goes out from the next slot
    battery = world.battery[0]
    per_attempt = float(slot_transmit_energy_j(weak, weak.tx_power_dbm(10)))
    for attempt in range(1, 6):
        step = world.step(_stay(world))
        m = world.metrics
        assert step.transmitted[0] and not step.delivered[0]
        assert m.transmissions_attempted == attempt and m.retries == attempt - 1
        assert m.transmit_energy_j == pytest.approx(attempt * per_attempt)
        assert len(world.pending(0)) == 1 and world.pending(0)[0].attempts == attempt
    assert world.battery[0] == pytest.approx(battery - 5 * per_attempt)
    assert not world.ready_known(1)[0, 0] and world.metrics.success_rate == 0.0
    percept = world.percepts()[0]
    assert percept.extras["last_tx_failed"] and not percept.radio.delivered


def test_a_successor_standing_on_a_truly_ready_cell_does_not_work_it_untold():
    weak = QUIET.model_copy(update={"max_tx_power_dbm": -60.0})
    world = FieldWorld(_scripted(radio=weak), seed=0)
    world.place_robots([(0, 0), (0, 1)])
    world.step(_stay(world))
    world.place_robots([(2, 2), (0, 0)])  # the leveller now stands on the ploughed cell
    for _ in range(4):
        world.step(_stay(world))
    assert world.ready_true(1)[0, 0] and world.progress[1, 0, 0] == 0


def test_all_senders_of_a_slot_interfere():
    config = _scripted(
        tasks=[
            TaskSpec(name="ploughing", robots=2, base_slots=1),
            TaskSpec(name="levelling", robots=1, base_slots=1),
        ]
    )

    def sinr_of_robot_0(level_of_robot_1: int) -> float:
        world = FieldWorld(config, seed=0)
        world.place_robots([(0, 0), (0, 4), (4, 2)])
        world.step(_stay(world))  # both ploughers finish a cell and queue a message
        world.step([Action(Move.STAY, 10), Action(Move.STAY, level_of_robot_1), Action(Move.STAY)])
        return world.percepts()[0].radio.sinr_db

    alone, together = sinr_of_robot_0(0), sinr_of_robot_0(10)
    assert together < alone - 3.0


# --- the pipeline DAG ---------------------------------------------------------------------


def _check_order(world: FieldWorld) -> None:
    progress, done = world.progress, world.task_done
    for kind, preds in enumerate(world.predecessors):
        started = progress[kind] > 0
        for pred in preds:
            assert not (started & ~done[pred]).any(), "a task started before its predecessor"
            assert not (started & ~world.told(kind, pred)).any(), "started without being told"
            assert not (world.told(kind, pred) & ~done[pred]).any(), "told of undone work"


def _run(config: FieldConfig, slots: int, seed: int = 0, check=_check_order) -> FieldWorld:
    world = FieldWorld(config, seed=seed)
    minds = [
        field_mind("reactive", seed=i, power_levels=config.power_levels)
        for i in range(world.n_robots)
    ]
    percepts = world.reset()
    for _ in range(slots):
        percepts = world.step([m.decide(p) for m, p in zip(minds, percepts, strict=True)]).percepts
        check(world)
    return world


SMALL = dict(rows=8, cols=8, chargers=1, radio=QUIET.model_copy(update={"max_tx_power_dbm": 20}))


def test_levelling_never_starts_before_ploughing_on_a_cell():
    config = FieldConfig(
        **SMALL, tasks=[t.model_copy(update={"robots": 1}) for t in FieldConfig().tasks]
    )
    world = _run(config, 120)
    done = world.metrics.cells_completed
    assert done["ploughing"] > done["levelling"] > 0  # levelling followed, never led


def test_a_user_changed_dag_is_honoured():
    tasks = _tasks("ploughing", "levelling", "manuring", "sowing", base=2)
    diamond = [
        ("ploughing", "levelling"),
        ("ploughing", "manuring"),
        ("levelling", "sowing"),
        ("manuring", "sowing"),
    ]
    config = FieldConfig(**SMALL, tasks=tasks, edges=diamond)
    world = FieldWorld(config)
    assert world.predecessors == [(), (0,), (0,), (1, 2)]
    manured_before_levelled = []

    def check(w):
        _check_order(w)
        manured_before_levelled.append(bool((w.progress[2] > 0)[~w.task_done[1]].any()))

    world = _run(config, 150, check=check)
    assert any(manured_before_levelled)  # allowed by this DAG, never by the default chain
    assert world.metrics.cells_completed["sowing"] > 0


# --- energy, percepts, determinism ----------------------------------------------------------


def test_moving_costs_motion_energy_and_a_charger_recharges():
    world = FieldWorld(_scripted(battery_start=0.5), seed=0)
    world.place_robots([(0, 0), (4, 4)])
    before = world.battery
    world.step([Action(Move.S), Action(Move.SE, power_level=0)])  # SE from (4, 4): refused
    cost = float(move_energy_j(world.config.radio, world.config.cell_m))
    assert world.battery[0] == pytest.approx(before[0] - cost) and world.battery[1] == before[1]
    assert world.metrics.motion_energy_j == pytest.approx(cost) and world.metrics.moves == 1
    assert world.percepts()[1].extras["move_failed"]

    config = _scripted(chargers=1, battery_start=0.5)
    world = FieldWorld(config, seed=0)
    charger = tuple(int(v) for v in world.map.chargers[0])
    other = (4, 4) if charger != (4, 4) else (0, 0)
    world.place_robots([charger, other])
    low = world.battery[0]
    world.step(_stay(world, 0))
    assert world.battery[0] == pytest.approx(min(low + 400.0 * config.slot_s, 60_000.0))
    assert world.battery[1] == low and world.percepts()[0].extras["on_charger"]


def test_percepts_show_the_field_from_each_robots_task():
    config = FieldConfig(rows=10, cols=10, radius=2)
    world = FieldWorld(config, seed=4)
    percepts = world.reset()
    assert [p.extras["task"] for p in percepts] == [
        name for t in config.tasks for name in [t.name] * t.robots
    ]
    assert set(LEGEND) == set(KIND_NAMES) and LEGEND["border"] == 6
    for p, (r, c) in zip(percepts, world.positions, strict=True):
        assert p.position == (r, c) and p.window.shape == (5, 5) and p.radius == 2
        assert p.energy == p.energy_cap == config.battery_capacity_j
        assert p.radio.rssi_dbm == pytest.approx(config.radio.noise_floor_dbm)
        assert p.radio.sinr_db == config.sinr_floor_db and not p.radio.delivered
        assert set(p.extras) >= {"pending_messages", "transmitted", "last_tx_failed", "task"}
        for dr in range(-2, 3):
            for dc in range(-2, 3):
                rr, cc = r + dr, c + dc
                kind = p.kind_at(dr, dc)
                if not (0 <= rr < 10 and 0 <= cc < 10):
                    assert kind == "border" and p.blocked[dr + 2, dc + 2]
                    continue
                static = KIND_NAMES[world.map.cells[rr, cc]]
                if static != "empty":
                    assert kind == static
                    assert p.blocked[dr + 2, dc + 2] == (static in ("rock", "tree"))
                elif p.extras["task"] == "ploughing":
                    assert kind == "task"  # the root task is ready everywhere
                else:
                    assert kind == "empty"  # nobody has told this robot anything yet
    others = percepts[0].robots
    assert not others[2, 2] and others.sum() == sum(
        1 for q in world.positions[1:] if np.abs(q - world.positions[0]).max() <= 2
    )


def test_same_seed_same_episode():
    config = FieldConfig(
        rows=8,
        cols=8,
        tasks=_tasks("ploughing", "levelling", "sowing", base=2),
        edges=[("ploughing", "levelling"), ("levelling", "sowing")],
    )

    def episode(seed):
        world = _run(config, 60, seed=seed, check=lambda w: None)
        return world.metrics.summary(), world.positions, world.battery

    a, b, c = episode(5), episode(5), episode(6)
    assert a[0] == b[0]
    np.testing.assert_array_equal(a[1], b[1])
    np.testing.assert_array_equal(a[2], b[2])
    assert a[0] != c[0] or not np.array_equal(a[1], c[1])


def test_bad_actions_are_refused():
    world = FieldWorld(_scripted(), seed=0)
    with pytest.raises(ValueError, match="one action per robot"):
        world.step([None])
    with pytest.raises(ValueError, match="power level 11"):
        world.step([Action(Move.STAY, 11), None])
    with pytest.raises(ValueError, match="share a cell"):
        world.place_robots([(0, 0), (0, 0)])
