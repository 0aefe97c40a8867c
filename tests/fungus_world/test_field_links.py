"""The field's slot loop: links along the DAG, a fresh reading every slot, repositioning,
the oracle's power levels, and the formulas of D_S and D_U'."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fungus_world.field import FieldConfig, FieldWorld, TaskSpec, field_mind
from fungus_world.field.links import (
    FieldLink,
    co_channel,
    first_step,
    path_length_m,
    pipeline_links,
    reachable_offsets,
)
from fungus_world.field.metrics import FieldMetrics
from fungus_world.field.oracle import FieldOracle, best_response_levels, lowest_delivering_levels
from fungus_world.radio import RadioConfig, SlotChannel, move_energy_j, transmit_energy_j
from smca.core import Action, Move
from smca.learning.radio_agents import ReceiverMobilityLearner, TransmitPowerLearner

QUIET = RadioConfig(
    shadowing_sigma_db=0.0, fading_model="none", foliage_enabled=False, n_power_levels=10
)


def _field(**changes) -> FieldConfig:
    base = dict(
        size_m=500.0,
        rows=5,
        cols=5,
        rock_fraction=0.0,
        tree_fraction=0.0,
        chargers=0,
        terrain_relief_m=0.0,
        ridge_height_m=0.0,
        tasks=[TaskSpec(name=n, robots=2, base_slots=50) for n in ("a", "b", "c")],
        edges=[("a", "b"), ("b", "c")],
        radio=QUIET,
        slots=20,
    )
    base.update(changes)
    return FieldConfig(**base)


def _stay(n: int, **kw) -> list[Action]:
    return [Action(Move.STAY, **kw) for _ in range(n)]


# --- links along the DAG -----------------------------------------------------------------


def test_links_pair_the_jth_robot_of_a_crew_with_the_jth_of_its_successors():
    links = pipeline_links([2, 2, 1], [(0, 1), (1, 2)])
    assert links == (
        FieldLink(0, 2, 0),
        FieldLink(1, 3, 0),
        FieldLink(2, 4, 1),
        FieldLink(3, 4, 1),  # a crew of one takes both
    )
    same = co_channel(links)
    assert same[0, 1] and same[1, 0] and same[2, 3] and not same[0, 2] and not same.diagonal().any()


def test_every_link_streams_every_slot_and_the_receiver_hears_a_fresh_reading():
    cfg = _field()
    world = FieldWorld(cfg, seed=1)
    world.place_robots([(0, 0), (4, 4), (0, 2), (4, 2), (2, 0), (2, 4)])
    receivers = set(world.link_receiver.tolist())
    readings = []
    for slot in range(5):
        percepts = world.step(_stay(cfg.n_robots, power_level=10 - slot)).percepts
        assert world.metrics.transmissions_attempted == len(world.links) * (slot + 1)
        for i in range(cfg.n_robots):
            assert percepts[i].extras["heard"] == (i in receivers)
            assert percepts[i].extras["incoming"] == (i in receivers)
            assert percepts[i].extras["sends"] == (i in set(world.link_sender.tolist()))
        readings.append(percepts[2].extras["reception"].sinr_db)
    # a quiet channel: each slot's reading follows that slot's power, one dB step a level
    assert np.all(np.diff(readings) < 0)


def test_the_learners_decide_every_slot_of_the_stream():
    cfg = _field(slots=6)
    world = FieldWorld(cfg, seed=2)
    percepts = world.reset()
    robot = 2  # a middle robot: the receiver of one link, the sender of another
    minds = [
        field_mind(
            "learning",
            "qlearning-compact",
            s,
            power_levels=cfg.power_levels,
            minds=cfg.resolved_minds,
        )
        for s in range(cfg.n_robots)
    ]
    agents = {type(a): a for a in minds[robot].agents()}
    for _ in range(cfg.slots):
        actions = [m.decide(p) for m, p in zip(minds, percepts, strict=True)]
        percepts = world.step(actions).percepts
    assert agents[TransmitPowerLearner].learner.steps == cfg.slots
    assert agents[ReceiverMobilityLearner].learner.steps == cfg.slots
    assert agents[ReceiverMobilityLearner].reposition


# --- repositioning -----------------------------------------------------------------------


def test_a_repositioning_step_costs_its_length_and_stays_within_reach():
    cfg = _field(reposition_m=10.0, reposition_reach_m=20.0)
    world = FieldWorld(cfg, seed=0)
    world.place_robots([(0, 0), (4, 4), (0, 2), (4, 2), (2, 0), (2, 4)])
    actions = _stay(cfg.n_robots)
    actions[2] = Action(Move.STAY, reposition=Move.E)
    actions[3] = Action(Move.STAY, reposition=Move.NE)
    step = world.step(actions)
    assert step.repositioned.tolist() == [False, False, True, True, False, False]
    assert step.reposition_energy_j[2] == pytest.approx(move_energy_j(cfg.radio, 10.0))
    assert step.reposition_energy_j[3] == pytest.approx(move_energy_j(cfg.radio, np.hypot(10, 10)))
    assert world.offsets[2].tolist() == [10.0, 0.0] and world.offsets[3].tolist() == [10.0, -10.0]
    assert np.allclose(world.antenna_xy([2])[0], world.metres(world.positions[2]) + [10.0, 0.0])
    assert world.metrics.reposition_energy_j == pytest.approx(step.reposition_energy_j.sum())
    assert world.metrics.motion_energy_j == 0.0  # task driving is counted apart
    world.step(actions)
    third = world.step(actions)  # a third step east would leave the 20 m reach: refused
    assert not third.repositioned[2] and third.reposition_energy_j[2] == 0.0
    assert world.offsets[2].tolist() == [20.0, 0.0]
    assert world.percepts()[2].extras["reposition_failed"]


def test_a_repositioning_step_does_not_delay_work_and_a_task_move_returns_to_the_centre():
    cfg = _field(
        tasks=[
            TaskSpec(name="a", robots=1, base_slots=3),
            TaskSpec(name="b", robots=1, base_slots=3),
        ],
        edges=[("a", "b")],
    )
    world = FieldWorld(cfg, seed=0)
    world.place_robots([(1, 1), (3, 3)])
    step = world.step([Action(Move.STAY, reposition=Move.S), Action(Move.STAY)])
    assert step.worked[0] and step.repositioned[0] and world.progress[0, 1, 1] == 1
    step = world.step([Action(Move.E, reposition=Move.S), Action(Move.STAY)])
    assert step.moved[0] and not step.repositioned[0]
    assert world.offsets[0].tolist() == [0.0, 0.0]


def test_reposition_lattice_walks():
    offsets = reachable_offsets(10.0, 40.0)
    assert len(offsets) == 81 and np.abs(offsets).max() == 40.0
    assert path_length_m(np.zeros(2), np.array([20.0, 10.0]), 10.0) == pytest.approx(
        10 * np.sqrt(2) + 10
    )
    assert first_step(np.zeros(2), np.array([20.0, 10.0])) == Move.SE  # +x east, +y south
    assert first_step(np.zeros(2), np.zeros(2)) == 0


@settings(max_examples=25, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(0, 8), st.integers(0, 8), st.integers(1, 10)), min_size=1, max_size=12
    ),
    st.integers(0, 3),
)
def test_field_invariants_under_any_actions(script, seed):
    """Antennas stay within reach of their cells, every joule drawn from a battery is
    accounted for, and no stream delivers more than it sends."""
    cfg = _field(reposition_reach_m=20.0, radio=RadioConfig(n_power_levels=10))
    world = FieldWorld(cfg, seed=seed)
    start = world.battery.sum()
    for move, reposition, level in script:
        actions = [
            Action(Move(move if i % 2 else 0), power_level=level, reposition=Move(reposition))
            for i in range(cfg.n_robots)
        ]
        world.step(actions)
        assert (np.abs(world.offsets) <= cfg.reach_m + 1e-9).all()
    m = world.metrics
    drawn = m.transmit_energy_j + m.motion_energy_j + m.reposition_energy_j + m.work_energy_j
    assert start - world.battery.sum() == pytest.approx(drawn - m.charged_energy_j)
    assert drawn == pytest.approx(m.robot_energy_j)
    assert 0 <= m.transmissions_succeeded <= m.transmissions_attempted
    assert m.delivered_bits <= cfg.bits_per_slot * m.transmissions_attempted + 1e-6


# --- the oracle's power levels -----------------------------------------------------------


def _slot(gain_db, cross_db=None, reach=None, radio=QUIET) -> SlotChannel:
    gain = np.asarray(gain_db, dtype=float)
    k = len(gain)
    cross = np.zeros((k, k)) if cross_db is None else np.asarray(cross_db, dtype=float)
    return SlotChannel(
        config=radio,
        large_scale_loss_db=-gain,
        fading_db=np.zeros(k),
        interferer_loss_db=-cross,
        interferer_fading_db=np.zeros((k, k)),
        interferer_reach=None if reach is None else np.asarray(reach, dtype=bool),
        uniforms=np.zeros(k),
        distance_m=np.ones(k),
    )


def _threshold_db(radio: RadioConfig, success: float) -> float:
    """The SINR at which one packet's success reaches ``success`` (bisection)."""
    from fungus_world.radio.averaged import mean_success

    low, high = -40.0, 60.0
    for _ in range(60):
        mid = (low + high) / 2
        low, high = (mid, high) if mean_success(radio, np.array(mid)) < success else (low, mid)
    return high


def test_the_oracle_picks_the_lowest_level_that_delivers_on_a_hand_built_channel():
    levels = np.arange(1, 11)
    levels_dbm = np.asarray(QUIET.tx_power_dbm(levels))
    threshold = _threshold_db(QUIET, 0.99)
    noise = QUIET.noise_floor_dbm
    # the link's gain puts level 7 just above the threshold and level 6 just below it
    target = (levels_dbm[6] + levels_dbm[5]) / 2
    gain = threshold + noise - target
    chosen = lowest_delivering_levels(_slot([gain]), np.zeros((1, 1)), levels_dbm, 0.99)
    assert levels[chosen[0]] == 7
    sinr = levels_dbm[chosen] + gain - noise
    assert sinr >= threshold and levels_dbm[chosen - 1] + gain - noise < threshold
    # the best level is the one of most bits - lambda energy: at or above the lowest that
    # delivers, where the last bits of success still pay for the energy
    worth = np.concatenate([[1000.0], np.linspace(1.0, 2.0, 10)])
    slot = _slot([gain])
    best = best_response_levels(slot, np.zeros((1, 1)), levels_dbm, worth)[0]
    value = slot.success(levels_dbm[:, None], np.array([-np.inf]))[:, 0] * 1000.0 - worth[1:]
    assert best == np.argmax(value) and best >= chosen[0]


def test_the_oracle_raises_levels_against_interference_to_the_minimal_vector():
    levels_dbm = np.asarray(QUIET.tx_power_dbm(np.arange(1, 11)))
    threshold = _threshold_db(QUIET, 0.99)
    noise = QUIET.noise_floor_dbm
    gain = threshold + noise - levels_dbm[2] + 0.1  # level 3 delivers against noise alone
    cross = np.array([[0.0, gain - 30.0], [gain - 30.0, 0.0]])  # 30 dB weaker interferers
    mask = np.array([[False, True], [True, False]])
    alone = lowest_delivering_levels(_slot([gain, gain]), np.zeros((2, 2)), levels_dbm, 0.99)
    both = lowest_delivering_levels(_slot([gain, gain], cross), mask, levels_dbm, 0.99)
    assert alone.tolist() == [2, 2] and (both >= alone).all()
    interference = levels_dbm[both] + gain - 30.0  # each at the other's level
    floor = 10 * np.log10(10 ** (interference / 10) + 10 ** (noise / 10))
    assert (levels_dbm[both] + gain - floor >= threshold).all()


def test_a_hopeless_transmission_falls_back_to_the_cheapest_level():
    levels_dbm = np.asarray(QUIET.tx_power_dbm(np.arange(1, 11)))
    threshold = _threshold_db(QUIET, 0.99)
    gain = threshold + QUIET.noise_floor_dbm - levels_dbm[-1] - 20.0  # 20 dB short at full
    fallback = np.concatenate([[1000.0], np.linspace(1.0, 2.0, 10)])
    slot = _slot([gain])
    chosen = lowest_delivering_levels(slot, np.zeros((1, 1)), levels_dbm, 0.99, fallback)
    assert chosen.tolist() == [0]
    assert lowest_delivering_levels(slot, np.zeros((1, 1)), levels_dbm, 0.99).tolist() == [9]
    assert best_response_levels(slot, np.zeros((1, 1)), levels_dbm, fallback).tolist() == [0]


def test_averaged_fading_gives_the_mean_success_and_the_mean_powers():
    from fungus_world.radio.averaged import averaged_success, mean_success
    from fungus_world.radio.phy import ber, ebn0_from_sinr, packet_success_probability

    radio = RadioConfig(slot_fading="average", rician_k_db=6.0)
    rng = np.random.default_rng(0)
    n = 200_000
    g = (rng.standard_normal(n) + 1j * rng.standard_normal(n)) * np.sqrt(0.5)
    k = 10**0.6
    h = np.abs(np.sqrt(k / (k + 1)) + np.sqrt(1 / (k + 1)) * g) ** 2
    fade = rng.exponential(1.0, n)
    noise = radio.noise_floor_dbm
    for signal, interferer in ((-90.0, -200.0), (-85.0, -95.0), (-80.0, -85.0)):
        sinr = 10 ** (signal / 10) * h / (10 ** (interferer / 10) * fade + 10 ** (noise / 10))
        ebn0 = ebn0_from_sinr(sinr, radio.bandwidth_hz, radio.bit_rate_bps)
        monte_carlo = packet_success_probability(ber("bpsk", ebn0), radio.packet_bits).mean()
        got = averaged_success(radio, np.array([signal]), np.array([[interferer]]), noise)[0]
        assert got == pytest.approx(monte_carlo, abs=0.04)
    # without interference the table agrees with the direct mean
    assert mean_success(radio, np.array([5.0]))[0] == pytest.approx(
        averaged_success(radio, np.array([noise + 5.0]), np.full((1, 1), -np.inf), noise)[0],
        abs=1e-3,
    )
    # the reading of an averaged slot is its mean powers: no fading in the SINR
    slot = SlotChannel(
        config=radio,
        large_scale_loss_db=np.array([100.0]),
        fading_db=np.array([-12.0]),  # a deep fade, which the average does not see
        interferer_loss_db=np.zeros((1, 0)),
        interferer_fading_db=np.zeros((1, 0)),
        interferer_reach=None,
        uniforms=np.array([0.5]),
        distance_m=np.ones(1),
    )
    m = slot.measure(np.array([0.0]))
    assert m.sinr_db[0] == pytest.approx(-100.0 - noise)
    assert m.success_probability[0] == pytest.approx(mean_success(radio, -100.0 - noise), abs=1e-3)


def test_the_oracle_runs_and_beats_full_power_on_a_small_field():
    from fungus_world.field import run_field

    cfg = _field(slots=8, radio=RadioConfig(n_power_levels=10, circuit_power_w=0.5))
    full = run_field(cfg, "full-power", seed=3, iterations=1).total
    oracle = run_field(cfg, "oracle", seed=3, iterations=1).total
    assert oracle.radio_energy_efficiency > full.radio_energy_efficiency
    assert oracle.transmit_energy_j < full.transmit_energy_j
    assert FieldOracle(cfg, 8).price == pytest.approx(cfg.bits_per_slot / cfg.full_slot_energy_j)


# --- D_S, D_U' and the metrics -----------------------------------------------------------


def test_d_s_and_d_u_follow_from_the_energies():
    cfg = FieldConfig(rows=10, cols=10)  # 100 m cells, 100 s slots, 0.5 W circuit power
    radio = cfg.radio
    slot = float(
        transmit_energy_j(
            radio.max_tx_power_dbm, 100.0, radio.pa_efficiency, radio.circuit_power_w, 100.0
        )
    )
    assert cfg.full_slot_energy_j == pytest.approx(slot) == pytest.approx(83.333, abs=1e-3)
    step = float(move_energy_j(radio, 10.0))
    assert cfg.move_energy_j == pytest.approx(step) == pytest.approx(76.9)
    amplifier = 0.1 * 100.0 / radio.pa_efficiency  # 100 mW for 100 s through the PA
    assert cfg.amplifier_slot_energy_j == pytest.approx(amplifier)
    # one dB more at full power for one slot costs amplifier * ln(10) / 10 joules
    assert cfg.move_cost_db == pytest.approx(step / (amplifier * np.log(10) / 10))
    assert cfg.move_cost_db == pytest.approx(10.0, abs=0.05)
    assert cfg.power_cost_mbps == pytest.approx(3.0 * amplifier / 50 / slot)
    given = cfg.updated(minds={"move_cost_db": 4.0, "power_cost_mbps": 0.05})
    assert given.move_cost_db == 4.0 and given.power_cost_mbps == 0.05
    assert cfg.resolved_minds.move_cost_db == pytest.approx(cfg.move_cost_db)


def test_the_energies_are_reported_apart_on_a_hand_built_case():
    m = FieldMetrics(
        delivered_bits=6.0e8,
        transmit_energy_j=100.0,
        reposition_energy_j=50.0,
        link_motion_energy_j=0.0,
        motion_energy_j=300.0,
        work_energy_j=550.0,
        transmissions_attempted=4,
        transmissions_succeeded=3,
        messages_created=2,
        messages_delivered=2,
    )
    assert m.move_energy_j == 50.0 and m.radio_energy_j == 150.0 and m.robot_energy_j == 1000.0
    assert m.radio_energy_efficiency == pytest.approx(4.0e6)
    assert m.energy_efficiency == pytest.approx(6.0e5)
    assert m.success_rate == 0.75 and m.delivery_ratio == 1.0
    summary = m.summary()
    assert summary["move_energy_j"] == 50.0 and summary["transmit_energy_j"] == 100.0


def test_every_field_metric_on_a_hand_built_case():
    """Delivery and success see retries and pending messages apart; progress, power and
    the sums of several episodes follow their definitions."""
    one = FieldMetrics(
        slots=10,
        cells_completed={"ploughing": 4, "sowing": 1},
        workable_cells=5,
        messages_created=4,
        messages_delivered=3,  # one still pending at the end
        messages_pending=1,
        transmissions_attempted=8,  # three retries of a message that failed first
        transmissions_succeeded=3,
        retries=3,
        power_level_sum=8 * 25,
        delivered_bits=3.0e6,
        transmit_energy_j=2.0,
        reposition_energy_j=1.0,
        link_motion_energy_j=0.0,
        battery_mean_j=100.0,
        battery_min_j=40.0,
    )
    assert one.delivery_ratio == 0.75 and one.success_rate == 3 / 8
    assert one.mean_power_level == 25.0
    assert one.pipeline_completion == pytest.approx(5 / 10)
    assert one.radio_energy_efficiency == pytest.approx(1.0e6)
    two = FieldMetrics(
        slots=10,
        cells_completed={"ploughing": 1, "sowing": 0},
        workable_cells=5,
        messages_created=1,
        transmissions_attempted=2,
        power_level_sum=2 * 50,
        delivered_bits=0.0,
        transmit_energy_j=2.0,
        battery_mean_j=50.0,
        battery_min_j=10.0,
    )
    both = FieldMetrics.merged([one, two])
    assert both.slots == 20 and both.cells_completed == {"ploughing": 5, "sowing": 1}
    # ratios of sums, not means of ratios
    assert both.delivery_ratio == pytest.approx(3 / 5)
    assert both.success_rate == pytest.approx(3 / 10)
    assert both.mean_power_level == pytest.approx(300 / 10)
    assert both.radio_energy_efficiency == pytest.approx(3.0e6 / 5.0)
    assert both.battery_mean_j == 75.0 and both.battery_min_j == 10.0
    # nothing sent, nothing spent: zero, not a division by zero
    idle = FieldMetrics()
    assert idle.delivery_ratio == idle.success_rate == idle.radio_energy_efficiency == 0.0
    assert idle.mean_power_level == idle.pipeline_completion == 0.0


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["rician", "none"]))
def test_the_oracle_reads_a_one_interferer_slot_off_one_table_with_the_sweeps_numbers(seed, fading):
    """Where each link hears one interferer at most, the best response reads every round
    off one table over the interferers' levels: the numbers the sweep gives that round,
    bit for bit, so the same levels come out."""
    radio = QUIET.model_copy(update={"slot_fading": "average", "fading_model": fading})
    rng = np.random.default_rng(seed)
    k = 4
    levels_dbm = np.asarray(radio.tx_power_dbm(np.arange(1, 11)))
    gain = radio.noise_floor_dbm - levels_dbm[-1] + rng.uniform(-5.0, 25.0, k)
    cross = gain[:, None] - rng.uniform(0.0, 30.0, (k, k))
    mask = np.zeros((k, k), dtype=bool)
    mask[[0, 1, 2], [1, 0, 3]] = True  # link 3 hears none
    slot = _slot(gain, cross, mask, radio)
    table, heard = slot.success_by_level(levels_dbm[:, None], levels_dbm)
    assert heard.tolist() == mask.tolist()
    chosen = rng.integers(0, 10, k)
    swept = slot.success_sweep(levels_dbm[:, None])(levels_dbm[chosen])
    pick = np.where(heard.any(axis=1), chosen[heard.argmax(axis=1)], 0)
    assert np.array_equal(table[:, pick, np.arange(k)], swept)
    # two interferers at one receiver: no table, the sweep decides
    mask[3, 0] = mask[3, 1] = True
    assert (
        SlotChannel(**{**slot.__dict__, "interferer_reach": mask}).success_by_level(
            levels_dbm[:, None], levels_dbm
        )
        is None
    )
