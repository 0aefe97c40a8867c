import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from pydantic import ValidationError

from smca.learning import StateQuantiser

RADIO = StateQuantiser(low=[-100.0, -10.0], high=[-40.0, 30.0], bins=[31, 21])


def test_discrete_features_map_to_their_values_row_major():
    q = StateQuantiser.discrete([3, 4])
    assert q.n_states == 12
    assert [q.index([a, b]) for a in range(3) for b in range(4)] == list(range(12))
    assert q.index(np.array([2, 1])) == 2 * 4 + 1


def test_bins_and_clipping():
    q = StateQuantiser(low=[0.0], high=[10.0], bins=[5])
    assert [q.index([x]) for x in (0.0, 1.99, 2.0, 9.99, 10.0)] == [0, 0, 1, 4, 4]
    assert q.index([-1e9]) == 0 and q.index([1e9]) == 4
    assert q.index([-np.inf]) == 0 and q.index([np.inf]) == 4


def test_nan_and_wrong_length_are_errors():
    with pytest.raises(ValueError, match="NaN"):
        RADIO.index([np.nan, 0.0])
    with pytest.raises(ValueError):
        RADIO.index([1.0])
    with pytest.raises(ValueError, match="NaN"):
        RADIO.indices(np.array([[np.nan, 0.0]]))


@given(
    st.lists(
        st.tuples(st.floats(-200, 20, allow_nan=False), st.floats(-50, 80, allow_nan=False)),
        min_size=1,
        max_size=20,
    )
)
def test_index_is_in_range_and_matches_the_batch_version(points):
    obs = np.array(points)
    one_by_one = [RADIO.index(o) for o in obs]
    assert all(0 <= s < RADIO.n_states for s in one_by_one)
    assert RADIO.indices(obs).tolist() == one_by_one


@pytest.mark.parametrize(
    "fields",
    [
        {"low": [0.0], "high": [1.0, 2.0], "bins": [3]},
        {"low": [1.0], "high": [1.0], "bins": [3]},
        {"low": [0.0], "high": [1.0], "bins": [0]},
        {"low": [], "high": [], "bins": []},
    ],
)
def test_bad_quantisers_are_refused(fields):
    with pytest.raises(ValidationError):
        StateQuantiser(**fields)
