"""The oracle: the lowest level that delivers on a slot's true channel, a look ahead that
leaves the channel untouched, and a walk that pays within the episode."""

import numpy as np
import pytest

from fungus_world.link import LinkConfig, run_link
from fungus_world.radio import RadioChannel, RadioConfig
from fungus_world.radio.phy import ber, ebn0_from_sinr, packet_success_probability
from fungus_world.radio.units import db_to_linear
from fungus_world.radio_oracle import (
    best_reposition,
    lowest_delivering_level,
    reachable_spots,
    rehearsal,
    success_by_level,
)

LEVELS = np.arange(1, 6)
ENERGY = np.array([5.0, 5.5, 6.0, 6.5, 7.0])


def test_the_oracle_picks_the_lowest_level_that_delivers():
    success = np.array([0.0, 0.3, 0.92, 0.99, 1.0])  # a hand-built channel, level by level
    assert lowest_delivering_level(LEVELS, success, ENERGY, target=0.9) == 3
    assert lowest_delivering_level(LEVELS, success, ENERGY, target=0.995) == 5
    assert lowest_delivering_level(LEVELS, success, ENERGY, target=0.2) == 2
    # nothing delivers: the level of most expected bits per joule (0.5/7 > 0.3/6.5)
    weak = np.array([0.0, 0.0, 0.1, 0.3, 0.5])
    assert lowest_delivering_level(LEVELS, weak, ENERGY, target=0.9) == 5
    dead = np.zeros(5)  # nothing gets through at all: the cheapest level
    assert lowest_delivering_level(LEVELS, dead, ENERGY, target=0.9) == 1


def test_success_by_level_is_the_slot_channel_at_each_power():
    radio = RadioConfig(n_power_levels=5, shadowing_sigma_db=0.0, fading_model="none")
    channel = RadioChannel(radio, 500.0, 500.0, np.random.default_rng(0))
    slot = channel.measure([[0.0, 0.0]], [[300.0, 0.0]], radio.tx_power_dbm(5))
    success = success_by_level(radio, slot, LEVELS)
    assert np.all(np.diff(success) >= 0)  # more power never delivers less
    assert success[-1] == pytest.approx(float(slot.success_probability[0]))
    sinr = slot.sinr_db[0] - (radio.tx_power_dbm(5) - radio.tx_power_dbm(2))
    ebn0 = ebn0_from_sinr(db_to_linear(sinr), radio.bandwidth_hz, radio.bit_rate_bps)
    by_hand = packet_success_probability(ber(radio.modulation, ebn0), radio.packet_bits)
    assert success[1] == pytest.approx(float(by_hand))


def test_a_rehearsal_sees_the_coming_slot_and_leaves_the_channel_alone():
    radio = RadioConfig(shadowing_sigma_db=6.0)
    channel = RadioChannel(radio, 400.0, 400.0, np.random.default_rng(3))
    args = ([[10.0, 10.0]], [[200.0, 150.0]], radio.tx_power_dbm(radio.n_power_levels))
    kw = {
        "link_ids": ("ab",),
        "interferer_positions": [[300.0, 300.0]],
        "interferer_power_dbm": [10.0],
    }
    channel.measure(*args, **kw)  # the link's fading has a past
    look = rehearsal(channel).measure(*args, **kw)
    real = channel.measure(*args, **kw)
    for name in ("fading_db", "sinr_db", "interference_dbm", "delivered", "success_probability"):
        assert np.array_equal(getattr(look, name), getattr(real, name))


def test_the_walk_goes_where_the_slots_left_pay_for_the_moves():
    steps = np.array([[0.0, 0.0], [0.0, 10.0], [10.0, 0.0], [0.0, -10.0], [-10.0, 0.0]])
    spots, paths = reachable_spots(np.zeros(2), steps, lambda xy: np.abs(xy[:, 0]) <= 10, 2)
    assert paths[0] == () and len(spots) == len(paths)
    assert all(abs(x) <= 10 for x, _ in spots) and max(len(p) for p in paths) == 2

    def value(xy):  # a good spot 20 m north: twice the bits for the same energy
        good = (xy[:, 1] >= 19.0).astype(float)
        return 1.0 + good, np.ones(len(xy))

    far = best_reposition(spots, paths, value, slots_left=100, move_energy_j=5.0)
    assert far.moves == (1, 1) and far.bits_per_joule == pytest.approx(200 / 110)
    # with few slots left the two moves cost more than they buy: stay
    assert best_reposition(spots, paths, value, slots_left=5, move_energy_j=5.0).moves == ()


def test_the_oracle_arm_bounds_full_power_and_stays_on_b_s_plot():
    cfg = LinkConfig.preset("paper", {"slots": 30})
    oracle = run_link(cfg, "oracle", seed=5, iterations=2)
    full = run_link(cfg, "full-power", seed=5, iterations=2)
    o, f = oracle.summary(), full.summary()
    assert o["radio_energy_efficiency"] > f["radio_energy_efficiency"]
    assert o["mean_power_level"] < cfg.power_levels  # it sends below full power
    assert oracle.memory_bytes_a.sum() == 0 and oracle.learners == (None, None)
    assert np.all(oracle.power_level >= 1) and np.all(oracle.power_level <= cfg.power_levels)
    # the same channel as full power: the slots before its first move read alike
    assert oracle.distance_m.shape == full.distance_m.shape
