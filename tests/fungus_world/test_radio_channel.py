"""The channel object scenarios use, and the energy a slot costs."""

import numpy as np
import pytest

from fungus_world.radio import (
    RadioChannel,
    RadioConfig,
    free_space_loss_db,
    motion_energy_j,
    move_energy_j,
    slot_transmit_energy_j,
    transmit_energy_j,
    two_ray_loss_db,
    weissberger_loss_db,
)

QUIET = RadioConfig(shadowing_sigma_db=0.0, fading_model="none")
TX = np.array([[100.0, 100.0]])
RX = np.array([[300.0, 100.0]])


def _channel(config=QUIET, seed=0, **kwargs):
    return RadioChannel(config, 1000.0, 1000.0, np.random.default_rng(seed), **kwargs)


def test_received_power_is_the_link_budget():
    m = _channel().measure(TX, RX, 20.0)
    expected = 20.0 - (free_space_loss_db(1.0, 2.4e9) + 28.0 * np.log10(200.0))
    assert m.signal_dbm[0] == pytest.approx(expected)
    assert m.noise_dbm[0] == pytest.approx(-97.0)
    assert m.interference_dbm[0] == -np.inf
    assert m.sinr_db[0] == pytest.approx(expected + 97.0)
    assert len(m) == 1


def test_interferer_lowers_sinr_and_raises_rssi():
    for config in (QUIET, RadioConfig()):
        alone = _channel(config, seed=5).measure(TX, RX, 20.0)
        jammed = _channel(config, seed=5).measure(TX, RX, 20.0, [[350.0, 150.0]], [20.0])
        assert jammed.signal_dbm[0] == pytest.approx(alone.signal_dbm[0])
        assert jammed.sinr_db[0] < alone.sinr_db[0]
        assert jammed.rssi_dbm[0] > alone.rssi_dbm[0]
        assert jammed.ber[0] >= alone.ber[0]


def test_interference_mask_and_silent_interferers():
    ch = _channel()
    masked = ch.measure(TX, RX, 20.0, [[350.0, 150.0]], [20.0], interference_mask=[[False]])
    silent = ch.measure(TX, RX, 20.0, [[350.0, 150.0]], [-np.inf])
    assert masked.interference_dbm[0] == -np.inf
    assert silent.interference_dbm[0] == -np.inf


def test_more_power_gives_more_sinr():
    low = _channel(RadioConfig(), seed=3).measure(TX, RX, 10.0)
    high = _channel(RadioConfig(), seed=3).measure(TX, RX, 20.0)
    assert high.sinr_db[0] - low.sinr_db[0] == pytest.approx(10.0)
    assert high.success_probability[0] >= low.success_probability[0]


def test_silent_transmitter_delivers_nothing():
    m = _channel().measure(TX, RX, -np.inf)
    assert m.sinr_db[0] == -np.inf
    assert m.ber[0] == pytest.approx(0.5)
    assert not m.delivered[0]
    assert m.delivered_bits[0] == 0


def test_near_link_delivers_far_link_fails():
    m = _channel().measure([[0.0, 0.0], [0.0, 0.0]], [[50.0, 0.0], [1000.0, 1000.0]], 20.0)
    assert m.success_probability[0] == pytest.approx(1.0)
    assert m.delivered_bits[0] == 8000
    assert m.success_probability[1] < 1e-6
    assert m.delivered_bits[1] == 0


def test_same_seed_same_measurements():
    def run(seed):
        ch = _channel(RadioConfig(), seed=seed)
        rng = np.random.default_rng(99)
        out = []
        for _ in range(5):
            tx, rx, jam = rng.uniform(0, 1000, (3, 4, 2))
            out.append(ch.measure(tx, rx, 15.0, jam, 10.0))
        return out

    a, b, c = run(1), run(1), run(2)
    for ma, mb in zip(a, b, strict=True):
        for name in ma.__dataclass_fields__:
            assert np.array_equal(getattr(ma, name), getattr(mb, name))
    assert not np.array_equal(a[0].signal_dbm, c[0].signal_dbm)


def test_fading_carries_over_between_slots_per_link_id():
    ch = _channel(RadioConfig(shadowing_sigma_db=0.0, fading_model="rayleigh"))
    first = ch.measure(TX, RX, 20.0, link_ids=["a->b"], speed_mps=0.0)
    again = ch.measure(TX, RX, 20.0, link_ids=["a->b"], speed_mps=0.0)
    other = ch.measure(TX, RX, 20.0, link_ids=["c->b"], speed_mps=0.0)
    assert again.fading_db[0] == pytest.approx(first.fading_db[0])
    assert other.fading_db[0] != pytest.approx(first.fading_db[0])
    moved = ch.measure(TX, RX, 20.0, link_ids=["a->b"], speed_mps=30.0)
    assert moved.fading_db[0] != pytest.approx(first.fading_db[0])
    with pytest.raises(ValueError, match="distinct"):
        ch.measure(np.vstack([TX, TX]), np.vstack([RX, RX]), 20.0, link_ids=["x", "x"])


def test_shadowing_map_changes_received_power_by_position():
    ch = _channel(RadioConfig(fading_model="none"), seed=11)
    rx = np.column_stack([np.linspace(0, 1000, 101), np.full(101, 500.0)])
    tx = np.tile([[500.0, 400.0]], (101, 1))
    excess = ch.large_scale_loss_db(tx, rx) - _channel().large_scale_loss_db(tx, rx)
    assert 2.0 < excess.std() < 10.0


def test_two_ray_gains_from_terrain_height():
    config = RadioConfig(path_loss_model="two_ray", shadowing_sigma_db=0.0, fading_model="none")
    terrain = np.zeros((10, 10))
    terrain[5, 8] = 10.0
    flat = _channel(config).measure([[50.0, 550.0]], [[850.0, 550.0]], 20.0)
    hill = _channel(config, terrain=terrain).measure([[50.0, 550.0]], [[850.0, 550.0]], 20.0)
    gain = two_ray_loss_db(800.0, 2.4e9, 1.5, 1.5) - two_ray_loss_db(800.0, 2.4e9, 1.5, 11.5)
    assert hill.signal_dbm[0] - flat.signal_dbm[0] == pytest.approx(gain)
    assert gain > 10.0
    hilly = _channel(config, terrain=lambda x, y: np.where(x > 800, 10.0, 0.0))
    assert hilly.effective_height_m([[850.0, 0.0]])[0] == pytest.approx(11.5)


def test_foliage_adds_weissberger_loss():
    leafy = RadioConfig(shadowing_sigma_db=0.0, fading_model="none", foliage_enabled=True)
    plain = _channel().measure(TX, RX, 20.0)
    dense = _channel(leafy).measure(TX, RX, 20.0)
    assert plain.signal_dbm[0] - dense.signal_dbm[0] == pytest.approx(
        float(weissberger_loss_db(20.0, 2.4e9))
    )
    rows = _channel(leafy, foliage_depth=lambda tx, rx: np.full(len(tx), 50.0)).measure(
        TX, RX, 20.0
    )
    assert plain.signal_dbm[0] - rows.signal_dbm[0] == pytest.approx(17.0, abs=0.2)
    with pytest.raises(ValueError, match="foliage_enabled"):
        _channel(foliage_depth=lambda tx, rx: np.zeros(len(tx)))


def test_transmit_energy_per_slot():
    cfg = RadioConfig()
    assert cfg.packet_airtime_s == pytest.approx(8000 / 3e6)
    assert slot_transmit_energy_j(cfg, 20.0) == pytest.approx(0.1 * (8000 / 3e6) / 0.3)
    assert slot_transmit_energy_j(cfg, -np.inf) == 0.0
    assert transmit_energy_j(30.0, 1.0, 0.5, circuit_power_w=0.2, slot_s=2.0) == pytest.approx(2.4)


def test_motion_energy():
    cfg = RadioConfig()
    assert motion_energy_j(True, 1.0, 1.0, 7.4, 0.29) == pytest.approx(7.69)
    assert motion_energy_j(False, 1.0, 1.0, 7.4, 0.29) == 0.0
    assert np.allclose(move_energy_j(cfg, [0.0, 10.0]), [0.0, 76.9])


def test_mean_received_power_and_forgetting_links():
    ch = _channel(RadioConfig(shadowing_sigma_db=0.0, fading_model="rayleigh"))
    m = ch.measure(TX, RX, 20.0, link_ids=["ab"], speed_mps=0.0)
    mean = ch.mean_received_power_dbm(TX, RX, 20.0)
    assert m.signal_dbm[0] == pytest.approx(mean[0] + m.fading_db[0])
    ch.forget_links()
    fresh = ch.measure(TX, RX, 20.0, link_ids=["ab"], speed_mps=0.0)
    assert fresh.fading_db[0] != pytest.approx(m.fading_db[0])


def test_bad_shapes_are_rejected():
    ch = _channel()
    with pytest.raises(ValueError, match="shape"):
        ch.measure([[0.0, 0.0, 0.0]], RX, 20.0)
    with pytest.raises(ValueError, match="same number"):
        ch.measure(np.vstack([TX, TX]), RX, 20.0)
    with pytest.raises(ValueError, match="interferer_power_dbm"):
        ch.measure(TX, RX, 20.0, [[0.0, 0.0]])


@pytest.mark.parametrize("slot_fading", ["average", "draw"])
@pytest.mark.parametrize("mask", ["pairs", "all"])
def test_a_success_sweep_equals_success_bit_for_bit(slot_fading, mask):
    """One interferer heard per receiver reads the table, several the quadrature."""
    config = RadioConfig(slot_fading=slot_fading)
    rng = np.random.default_rng(4)
    tx, rx = rng.uniform(0, 1000, (4, 2)), rng.uniform(0, 1000, (4, 2))
    reach = (
        ~np.eye(4, dtype=bool)
        if mask == "all"
        else np.array([[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 1], [0, 0, 1, 0]], bool)
    )
    slot = _channel(config, seed=2).draw_slot(tx, rx, tx, interference_mask=reach)
    levels = np.linspace(-10.0, 20.0, 7)
    sweep = slot.success_sweep(levels[:, None])
    for others in ([20.0, 20.0, 20.0, 20.0], [-10.0, 5.0, -np.inf, 20.0], [0.0, 0.0, 0.0, -5.0]):
        expected = slot.success(levels[:, None], np.array(others))
        got = sweep(np.array(others))
        assert got.shape == expected.shape == (7, 4)
        assert np.array_equal(got.view(np.int64), expected.view(np.int64))
