"""The reactive batch twins: bit-plane paths equal PathMap, seeking equals SeekKind."""

from __future__ import annotations

from types import MappingProxyType

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from smca.batch import BatchMinds, BatchState, PerceptBatch, kernel_for
from smca.core import COMPASS, Layer, Mind
from smca.reactive import (
    AvoidHarm,
    SeekKind,
    SeekMedicine,
    SeekSmallFungus,
    SeekStandardFungus,
    reactive_agents,
)
from smca.reactive.pathing import PathMap
from smca.reactive.twins import SeekKindKernel, first_hits, first_move, path_layers
from smca.reflexive import reflexive_agents
from smca.reflexive.twins import WindowBits, geometry

KINDS = ("empty", "block", "standard_fungus", "small_fungus", "bad_fungus", "ore", "border")
LEGEND = MappingProxyType({name: code for code, name in enumerate(KINDS)})


def maze(seed: int, m: int, radius: int, walls: float) -> PerceptBatch:
    """Windows thick with blocks and robots, so paths bend and tie."""
    rng = np.random.default_rng(seed)
    w = 2 * radius + 1
    p = np.array([1 - walls, walls, 0.05, 0.05, 0.05, 0.05, 0.0])
    windows = rng.choice(len(KINDS), size=(m, w, w), p=p / p.sum()).astype(np.int8)
    windows[:, radius, radius] = 0
    blocked = windows == LEGEND["block"]
    robots = (rng.random((m, w, w)) < 0.08) & ~blocked
    robots[:, radius, radius] = False
    return PerceptBatch(
        cycle=0,
        index=np.arange(m),
        positions=np.zeros((m, 2), dtype=int),
        headings=rng.integers(1, 9, size=m),
        energy=rng.uniform(0, 100, size=m).round(),
        energy_cap=np.full(m, 100.0),
        diseased=rng.random(m) < 0.5,
        windows=windows,
        blocked=blocked,
        robots=robots,
        legend=LEGEND,
        radius=radius,
    )


def cell_bit(radius: int, r: int, c: int) -> np.uint64:
    return np.uint64(1) << np.uint64(8 * r + c)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), radius=st.integers(1, 3), walls=st.floats(0.0, 0.5))
def test_path_layers_are_the_path_map_of_every_window(seed, radius, walls):
    batch = maze(seed, 8, radius, walls)
    avoid = frozenset({LEGEND["bad_fungus"]})
    paths = path_layers(WindowBits(batch), avoid)
    w = 2 * radius + 1
    for row in range(len(batch)):
        expected = PathMap.build(batch.percept(row), frozenset({"bad_fungus"}))
        for r in range(w):
            for c in range(w):
                bit = cell_bit(radius, r, c)
                layer = np.flatnonzero(paths.layers[:, row] & bit)
                distance = int(layer[0]) + 1 if layer.size else -1
                if (r, c) == (radius, radius):
                    assert expected.distance[r, c] == 0 and distance == -1
                    continue
                assert distance == expected.distance[r, c], (row, r, c)
                if distance > 0:
                    first = np.flatnonzero(paths.first[layer[0], row] & bit)
                    assert COMPASS[int(first[0])].value == expected.first[r, c], (row, r, c)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), radius=st.integers(1, 3), walls=st.floats(0.0, 0.4))
def test_first_move_is_path_map_nearest(seed, radius, walls):
    batch = maze(seed, 10, radius, walls)
    bits = WindowBits(batch)
    paths = path_layers(bits, frozenset({LEGEND["bad_fungus"]}))
    kinds = ["ore", "standard_fungus"]  # two kinds: the first one wins a tie of distance
    planes = bits.planes(np.array([[LEGEND[k] for k in kinds]]))  # (1, 2, m)
    found, layer = first_hits(paths, np.bitwise_or.reduce(planes, axis=1))
    rows = np.flatnonzero(found[0])
    moves = first_move(paths, rows, layer[0, rows], planes[0][:, rows].T)
    for row in range(len(batch)):
        percept = batch.percept(row)
        cells = [percept.offsets_of(kind) + percept.radius for kind in kinds]
        nearest = PathMap.build(percept, frozenset({"bad_fungus"})).nearest(np.concatenate(cells))
        assert (nearest is not None) == bool(found[0, row])
        if nearest is not None:
            assert nearest[0].value == moves[np.searchsorted(rows, row)]


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 10_000), walls=st.floats(0.0, 0.4))
def test_a_big_batch_searching_until_its_targets_finds_what_the_whole_search_finds(seed, walls):
    # From _DROP_ROWS rows on, rows that have reached their targets leave the search;
    # the nearest target and the first move toward it stay those of the whole search.
    batch = maze(seed, 300, 3, walls)
    bits = WindowBits(batch)
    avoid = frozenset({LEGEND["bad_fungus"]})
    planes = bits.planes(np.array([[LEGEND["ore"]], [LEGEND["standard_fungus"]]]))[:, 0]
    until = np.where(np.arange(300) % 3 == 0, planes[0], planes[0] | planes[1])
    whole, partial = path_layers(bits, avoid), path_layers(bits, avoid, until=until)
    assert len(partial.layers) <= len(whole.layers)
    for task in range(2):
        targets = planes[task] & until  # a task asks only where its targets are sought
        found, layer = first_hits(whole, targets[None])
        got, got_layer = first_hits(partial, targets[None])
        assert np.array_equal(found, got)
        rows = np.flatnonzero(found[0])
        assert np.array_equal(layer[0, rows], got_layer[0, rows])
        expected = first_move(whole, rows, layer[0, rows], targets[rows, None])
        moves = first_move(partial, rows, layer[0, rows], targets[rows, None])
        assert np.array_equal(moves, expected)


def test_seek_kernel_mirrors_only_the_known_drives():
    kernel = kernel_for(SeekStandardFungus())
    assert isinstance(kernel, SeekKindKernel)
    assert kernel_for(SeekSmallFungus()) is kernel and kernel_for(SeekMedicine()) is kernel

    class Moody(SeekKind):
        kinds = ("ore",)

        def wants(self, percept, state):
            return state.cycle % 2 == 0

    assert kernel_for(Moody()) is None
    assert kernel_for(AvoidHarm()) is not None


def test_avoid_harm_kinds_reach_the_guard():
    batch = maze(3, 6, 2, 0.1)
    mind = Mind([Layer("reflexive", reflexive_agents()), Layer("reactive", [AvoidHarm()])])
    group = BatchMinds([mind]).groups[0]
    state = BatchState(batch, group.members.generators, np.zeros(len(batch), dtype=int))
    slots, _ = group.slots(np.zeros(len(batch), dtype=int))
    for position, kernel in group.plan.perceive_steps:
        kernel.perceive(slots[position], state)
    assert state.avoided_everywhere == {LEGEND["bad_fungus"]}
    assert state.avoided_by_rows == []


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), walls=st.floats(0.0, 0.4))
def test_reactive_mind_in_mazes_decides_the_same_in_batch(seed, walls):
    def make(s):
        layers = [Layer("reflexive", reflexive_agents()), Layer("reactive", reactive_agents())]
        return Mind(layers, seed=s)

    m = 16
    alone, together = [make(seed + i) for i in range(m)], [make(seed + i) for i in range(m)]
    plan = BatchMinds(together)
    for cycle in range(4):
        batch = maze(seed + cycle, m, 3, walls)
        expected = [mind.decide(batch.percept(row)).move for row, mind in enumerate(alone)]
        np.testing.assert_array_equal(plan.decide(batch).moves, expected)


def test_geometry_of_the_radius_three_window():
    geo = geometry(3)
    assert int(geo.full).bit_count() == 49
    assert int(geo.near).bit_count() == 8
    assert geo.centre == cell_bit(3, 3, 3)
    assert geometry(0).steps.sum() == 0
