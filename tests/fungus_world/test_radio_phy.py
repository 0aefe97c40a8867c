"""Link-budget formulas against textbook values (notes section 2.5-2.7)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from pydantic import ValidationError

from fungus_world.radio import (
    RadioConfig,
    ber,
    bessel_j0,
    dbm_to_mw,
    erfc,
    mw_to_dbm,
    noise_floor_dbm,
    ofdm_rate_bps,
    packet_success_probability,
    rssi_dbm,
    sinr_db,
)


def test_erfc_matches_math_erfc_in_relative_terms():
    x = np.linspace(-5.0, 12.0, 1701)
    reference = np.array([math.erfc(v) for v in x])
    assert np.max(np.abs(erfc(x) / reference - 1.0)) < 2e-7


def test_bessel_j0_known_values_and_integral():
    assert bessel_j0(0.0) == pytest.approx(1.0, abs=1e-7)
    assert bessel_j0(2.404825557695773) == pytest.approx(0.0, abs=1e-7)
    assert bessel_j0(1.0) == pytest.approx(0.7651976866, abs=1e-7)
    theta = np.linspace(0.0, np.pi, 20001)
    for x in (0.5, 2.9, 3.1, 7.0, 25.0):
        integral = np.trapezoid(np.cos(x * np.sin(theta)), theta) / np.pi
        assert bessel_j0(x) == pytest.approx(integral, abs=1e-7)
        assert bessel_j0(-x) == pytest.approx(integral, abs=1e-7)


def test_dbm_round_trip_and_zero_power():
    assert dbm_to_mw(20.0) == pytest.approx(100.0)
    assert mw_to_dbm(1.0) == pytest.approx(0.0)
    assert mw_to_dbm(0.0) == -np.inf
    assert dbm_to_mw(-np.inf) == 0.0


def test_noise_floor_10_mhz_nf_7():
    assert noise_floor_dbm(10e6, 7.0) == pytest.approx(-97.0, abs=0.05)
    assert RadioConfig().noise_floor_dbm == pytest.approx(-97.0, abs=0.05)


def test_bpsk_ber_at_9_6_db_is_about_1e_5():
    p = float(ber("bpsk", 10 ** (9.6 / 10)))
    assert 1e-5 / 1.5 < p < 1e-5 * 1.5


def test_qpsk_equals_bpsk_and_16qam_is_worse():
    g = np.array([1.0, 5.0, 20.0])
    assert np.allclose(ber("qpsk", g), ber("bpsk", g))
    assert np.all(ber("16qam", g) > ber("bpsk", g))


def test_ber_without_signal_is_one_half():
    assert ber("bpsk", 0.0) == pytest.approx(0.5)
    assert ber("16qam", 0.0) <= 0.5
    with pytest.raises(ValueError, match="modulation"):
        ber("64qam", 1.0)


def test_packet_success_probability():
    assert packet_success_probability(0.0, 8000) == 1.0
    assert packet_success_probability(1e-5, 8000) == pytest.approx((1 - 1e-5) ** 8000)
    assert packet_success_probability(0.5, 8000) == 0.0


def test_ofdm_base_rate_is_3_mbps():
    assert ofdm_rate_bps(48, 1, 0.5, 8e-6) == pytest.approx(3e6)
    assert RadioConfig().bit_rate_bps == pytest.approx(3e6)
    assert RadioConfig(modulation="16qam").bit_rate_bps == pytest.approx(12e6)


def test_interference_lowers_sinr_and_raises_rssi():
    noise = -97.0
    alone_sinr = sinr_db(-80.0, [], noise)
    alone_rssi = rssi_dbm(-80.0, [], noise)
    assert alone_sinr == pytest.approx(17.0, abs=1e-9)
    assert sinr_db(-80.0, [-90.0], noise) < alone_sinr
    assert rssi_dbm(-80.0, [-90.0], noise) > alone_rssi


@given(
    st.floats(-120, 0),
    st.lists(st.floats(-130, -40), max_size=5),
    st.floats(-110, -80),
)
def test_rssi_exceeds_every_component_and_sinr_below_snr(signal, interference, noise):
    rssi = rssi_dbm(signal, interference, noise)
    assert rssi >= max([signal, noise, *interference]) - 1e-9
    assert sinr_db(signal, interference, noise) <= signal - noise + 1e-9


def test_power_levels_are_fractions_of_max_in_mw():
    cfg = RadioConfig()
    assert cfg.tx_power_mw(50) == pytest.approx(100.0)
    assert cfg.tx_power_mw(25) == pytest.approx(50.0)
    assert cfg.tx_power_dbm(0) == -np.inf
    with pytest.raises(ValueError, match="power level"):
        cfg.tx_power_mw(51)


def test_config_is_frozen_and_strict():
    cfg = RadioConfig()
    with pytest.raises(ValidationError):
        RadioConfig(carrier_frequency=1e9)
    with pytest.raises(ValidationError):
        RadioConfig(fading_model="nakagami")
    with pytest.raises(ValidationError):
        cfg.bandwidth_hz = 5e6


def test_erfc_of_one_value_gives_the_array_bits():
    """erfc of a single value (Python floats) equals the same values computed together."""
    from fungus_world.radio.special import erfc

    rng = np.random.default_rng(11)
    x = np.concatenate([rng.normal(0.0, 3.0, 4000), [0.0, -0.0, 1e-300, 26.0, -40.0, 40.0]])
    together = erfc(x)
    alone = np.array([erfc(x[i : i + 1])[0] for i in range(len(x))])
    assert alone.view(np.int64).tolist() == together.view(np.int64).tolist()
    assert erfc(np.array([[0.5]])).shape == (1, 1)
