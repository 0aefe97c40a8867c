"""Bounded integers drawn through the bit generator's C interface equal rng.integers."""

from __future__ import annotations

import numpy as np
import pytest

from smca.batch.draws import integer, integers


def _states_equal(a: dict, b: dict) -> bool:
    if a.keys() != b.keys():
        return False
    return all(
        _states_equal(a[k], b[k])
        if isinstance(a[k], dict)
        else np.array_equal(a[k], b[k])
        if isinstance(a[k], np.ndarray)
        else a[k] == b[k]
        for k in a
    )


@pytest.mark.parametrize("kind", [np.random.PCG64, np.random.MT19937, np.random.SFC64])
def test_draws_mixed_with_the_generators_own_equal_its_integers(kind):
    # 32-bit draws keep half a word for the next one: mixing them with 64-bit draws
    # (random, random_raw) and big bounds (rejection) checks the word the C
    # interface hands out is the one rng.integers would take.
    plan = np.random.default_rng(1)
    for seed in range(40):
        reference = np.random.Generator(kind(seed))
        mine = np.random.Generator(kind(seed))
        for op in plan.integers(5, size=120).tolist():
            if op == 0:
                n = int(plan.integers(1, 9))
                assert integer(mine, n) == int(reference.integers(n))
            elif op == 1:
                n = int(plan.integers(1, 2**32))
                assert integer(mine, n) == int(reference.integers(n))
            elif op == 2:
                bounds = plan.integers(1, 9, size=4).tolist()
                assert integers([mine] * 4, bounds) == [int(reference.integers(n)) for n in bounds]
            elif op == 3:
                assert mine.random() == reference.random()
            else:
                assert mine.bit_generator.random_raw() == reference.bit_generator.random_raw()
        assert _states_equal(mine.bit_generator.state, reference.bit_generator.state)


def test_one_bound_for_many_generators_draws_from_each_in_order():
    mine = [np.random.default_rng(s) for s in range(50)]
    reference = [np.random.default_rng(s) for s in range(50)]
    assert integers(mine, 4) == [int(rng.integers(4)) for rng in reference]
    assert integers(mine, 1) == [0] * 50  # a range of one draws nothing
    assert [rng.random() for rng in mine] == [rng.random() for rng in reference]
