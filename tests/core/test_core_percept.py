"""Percept queries: counts and offsets agree with a direct scan of the window, for the
world's codes and for windows a user builds by hand."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from smca.core import Move, Percept

LEGEND = {"empty": 0, "ore": 1, "crystal": 2, "border": 3, "far_code": 7}


def percept(window: np.ndarray) -> Percept:
    side = window.shape[0]
    return Percept(
        cycle=0,
        position=(0, 0),
        heading=Move.N,
        energy=50.0,
        energy_cap=100.0,
        diseased=False,
        window=window,
        blocked=np.zeros(window.shape, dtype=bool),
        robots=np.zeros(window.shape, dtype=bool),
        legend=LEGEND,
        radius=side // 2,
    )


windows = st.integers(0, 3).flatmap(
    lambda r: hnp.arrays(np.int8, (2 * r + 1, 2 * r + 1), elements=st.integers(-1, 4))
)


@settings(max_examples=200, deadline=None)
@given(windows)
def test_counts_and_offsets_match_a_scan(window):
    p = percept(window)
    for kind, code in LEGEND.items():
        expected = np.argwhere(window == code) - p.radius
        assert p.count(kind) == len(expected)
        assert p.sees(kind) == bool(len(expected))
        assert p.offsets_of(kind).tolist() == expected.tolist()
    assert p.count("no_such_kind") == 0 and p.offsets_of("no_such_kind").shape == (0, 2)


def test_a_float_window_is_counted_directly():
    window = np.array([[0.0, 1.0, 1.0], [2.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    p = percept(window)
    assert p.count("ore") == 3 and p.count("crystal") == 1 and p.count("far_code") == 0
    assert p.offsets_of("crystal").tolist() == [[0, -1]]


def test_a_window_of_another_shape_is_scanned():
    window = np.array([[0, 1, 0, 0, 1], [1, 0, 0, 2, 0], [0, 0, 0, 0, 0]], dtype=np.int8)
    p = percept(window)  # radius 1 from its three rows, but five columns
    assert p.count("ore") == 3
    assert p.offsets_of("ore").tolist() == (np.argwhere(window == 1) - 1).tolist()
