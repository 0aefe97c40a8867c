"""Small-scale fading: unit mean power and Doppler-driven slot-to-slot correlation."""

import numpy as np
import pytest

from fungus_world.radio import FadingProcess, doppler_hz, slot_correlation

F = 2.4e9
N = 20000


def _power_correlation(model, k_db, speed, dt=0.01, seed=0):
    fading = FadingProcess(model, k_db, np.random.default_rng(seed), n_links=N)
    before = fading.power()
    fading.advance(slot_correlation(speed, F, dt))
    after = fading.power()
    return before, after, np.corrcoef(before, after)[0, 1]


def test_doppler_at_walking_speed():
    assert doppler_hz(1.0, F) == pytest.approx(8.006, abs=0.01)
    assert slot_correlation(0.0, F, 0.01) == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("model", "k_db"), [("rician", 6.0), ("rayleigh", 6.0), ("rician", -200.0)]
)
def test_mean_power_is_one(model, k_db):
    fading = FadingProcess(model, k_db, np.random.default_rng(1), n_links=N)
    means = []
    for _ in range(5):
        fading.advance(slot_correlation(5.0, F, 0.01))
        means.append(fading.power().mean())
    assert np.mean(means) == pytest.approx(1.0, abs=0.02)


def test_rayleigh_power_is_exponential():
    fading = FadingProcess("rayleigh", 0.0, np.random.default_rng(2), n_links=N)
    p = fading.power()
    assert p.var() == pytest.approx(1.0, abs=0.05)
    assert np.mean(p < 0.1) == pytest.approx(1 - np.exp(-0.1), abs=0.01)


def test_rician_fades_less_than_rayleigh():
    rician = FadingProcess("rician", 10.0, np.random.default_rng(3), n_links=N).power()
    rayleigh = FadingProcess("rayleigh", 10.0, np.random.default_rng(3), n_links=N).power()
    assert rician.var() < 0.5 * rayleigh.var()


def test_slow_robots_see_correlated_fading_fast_ones_do_not():
    _, _, slow = _power_correlation("rayleigh", 0.0, speed=0.1)
    _, _, fast = _power_correlation("rayleigh", 0.0, speed=20.0)
    assert slow > 0.95
    assert abs(fast) < 0.2
    rho = float(slot_correlation(20.0, F, 0.01))
    assert fast == pytest.approx(rho**2, abs=0.05)


def test_none_model_is_flat():
    fading = FadingProcess("none", 6.0, np.random.default_rng(0), n_links=3)
    fading.advance(0.0)
    assert np.array_equal(fading.power(), np.ones(3))


def test_links_added_later_and_advanced_selectively():
    fading = FadingProcess("rician", 6.0, np.random.default_rng(4), n_links=2)
    fading.add_links(3)
    assert fading.n_links == 5
    before = fading.power()
    fading.advance(0.0, links=[1, 3])
    after = fading.power()
    assert np.array_equal(before[[0, 2, 4]], after[[0, 2, 4]])
    assert not np.allclose(before[[1, 3]], after[[1, 3]])


def test_unknown_model_is_rejected():
    with pytest.raises(ValueError, match="fading model"):
        FadingProcess("nakagami", 0.0, np.random.default_rng(0))
