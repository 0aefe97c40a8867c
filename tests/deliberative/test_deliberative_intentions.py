"""An intention holds until new beliefs invalidate it; each ending is recorded."""

from __future__ import annotations

from smca.core import MindState
from smca.deliberative import BDIParameters, Beliefs
from smca.deliberative.intentions import (
    Intention,
    commit,
    current_intention,
    drop,
    reconsiderations,
    replan,
)
from smca.deliberative.utility import Option
from smca.testing import percept_from_rows

ORE_EAST = [".......", ".......", ".......", "...@..o", ".......", ".......", "......."]
PATH = ((0, 0), (0, 1), (0, 2), (0, 3))


def ore_intention(committed: int = 0) -> Intention:
    option = Option("collect_ore", "ore", (0, 3), PATH, 4.0, 3.0, 0.0, 1.0)
    return Intention(option, "bdi_collect_ore", committed)


def believe(rows, **kw) -> Beliefs:
    beliefs = Beliefs()
    beliefs.revise(percept_from_rows(rows, **kw))
    return beliefs


def test_a_fresh_plan_holds():
    intention, beliefs = ore_intention(), believe(ORE_EAST)
    assert intention.invalidated(beliefs, BDIParameters()) is None
    assert intention.achieved(beliefs) is None
    assert intention.next_cell((0, 0)) == (0, 1) and intention.next_cell((0, 2)) == (0, 3)


def test_a_vanished_target_invalidates_the_plan():
    beliefs = believe([row.replace("o", ".") for row in ORE_EAST])
    why = ore_intention().invalidated(beliefs, BDIParameters())
    assert why == "target gone: ore no longer at (0, 3) (now empty)"


def test_a_blocked_path_a_left_path_and_an_old_plan_are_noticed():
    params = BDIParameters(max_plan_age=5)
    blocked = believe([r[:5] + "b" + r[6:] if i == 3 else r for i, r in enumerate(ORE_EAST)])
    assert ore_intention().path_problem(blocked, params) == "path blocked at (0, 2) (bad_fungus)"
    elsewhere = believe(ORE_EAST, position=(1, 0))
    assert ore_intention().path_problem(elsewhere, params).startswith("off the planned path")
    old = believe(ORE_EAST, cycle=9)
    assert ore_intention(committed=3).stale(old.cycle, params) == "plan stale (6 cycles old)"


def test_reaching_the_target_fulfils_the_intention():
    there = believe(ORE_EAST, position=(0, 3))
    assert ore_intention().achieved(there) == "reached (0, 3)"


def test_the_mind_keeps_one_intention_and_logs_how_each_ended():
    state = MindState(0)
    commit(state, ore_intention())
    assert current_intention(state).target == (0, 3)
    shorter = Option("collect_ore", "ore", (0, 3), ((0, 0), (1, 1), (0, 3)), 4.0, 2.0, 0.0, 2.0)
    replan(state, "bdi_collect_ore", shorter, "path blocked at (0, 1) (block)")
    assert current_intention(state).path == shorter.path
    drop(state, "bdi_eat", "eat now dominant: hungry (energy 20 < 30)")
    assert current_intention(state) is None
    log = [(r.outcome, r.why.split(":")[0]) for r in reconsiderations(state)]
    assert log == [("replanned", "path blocked at (0, 1) (block)"), ("dropped", "eat now dominant")]
