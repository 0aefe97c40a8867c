"""Path loss, foliage loss and the shadowing map (notes section 2.2-2.3)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fungus_world.radio import (
    RegularGrid,
    ShadowingMap,
    free_space_loss_db,
    log_distance_loss_db,
    two_ray_breakpoint_m,
    two_ray_loss_db,
    weissberger_loss_db,
)

F = 2.4e9


def test_free_space_loss_at_1_m():
    assert free_space_loss_db(1.0, F) == pytest.approx(40.05, abs=0.01)
    assert free_space_loss_db(1.0, 5.9e9) == pytest.approx(47.86, abs=0.01)


def test_log_distance_matches_free_space_for_n_2_and_is_vectorised():
    d = np.array([1.0, 10.0, 100.0, 1000.0])
    assert np.allclose(log_distance_loss_db(d, F, 2.0, 1.0), free_space_loss_db(d, F))
    loss = log_distance_loss_db(d, F, 2.8, 1.0)
    assert np.allclose(np.diff(loss), 28.0)


def test_two_ray_breakpoint():
    assert two_ray_breakpoint_m(1.5, 1.5, F) == pytest.approx(72.0, abs=1.0)
    assert two_ray_breakpoint_m(1.0, 1.0, F) == pytest.approx(32.0, abs=1.0)
    assert two_ray_breakpoint_m(2.0, 1.0, F) == pytest.approx(64.0, abs=1.0)


def test_two_ray_grows_40_db_per_decade_beyond_breakpoint():
    loss = two_ray_loss_db(np.array([1000.0, 10000.0]), F, 1.5, 1.5)
    assert loss[1] - loss[0] == pytest.approx(40.0, abs=0.1)
    far = 40 * np.log10(1000.0) - 20 * np.log10(1.5) - 20 * np.log10(1.5)
    assert loss[0] == pytest.approx(far, abs=0.1)


def test_two_ray_monotone_beyond_breakpoint_and_continuous_at_it():
    d_c = float(two_ray_breakpoint_m(1.5, 1.5, F))
    d = np.linspace(d_c, 20 * d_c, 2000)
    assert np.all(np.diff(two_ray_loss_db(d, F, 1.5, 1.5)) > 0)
    either_side = two_ray_loss_db(np.array([d_c * (1 - 1e-6), d_c * (1 + 1e-6)]), F, 1.5, 1.5)
    assert abs(either_side[1] - either_side[0]) < 1e-3
    assert np.all(np.isfinite(two_ray_loss_db(np.linspace(1.0, 5000.0, 9999), F, 1.5, 1.5)))


def test_two_ray_nulls_are_floored():
    d = np.linspace(2.0, 72.0, 5000)
    excess = two_ray_loss_db(d, F, 1.5, 1.5, null_floor_db=20.0) - free_space_loss_db(d, F)
    assert excess.max() == pytest.approx(20.0, abs=1e-9)
    assert excess.min() == pytest.approx(-6.02, abs=0.01)


def test_raising_an_antenna_buys_20_log_height_ratio():
    low = two_ray_loss_db(3000.0, F, 1.5, 1.5)
    high = two_ray_loss_db(3000.0, F, 3.0, 1.5)
    assert low - high == pytest.approx(20 * np.log10(2.0), abs=0.05)


@pytest.mark.parametrize(
    ("depth", "loss"),
    [(0.0, 0.0), (-3.0, 0.0), (5.0, 2.9), (14.0, 8.1), (50.0, 17.0), (100.0, 25.6)],
)
def test_weissberger_at_2_4_ghz(depth, loss):
    assert weissberger_loss_db(depth, F) == pytest.approx(loss, abs=0.2)


def test_weissberger_is_vectorised_and_held_beyond_400_m():
    depths = np.array([5.0, 14.0, 400.0, 900.0])
    out = weissberger_loss_db(depths, F)
    assert out.shape == (4,)
    assert out[3] == out[2]


@given(st.integers(0, 4), st.integers(0, 5))
def test_grid_sample_is_exact_at_nodes(iy, ix):
    values = np.arange(30.0).reshape(5, 6) ** 1.5
    grid = RegularGrid(values, x0=2.0, y0=-1.0, dx=3.0, dy=2.0)
    assert grid.sample(2.0 + 3.0 * ix, -1.0 + 2.0 * iy) == pytest.approx(values[iy, ix])


def test_grid_sample_interpolates_linearly_and_clamps():
    grid = RegularGrid(np.array([[0.0, 10.0], [20.0, 30.0]]), 0.0, 0.0, 1.0, 1.0)
    assert grid.sample(0.5, 0.5) == pytest.approx(15.0)
    assert grid.sample(-5.0, 0.0) == pytest.approx(0.0)
    assert grid.sample(9.0, 9.0) == pytest.approx(30.0)


@pytest.fixture(scope="module")
def shadow_maps():
    return [
        ShadowingMap(2000.0, 2000.0, 6.0, 30.0, 10.0, np.random.default_rng(s)) for s in range(4)
    ]


def test_shadowing_std_is_sigma(shadow_maps):
    stds = [m.values_db.std() for m in shadow_maps]
    assert np.mean(stds) == pytest.approx(6.0, rel=0.06)
    assert abs(np.mean([m.values_db.mean() for m in shadow_maps])) < 0.6


def test_shadowing_follows_exponential_correlation(shadow_maps):
    def corr(lag_cells):
        return np.mean(
            [
                np.corrcoef(
                    m.values_db[:, :-lag_cells].ravel(), m.values_db[:, lag_cells:].ravel()
                )[0, 1]
                for m in shadow_maps
            ]
        )

    near, mid, far = corr(1), corr(3), corr(20)
    assert near > mid > far
    assert near == pytest.approx(np.exp(-10 / 30), abs=0.05)
    assert mid == pytest.approx(np.exp(-1.0), abs=0.05)
    assert abs(far) < 0.1


def test_shadowing_value_reads_the_map_and_is_seeded():
    a = ShadowingMap(500.0, 300.0, 6.0, 30.0, 10.0, np.random.default_rng(7))
    b = ShadowingMap(500.0, 300.0, 6.0, 30.0, 10.0, np.random.default_rng(7))
    assert a.values_db.shape == (31, 51)
    assert np.array_equal(a.values_db, b.values_db)
    assert a.value_db(120.0, 40.0) == pytest.approx(a.values_db[4, 12])
    x = np.array([0.0, 55.5, 499.0])
    assert a.value_db(x, x * 0.5).shape == (3,)
    flat = ShadowingMap(100.0, 100.0, 0.0, 30.0, 10.0, np.random.default_rng(0))
    assert np.all(flat.values_db == 0.0)
