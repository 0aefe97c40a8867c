"""Words drawn ahead give every robot the numbers its own generator gives one by one, and
leave each generator, once settled, exactly where those draws leave it."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import smca.batch.ahead as ahead
import smca.batch.state as batch_state
from smca.batch.ahead import WORDS, WordsAhead, keep_half, kept_half
from smca.batch.state import BatchState, Generators
from smca.testing import random_batch

BOUNDS = st.one_of(st.integers(1, 9), st.integers(2**31, 2**32 - 1))  # big: rejections
OPS = st.lists(
    st.tuples(
        st.sampled_from(["random", "integers", "settle", "own"]),
        st.lists(st.integers(0, 5), min_size=1, max_size=6, unique=True),
        st.lists(BOUNDS, min_size=6, max_size=6),
    ),
    max_size=80,
)


def _pair(seeds: list[int]) -> tuple[list[np.random.Generator], list[np.random.Generator]]:
    return [np.random.default_rng(s) for s in seeds], [np.random.default_rng(s) for s in seeds]


@pytest.fixture(params=[True, False], ids=["halves-in-place", "halves-by-state-dict"])
def halves(request, monkeypatch):
    if request.param and not ahead._FAST_HALVES:
        pytest.skip("the kept half cannot be reached in place on this numpy")
    monkeypatch.setattr(ahead, "_FAST_HALVES", request.param)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(ops=OPS, seed=st.integers(0, 2**32 - 1))
def test_draws_ahead_equal_each_generators_own(halves, ops, seed):
    mine, reference = _pair([seed + i for i in range(6)])
    words = WordsAhead([rng.bit_generator for rng in mine])
    for op, members, bounds in ops:
        who = np.array(members, dtype=np.int64)
        if op == "random":
            assert words.random(who).tolist() == [reference[i].random() for i in members]
        elif op == "integers":
            n = bounds[: len(members)]
            want = [int(reference[i].integers(b)) for i, b in zip(members, n, strict=True)]
            assert words.integers(who, np.array(n)).tolist() == want
        elif op == "settle":
            words.settle(who)
            for i in members:
                assert mine[i].bit_generator.state == reference[i].bit_generator.state
        else:  # the robot's own code draws from a settled generator, then the batch again
            words.settle(who)
            for i in members:
                assert mine[i].integers(5) == reference[i].integers(5)
    words.settle()
    for rng, ref in zip(mine, reference, strict=True):
        assert rng.bit_generator.state == ref.bit_generator.state
        assert rng.random() == ref.random()


def test_many_draws_refill_and_settle_back_to_the_generators_place(halves):
    mine, reference = _pair([7, 8, 9])
    words = WordsAhead([rng.bit_generator for rng in mine])
    everyone = np.arange(3)
    for k in range(3 * WORDS + 5):  # past three fills
        if k % 3 == 0:
            assert words.integers(everyone, np.array([4, 1, 6])).tolist() == [
                int(reference[0].integers(4)),
                0,  # a range of one draws nothing
                int(reference[2].integers(6)),
            ]
        else:
            assert words.random(everyone).tolist() == [ref.random() for ref in reference]
    assert (words.read < WORDS).all()  # words are still held ahead
    assert any(
        r.bit_generator.state != m.bit_generator.state for r, m in zip(reference, mine, strict=True)
    )
    words.settle()
    assert [m.bit_generator.state for m in mine] == [r.bit_generator.state for r in reference]


def test_a_generator_keeping_half_a_word_when_taken_passes_it_on(halves):
    mine, reference = _pair([21])
    mine[0].integers(3)
    reference[0].integers(3)  # both keep the high half of a word
    assert kept_half(mine[0].bit_generator)[0]
    words = WordsAhead([mine[0].bit_generator])
    one = np.zeros(1, dtype=np.int64)
    assert words.integers(one, np.array([5])).tolist() == [int(reference[0].integers(5))]
    assert words.random(one).tolist() == [reference[0].random()]
    words.settle()
    assert mine[0].bit_generator.state == reference[0].bit_generator.state


def test_the_kept_half_reads_and_writes_alike_both_ways(monkeypatch):
    bits = np.random.PCG64(5)
    keep_half(bits, True, 77)
    assert (bits.state["has_uint32"], bits.state["uinteger"]) == (1, 77)
    monkeypatch.setattr(ahead, "_FAST_HALVES", False)
    assert kept_half(bits) == (True, 77)
    keep_half(bits, False, 9)
    assert (bits.state["has_uint32"], bits.state["uinteger"]) == (0, 9)


def test_generators_are_held_only_when_many_distinct_and_pcg64(monkeypatch):
    monkeypatch.setattr(batch_state, "AHEAD_MIN", 3)
    assert not Generators([np.random.default_rng(s) for s in range(2)]).hold()
    shared = np.random.default_rng(0)
    assert not Generators([shared] * 4).hold()
    mt = [np.random.Generator(np.random.MT19937(s)) for s in range(4)]
    assert not Generators(mt).hold()
    held = Generators([np.random.default_rng(s) for s in range(4)])
    assert held.hold() and held.ahead is not None
    held.release()
    assert held.ahead is None


def test_a_kernel_asking_for_the_generators_gets_them_settled(monkeypatch):
    monkeypatch.setattr(batch_state, "AHEAD_MIN", 1)
    mine, reference = _pair(list(range(4)))
    generators = Generators(mine)
    assert generators.hold()
    state = BatchState(random_batch(0, 4), generators)
    rows = np.arange(4)
    assert state.uniforms(rows).tolist() == [ref.random() for ref in reference]
    assert state.integers(rows, 8).tolist() == [int(ref.integers(8)) for ref in reference]
    own = state.generators(rows[1:3])  # a kernel drawing itself: its rows come back in place
    assert [rng.integers(1000) for rng in own] == [ref.integers(1000) for ref in reference[1:3]]
    assert state.uniforms(rows).tolist() == [ref.random() for ref in reference]
    generators.release()
    assert [m.bit_generator.state for m in mine] == [r.bit_generator.state for r in reference]


def test_a_group_is_held_only_with_generators_no_other_mind_draws_from(monkeypatch):
    from smca.batch import BatchMinds
    from smca.minds import build_mind

    monkeypatch.setattr(batch_state, "AHEAD_MIN", 1)
    reactive = [build_mind("reactive", seed=s) for s in range(3)]
    reflexive = [build_mind("reflexive", seed=10 + s) for s in range(2)]
    plan = BatchMinds([*reactive, *reflexive])
    with plan.drawing_ahead():
        assert all(g.members.generators.ahead is not None for g in plan.groups)
    assert all(g.members.generators.ahead is None for g in plan.groups)
    reflexive[0].state.rng = reactive[1].state.rng  # one generator, two minds, two groups
    plan = BatchMinds([*reactive, *reflexive])
    with plan.drawing_ahead():
        assert all(g.members.generators.ahead is None for g in plan.groups)
