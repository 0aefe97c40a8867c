"""Beliefs remember what was seen in world coordinates and forget what is seen gone."""

from __future__ import annotations

from smca.core import MindState
from smca.deliberative import Beliefs
from smca.deliberative.beliefs import BELIEFS_KEY, current_beliefs
from smca.testing import SYMBOLS, percept_from_rows

ORE_NE = ["..o..", ".....", "..@..", ".....", "....."]  # ore at offset (-2, 0)
EMPTY5 = [".....", ".....", "..@..", ".....", "....."]


def test_window_cells_land_on_world_coordinates():
    beliefs = Beliefs()
    beliefs.revise(percept_from_rows(ORE_NE, position=(10, 10), energy=42.0, cycle=3))
    assert beliefs.cells_of("ore") == [(8, 10)]
    assert beliefs.kind_at((10, 10)) == "empty"
    assert beliefs.kind_at((13, 10)) is None  # outside the radius-2 window: never seen
    assert (beliefs.position, beliefs.energy, beliefs.cycle) == ((10, 10), 42.0, 3)
    assert beliefs.age((8, 10)) == 0 and beliefs.age((13, 10)) is None


def test_out_of_view_items_are_remembered_with_their_age():
    beliefs = Beliefs()
    beliefs.revise(percept_from_rows(ORE_NE, position=(10, 10), cycle=0))
    beliefs.revise(percept_from_rows(EMPTY5, position=(10, 30), cycle=7))
    assert beliefs.cells_of("ore") == [(8, 10)]
    assert not beliefs.in_view((8, 10))
    assert beliefs.age((8, 10)) == 7


def test_an_item_seen_gone_is_forgotten_and_reported():
    beliefs = Beliefs()
    beliefs.revise(percept_from_rows(ORE_NE, position=(10, 10), cycle=0))
    revision = beliefs.revise(percept_from_rows(EMPTY5, position=(9, 10), cycle=1))
    assert beliefs.cells_of("ore") == []
    assert revision.vanished("ore") == [(8, 10)]
    assert ((8, 10), "ore", "empty") in revision.changed
    assert revision.newly_known == 5  # one new row of five came into view


def test_the_map_grows_in_every_direction_including_negative_coordinates():
    beliefs = Beliefs()
    beliefs.revise(percept_from_rows(ORE_NE, position=(0, 0), cycle=0))
    beliefs.revise(percept_from_rows(ORE_NE, position=(60, -45), cycle=1))
    assert sorted(beliefs.cells_of("ore")) == [(-2, 0), (58, -45)]
    assert beliefs.bounds() == (-2, -47, 62, 2)


def test_other_robots_are_not_remembered_as_obstacles():
    beliefs = Beliefs()
    beliefs.revise(percept_from_rows([".....", ".R...", "..@..", ".....", "....."]))
    assert beliefs.passable((-1, -1))


def test_blocks_and_impassable_kinds_are_not_passable():
    beliefs = Beliefs()
    beliefs.revise(percept_from_rows([".....", ".#b..", "..@..", ".....", "....."]))
    assert not beliefs.passable((-1, -1))
    assert beliefs.passable((-1, 0)) and not beliefs.passable((-1, 0), ["bad_fungus"])
    assert len(beliefs.passable_cells(["bad_fungus"])) == 23


def test_a_border_seen_in_line_marks_the_world_outside():
    beliefs = Beliefs()
    rows = ["XXXXX", ".....", "..@..", ".....", "....."]
    beliefs.revise(percept_from_rows(rows, position=(1, 5)))
    assert beliefs.outside((-1, 5)) and beliefs.outside((-9, 40))
    assert not beliefs.outside((0, 5)) and not beliefs.outside((30, 40))
    _, unknown = beliefs.open_and_unknown(-3, 3, 5, 7)
    assert not unknown[:3].any()  # rows -3..-1: outside, so not "unknown ground"
    assert unknown[-1].all()  # row 5: never seen, maybe inside


def test_worlds_with_other_cell_codes_are_read_by_kind_name():
    reordered = dict(reversed(list(SYMBOLS.items())))  # the same kinds, other codes
    beliefs = Beliefs()
    beliefs.revise(percept_from_rows(ORE_NE, position=(0, 0), cycle=0))
    beliefs.revise(percept_from_rows(ORE_NE, position=(0, 20), cycle=1, symbols=reordered))
    assert sorted(beliefs.cells_of("ore")) == [(-2, 0), (-2, 20)]
    assert beliefs.kind_at((0, 20)) == "empty"


def test_the_mind_keeps_one_beliefs_revised_once_per_cycle():
    state = MindState(0)
    percept = percept_from_rows(ORE_NE, position=(4, 4))
    state.begin_cycle(0)
    first = current_beliefs(percept, state)
    revision = first.last_revision
    assert current_beliefs(percept, state) is first is state.memory[BELIEFS_KEY]
    assert first.last_revision is revision  # not revised twice in one cycle
    state.begin_cycle(1)
    current_beliefs(percept_from_rows(EMPTY5, position=(3, 4), cycle=1), state)
    assert first.cells_of("ore") == []
