"""The metacognition layer: the monitor's report, and the three SMCA strategies,
metacomprehension (remedy when stuck), metamanagement (self-tuning, e.g. a wider
perception radius when resources are sparse) and schema training (K-lines)."""

from __future__ import annotations

import pytest

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import run_minds
from smca.core import CycleTrace, Layer, Mind, MindState
from smca.metacognition import Metamanagement, Monitor
from smca.metacognition.monitor import REPORT_KEY, current_report
from smca.metacognition.situation import situation
from smca.minds import build_mind, standard_layer
from smca.testing import percept_from_rows

OPEN = [".....", ".....", "..@..", ".....", "....."]
TWO_ITEMS = [".o...", ".....", "..@..", "...F.", "....b"]  # bad fungus is no resource
DENSE = ["oFo.o", "c...g", "F.@.f", "o...m", "ooFoo"]
ORE = [".....", ".o...", "..@..", ".....", "....."]


def drawn(rows=OPEN, **kw):
    return percept_from_rows(rows, **kw)


# -- the monitor ---------------------------------------------------------------------------


def test_monitor_report_over_a_scripted_window():
    monitor = Monitor(window=5)
    state = MindState(0)
    script = [  # energy, score, diseased, position, rows
        (50, 0, False, (0, 0), OPEN),
        (48, 0, True, (0, 1), TWO_ITEMS),
        (46, 1, True, (0, 1), TWO_ITEMS),
        (44, 1, False, (0, 1), OPEN),
        (42, 3, True, (0, 1), TWO_ITEMS),
    ]
    for cycle, (energy, score, ill, where, rows) in enumerate(script):
        before = current_report(state)
        monitor.perceive(
            drawn(rows, energy=energy, score=score, diseased=ill, position=where, cycle=cycle),
            state,
        )
        if cycle < 4:
            assert not current_report(state).full
    assert before is not None and not before.full
    report = state.memory[REPORT_KEY]
    assert report.full and report.cycles == 5
    assert report.energy_trend == pytest.approx(-2.0)
    assert report.collection_rate == pytest.approx(3 / 4)
    assert report.bad_fungus_eaten == 2  # fell ill twice
    assert report.stuck_cycles == 3  # same cell for the last three cycles
    assert report.resource_density == pytest.approx((3 * 2 / 25) / 5)
    assert "stuck 3" in str(report)


def test_monitor_window_slides_and_the_trend_turns_with_energy():
    monitor = Monitor(window=4)
    state = MindState(0)
    energies = [90, 80, 70, 60, 61, 63, 65, 67]
    for cycle, energy in enumerate(energies):
        monitor.perceive(drawn(energy=energy, cycle=cycle, position=(cycle, 0)), state)
        report = current_report(state)
        if cycle == 3:
            assert report.energy_trend == pytest.approx(-10.0)
    assert report.cycles == 4
    assert report.energy_trend == pytest.approx(2.0)
    assert report.stuck_cycles == 0
    assert report.collection_rate == 0.0


def test_stuck_cycles_are_reported_before_the_window_is_full():
    monitor = Monitor(window=25)
    state = MindState(0)
    for cycle in range(6):
        monitor.perceive(drawn(cycle=cycle), state)
    assert not current_report(state).full
    assert current_report(state).stuck_cycles == 5


# -- metamanagement: the perception radius -------------------------------------------------

NOTHING = {
    kind: {"count": 0, "respawn_rate": 0.0}
    for kind in (
        "standard_fungus",
        "small_fungus",
        "bad_fungus",
        "ore",
        "golden_ore",
        "crystal",
        "medicine",
    )
}


@pytest.mark.parametrize("seed", [0, 3])
def test_metacognition_widens_the_perception_radius_when_resources_are_sparse(seed):
    config = WorldConfig(
        kinds={**NOTHING, "ore": {"count": 2}}, energy_start=100.0, block_fraction=0.05
    )
    world = FungusWorld(config, seed=seed)
    world.reset()
    start = int(world.radius[0])
    radii = []
    mind = build_mind("metacognition", seed=seed, record_trace=True)
    run_minds(
        world,
        [mind],
        cycles=40,
        on_cycle=lambda w, minds, result: radii.append(int(w.radius[0])),
        batch=False,
    )
    assert len(mind.trace) == 40
    requested = [t.action.perception_radius for t in mind.trace]
    assert any(r is not None and r > start for r in requested)
    assert radii[-1] > start and radii == sorted(radii)  # the body's window grew
    assert mind.state.last_percept.radius > start
    tunes = [
        e
        for t in mind.trace
        for e in t.entries
        if e.level == "metacognition" and e.agent == "metamanagement"
    ]
    widen = [e for e in tunes if "body.perception_radius" in e.choice]
    assert widen, [str(e) for e in tunes]
    assert widen[0].choice.startswith(f"adjust body.perception_radius={start + 1}")
    assert "sparse" in widen[0].reason
    assert f"widen perception to {start + 1}" in widen[0].reason


def self_tuning_mind(**kw) -> Mind:
    layers = [standard_layer(level) for level in ("reflexive", "reactive", "deliberative")]
    layers.append(standard_layer("learning"))
    layers.append(standard_layer("metacontrol"))
    layers.append(Layer("metacognition", [Monitor(window=3), Metamanagement(**kw)]))
    return Mind(layers, seed=0, record_trace=True)


def test_radius_widens_on_drawn_sparse_percepts_after_the_window_and_cooldown():
    mind = self_tuning_mind(cooldown=3)
    radii = []
    for cycle in range(8):
        action = mind.decide(drawn(energy=80.0, cycle=cycle, position=(cycle, 0)))
        radii.append(action.perception_radius)
    # the window is full from cycle 2 on, the cooldown allows a change at cycle 2 and 5
    assert radii[2] == 3 and radii[5] == 3
    assert [r for i, r in enumerate(radii) if i not in (2, 5)] == [None] * 6


def test_radius_narrows_when_dense_and_stays_inside_its_bounds():
    mind = self_tuning_mind(cooldown=1, dense_density=0.3, min_radius=2)
    asked = [mind.decide(drawn(DENSE, energy=80.0, cycle=c, position=(c, 0))) for c in range(6)]
    assert not any(a.perception_radius is not None for a in asked)  # already at min_radius
    mind = self_tuning_mind(cooldown=1, dense_density=0.3, min_radius=1)
    asked = [mind.decide(drawn(DENSE, energy=80.0, cycle=c, position=(c, 0))) for c in range(6)]
    assert {a.perception_radius for a in asked} == {None, 1}
    narrow = [e for e in mind.trace[2].entries if e.agent == "metamanagement"]
    assert "dense" in narrow[0].reason


# -- metacomprehension ---------------------------------------------------------------------

BOXED = """
#####
#####
##0##
#####
#####
"""


def run_boxed(cycles=12, **adjust):
    world = FungusWorld.from_layout(BOXED, WorldConfig(), seed=0)
    world.reset()
    mind = build_mind("metacognition", seed=0, record_trace=True)
    for key, value in adjust.items():
        mind.adjust(key, value)
    run_minds(world, [mind], cycles=cycles, batch=False)
    return mind


def metacomprehension_entries(mind):
    return [
        (t.cycle, e)
        for t in mind.trace
        for e in t.entries
        if (e.level, e.agent) == ("metacognition", "metacomprehension")
    ]


def test_a_boxed_in_robot_is_switched_to_bdi_explore_because_it_is_stuck():
    mind = run_boxed()
    entries = metacomprehension_entries(mind)
    assert entries, "metacomprehension never stepped in"
    cycle, first = entries[0]
    assert cycle == 4  # stuck_limit = 4 cycles on the same cell
    assert first.choice == "select bdi_explore"
    assert "stuck for 4 cycles" in first.reason
    assert "switch control to bdi_explore" in first.reason
    trace = mind.trace[cycle]
    assert trace.entries[0] is first  # it dominates the whole mind that cycle
    assert trace.entries[1].agent == "bdi_explore"
    # the remedy holds for remedy_cycles (8), then the robot, still stuck, is remedied again
    remedy = [c for c, e in entries if "remedy continues" in e.reason]
    assert remedy[:7] == list(range(5, 12))
    assert mind.agent("metacomprehension").remedies >= 1


def test_the_stuck_limit_is_tunable():
    mind = run_boxed(cycles=4, **{"metacomprehension.stuck_limit": 2})
    cycle, first = metacomprehension_entries(mind)[0]
    assert cycle == 2 and "stuck for 2 cycles" in first.reason


def test_nothing_collected_while_energy_falls_also_switches_control():
    mind = build_mind("metacognition", seed=0, record_trace=True)
    mind.adjust("metacomprehension.patience", 30)
    mind.adjust("metamanagement.cooldown", 1000)  # keep it quiet
    for cycle in range(32):
        mind.decide(drawn(energy=90.0 - cycle, cycle=cycle, position=(0, cycle)))
    entries = metacomprehension_entries(mind)
    assert entries, "metacomprehension never stepped in"
    cycle, first = entries[0]
    assert cycle == 30
    assert first.reason.startswith("nothing collected for 30 cycles")
    assert first.choice == "select bdi_explore"


# -- schema training (K-lines) -------------------------------------------------------------


def in_control(cycle: int, controller: str) -> CycleTrace:
    trace = CycleTrace(cycle)
    trace.add("metacontrol", "affect_norms", "select q_learner", "content")
    trace.add("learning", "q_learner", f"select {controller}", "learned choice")
    trace.add("deliberative", controller, "select seek_ore", "ore in view")
    return trace


def credit(schema, state, controller, times, start=0, rows=ORE, **kw):
    """``times`` cycles in which the score rose while ``controller`` was in control."""
    score = float(start)
    schema.perceive(drawn(rows, score=score, **kw), state)
    for i in range(times):
        state.last_trace = in_control(i, controller)
        score += 1
        schema.perceive(drawn(rows, score=score, cycle=i + 1, **kw), state)
    return score


def test_klines_remember_who_succeeded_where_once_support_is_reached():
    mind = build_mind("metacognition", seed=0, record_trace=True)
    schema = mind.agent("schema_training")
    signature = situation(drawn(ORE, energy=50.0))
    assert signature == ("mid", "well", "ore")
    score = credit(schema, mind.state, "bdi_collect_ore", 4)
    assert schema.klines[signature]["bdi_collect_ore"] == 4
    assert schema.recall(signature) is None  # support 4 < min_support 5
    state = mind.state
    state.last_trace = in_control(9, "bdi_collect_ore")
    schema.perceive(drawn(ORE, score=score + 1, cycle=9), state)
    assert schema.recall(signature) == ("bdi_collect_ore", 5)
    assert schema.recall(("low", "ill", "medicine")) is None

    # the K-line re-activates the controller in the same situation, and says so
    mind.decide(drawn(ORE, score=score + 1, cycle=10, position=(3, 3)))
    first = mind.last_trace.entries[0]
    assert (first.level, first.agent, first.choice) == (
        "metacognition",
        "schema_training",
        "select bdi_collect_ore",
    )
    assert first.reason.startswith("K-line")
    assert "mid/well/ore" in first.reason and "5 times" in first.reason
    assert mind.last_trace.entries[1].agent == "bdi_collect_ore"


def test_a_meal_credits_the_controller_that_ate():
    mind = build_mind("metacognition", seed=0)
    schema, state = mind.agent("schema_training"), mind.state
    schema.perceive(drawn(ORE, energy=20.0), state)
    for i in range(5):  # energy rises by a fungus each cycle, score unchanged
        state.last_trace = in_control(i, "bdi_eat")
        schema.perceive(drawn(ORE, energy=21.0 + i, cycle=i + 1), state)
    assert schema.klines[("low", "well", "ore")]["bdi_eat"] == 5
    state.last_trace = in_control(6, "bdi_eat")
    schema.perceive(drawn(ORE, energy=24.0, cycle=7), state)  # energy fell: nothing to credit
    assert sum(schema.klines[("low", "well", "ore")].values()) == 5


def test_klines_survive_a_reset_of_the_mind():
    mind = build_mind("metacognition", seed=0, record_trace=True)
    schema = mind.agent("schema_training")
    credit(schema, mind.state, "bdi_collect_ore", 6)
    signature = ("mid", "well", "ore")
    mind.reset(seed=1)
    assert mind.agent("schema_training") is schema
    assert schema.recall(signature) == ("bdi_collect_ore", 6)
    mind.decide(drawn(ORE, cycle=0))
    assert mind.last_trace.entries[0].agent == "schema_training"
    assert "K-line" in mind.last_trace.entries[0].reason


def test_no_kline_fires_without_a_clear_lead_or_in_another_situation():
    mind = build_mind("metacognition", seed=0)
    schema = mind.agent("schema_training")
    score = credit(schema, mind.state, "bdi_collect_ore", 5)
    credit(schema, mind.state, "bdi_explore", 4, start=score)
    # 5 of 9 successes is less than the 0.6 lead
    assert schema.recall(("mid", "well", "ore")) is None
    mind.adjust("schema_training.lead", 0.5)
    assert schema.recall(("mid", "well", "ore")) == ("bdi_collect_ore", 5)
    # a situation never seen: the K-line stays silent, the layers below decide
    mind.decide(drawn(OPEN, energy=90.0, cycle=20))
    assert mind.last_trace.entries[0].agent != "schema_training"


def test_falling_ill_debits_the_controller_and_no_controller_means_no_credit():
    mind = build_mind("metacognition", seed=0)
    schema = mind.agent("schema_training")
    state = mind.state
    schema.perceive(drawn(ORE, energy=50.0), state)
    state.last_trace = in_control(0, "bdi_collect_ore")
    schema.perceive(drawn(ORE, energy=40.0, diseased=True, cycle=1), state)
    assert schema.klines[("mid", "well", "ore")]["bdi_collect_ore"] == -1
    # a cycle that the reactive layer ran alone credits nobody
    trace = CycleTrace(1)
    trace.add("reactive", "seek_ore", "move N", "nearest ore")
    state.last_trace = trace
    schema.perceive(drawn(ORE, energy=40.0, score=5.0, cycle=2), state)
    assert ("mid", "ill", "ore") not in schema.klines
