import math

import pytest
from pydantic import ValidationError

from smca.learning import EpsilonSchedule


def test_linear_holds_warmup_then_interpolates_then_stays():
    s = EpsilonSchedule(start=0.9, end=0.1, decay_steps=100, warmup_steps=50)
    assert s.value(0) == s.value(50) == 0.9
    assert s.value(100) == pytest.approx(0.5)
    assert s.value(125) == pytest.approx(0.3)
    assert s.value(150) == pytest.approx(0.1)
    assert s.value(10_000) == pytest.approx(0.1)


def test_exponential_is_geometric_and_lands_on_end():
    s = EpsilonSchedule(start=0.8, end=0.05, decay_steps=200, kind="exponential")
    assert s.value(0) == pytest.approx(0.8)
    assert s.value(100) == pytest.approx(math.sqrt(0.8 * 0.05))
    assert s.value(200) == pytest.approx(0.05)
    assert s.value(999) == pytest.approx(0.05)
    values = [s.value(t) for t in range(0, 201, 10)]
    assert values == sorted(values, reverse=True)


def test_constant_and_zero_decay():
    assert EpsilonSchedule.constant(0.3).value(12345) == 0.3
    jump = EpsilonSchedule(start=1.0, end=0.2, decay_steps=0, warmup_steps=5)
    assert jump.value(4) == 1.0
    assert jump.value(5) == 0.2


@pytest.mark.parametrize(
    "fields",
    [
        {"start": 1.5},
        {"end": -0.1},
        {"decay_steps": -1},
        {"kind": "cosine"},
        {"kind": "exponential", "end": 0.0},
        {"unknown": 1},
    ],
)
def test_bad_fields_are_refused(fields):
    with pytest.raises(ValidationError):
        EpsilonSchedule(**fields)
