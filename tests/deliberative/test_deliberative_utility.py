"""Artificial economics: value - path_cost * path_length - risk, in energy units."""

from __future__ import annotations

import pytest

from smca.core import MindState
from smca.deliberative import BDIParameters, Beliefs, Deliberation
from smca.deliberative.utility import kind_value, upper_bound
from smca.testing import percept_from_rows

# a small fungus 2 steps west, a standard fungus at the far east end of a 25-wide window
ROW = "." * 25
NEAR_SMALL_FAR_BIG = [ROW] * 12 + ["." * 10 + "f.@" + "." * 11 + "F"] + [ROW] * 12


def deliberation(rows, params, **kw) -> Deliberation:
    state = MindState(0)
    percept = percept_from_rows(rows, **kw)
    state.begin_cycle(percept.cycle)
    return Deliberation(percept, state, params)


def test_a_near_small_reward_beats_a_far_big_one_when_the_path_cost_says_so():
    params = BDIParameters(hunger_weight=0.0)
    bdi = deliberation(NEAR_SMALL_FAR_BIG, params, energy=50.0)
    small = bdi.evaluate("small_fungus", (0, -2))
    big = bdi.evaluate("standard_fungus", (0, 12))
    assert (small.steps, big.steps) == (2, 12)
    assert small.utility == pytest.approx(5 - 2)
    assert big.utility == pytest.approx(10 - 12)
    assert bdi.best(["standard_fungus", "small_fungus"]).kind == "small_fungus"
    cheap = deliberation(NEAR_SMALL_FAR_BIG, BDIParameters(hunger_weight=0.0, path_cost=0.2))
    best = cheap.best(["standard_fungus", "small_fungus"])
    assert best.kind == "standard_fungus" and best.utility == pytest.approx(10 - 2.4)


def test_values_depend_on_the_body():
    params = BDIParameters(hunger_weight=0.0)
    beliefs = Beliefs()
    beliefs.revise(percept_from_rows(["@"], energy=95.0))
    assert kind_value("standard_fungus", beliefs, params) == 5.0  # only 5 room under the cap
    assert kind_value("medicine", beliefs, params) == 0.0  # healthy: nothing to cure
    assert kind_value("golden_ore", beliefs, params) == 5 * params.exchange_rate
    assert kind_value("bad_fungus", beliefs, params) == 0.0
    beliefs.revise(percept_from_rows(["@"], energy=30.0, diseased=True))
    assert kind_value("medicine", beliefs, params) == params.energy_values["medicine"]
    hungry = BDIParameters(hunger_weight=1.0)
    assert kind_value("standard_fungus", beliefs, hungry) == pytest.approx(10 * (1 + 30 / 60))


def test_bad_fungus_beside_the_path_and_an_old_sighting_cost_risk():
    # ore 3 steps east; blocks above the way, bad fungus below it
    rows = [".......", ".......", "..####.", "...@..o", "..bbb..", ".......", "......."]
    params = BDIParameters(bad_fungus_risk=2.0, age_risk=0.5)
    bdi = deliberation(rows, params)
    option = bdi.evaluate("ore", (0, 3))
    assert option.steps == 3 and option.risk == pytest.approx(2.0 * 2)  # (1,0), (1,1) touch
    assert option.utility == pytest.approx(option.value - option.cost - option.risk)
    state = bdi.state
    later = percept_from_rows(["@"], position=(0, 0), cycle=10)
    state.begin_cycle(10)
    aged = Deliberation(later, state, params).evaluate("ore", (0, 3))
    assert aged.risk == pytest.approx(2.0 * 2 + 0.5 * 10)


def test_the_upper_bound_is_never_below_the_planned_utility():
    rows = ["..#....", "..#.o..", "..#.b..", "..#@#..", "..##...", "o......", "...c..."]
    params = BDIParameters()
    bdi = deliberation(rows, params)
    for kind in ("ore", "crystal"):
        for cell in bdi.beliefs.cells_of(kind):
            option = bdi.evaluate(kind, cell)
            assert option is not None
            assert upper_bound(kind, cell, bdi.beliefs, params) >= option.utility


def test_a_target_too_far_to_reach_alive_is_no_option():
    bdi = deliberation(NEAR_SMALL_FAR_BIG, BDIParameters(), energy=20.0)
    assert bdi.evaluate("standard_fungus", (0, 12)) is None  # 12 steps x 2 energy > 20
    assert bdi.evaluate("small_fungus", (0, -2)) is not None
