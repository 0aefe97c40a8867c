"""The rule for a state's per-cycle containers (``scratch``, ``avoid``, ``body``,
``requests``): the state's own for the episode, cleared in place when each cycle begins,
deciding alone or in batch. An agent that keeps one sees it emptied; an agent that keeps
a copy decides the same both ways."""

from __future__ import annotations

import numpy as np
import pytest

from fungus_world.classic import WorldConfig
from fungus_world.hosting import mind_seeds
from smca.batch import BatchMinds
from smca.core import Layer, Mind, Move, Proposal
from smca.reactive import ReactiveAgent, reactive_agents
from smca.reflexive import reflexive_agents
from smca.testing import random_batch


class Keeper(ReactiveAgent):
    """Keeps the containers it was first handed and notes, each cycle, whether they are
    still the state's and what they hold; ``write`` adds an entry of its own to each."""

    def __init__(self, write: bool) -> None:
        super().__init__("keeper")
        self.write = write
        self.kept: tuple | None = None
        self.seen: list[tuple] = []

    def propose(self, percept, state):
        if self.kept is None:
            self.kept = (state.scratch, state.avoid, state.body, state.requests)
        scratch, avoid, body, requests = self.kept
        same = (scratch is state.scratch, avoid is state.avoid, body is state.body)
        self.seen.append(
            (percept.cycle, same, dict(scratch), set(avoid), requests is state.requests)
        )
        if self.write:
            scratch["mine"] = percept.cycle
            avoid.add("ore")
        return None


class Copier(ReactiveAgent):
    """Follows the rule: keeps a copy of last cycle's notes in ``memory`` and acts on it
    (a step east when the border was adjacent a cycle ago and the energy is odd)."""

    def propose(self, percept, state):
        before = state.memory.get("notes")
        state.memory["notes"] = dict(state.scratch)  # a copy: the scratch is cleared
        if before and before.get("at_border") and int(percept.energy) % 2:
            return Proposal.act(Move.E, "the border was adjacent a cycle ago")
        return None


def mind(agent, seed: int) -> Mind:
    layers = [
        Layer("reflexive", reflexive_agents()),
        Layer("reactive", [agent, *reactive_agents()]),
    ]
    return Mind(layers, seed=seed)


def batches(robots: int, cycles: int):
    return [random_batch(40 + c, robots, 3, cycle=c) for c in range(cycles)]


@pytest.mark.parametrize("write", [False, True])
def test_a_kept_container_is_the_state_s_own_and_emptied_each_cycle_both_ways(write):
    alone = [mind(Keeper(write), seed) for seed in range(4)]
    together = [mind(Keeper(write), seed) for seed in range(4)]
    plan = BatchMinds(together)
    for batch in batches(4, 4):
        plan.decide(batch)
        for robot, one in enumerate(alone):
            one.decide(batch.percept(robot))
    for one, other in zip(alone, together, strict=True):
        mine, theirs = one.agent("keeper").seen, other.agent("keeper").seen
        assert mine == theirs
        for _, same, scratch, avoid, requests in mine:
            assert same == (True, True, True) and requests
            assert "mine" not in scratch and "ore" not in avoid  # last cycle's, cleared
            assert scratch and scratch.keys() <= {"at_border", "in_middle", "toward_middle"}


def test_an_agent_that_keeps_a_copy_runs_the_same_world_both_ways(logged_run):
    """A whole run, where most robots' notes repeat cycle after cycle (their states then
    need no clearing in batch): the same moves and costs, cycle by cycle."""
    config = WorldConfig.scaled(20, 24, max_cycles=40, max_radius=3)

    def run(batch):
        minds = [mind(Copier(), s) for s in mind_seeds(3, 24)]
        moves, summary, _ = logged_run(config, 3, minds, batch)
        return moves, summary, [m.state.memory["notes"] for m in minds]

    alone, together = run(False), run(True)
    assert len(alone[0]) == len(together[0]) > 10
    for (a, ca), (b, cb) in zip(alone[0], together[0], strict=True):
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(ca, cb)
    assert alone[1:] == together[1:]
    assert any(record[0].any() for record in together[0])  # robots moved


def test_a_host_that_changes_the_containers_between_cycles_and_refreshes():
    """What a host writes into the per-cycle containers between cycles is cleared when
    the next cycle begins, in batch as alone, once it has called ``refresh``; and a
    mind decided alone between two batch decisions is begun in full after it. The
    windows repeat, so the notes do, and states left clean need no clearing."""
    alone = [mind(Keeper(False), seed) for seed in range(3)]
    together = [mind(Keeper(False), seed) for seed in range(3)]
    plan = BatchMinds(together)
    for cycle in range(4):
        batch = random_batch(40, 3, 3, cycle=cycle)
        for one in [*alone, *together]:
            one.agent("keeper").write = cycle == 2  # writes only when decided alone
        if cycle == 2:  # the batch minds decided alone for a cycle
            for robot, one in enumerate(together):
                one.decide(batch.percept(robot))
        else:
            plan.decide(batch)
        for robot, one in enumerate(alone):
            one.decide(batch.percept(robot))
        if cycle == 0:
            for one in [*alone, *together]:
                one.state.scratch["host"] = 1
                one.state.avoid.add("host")
            plan.refresh()
    for one, other in zip(alone, together, strict=True):
        mine, theirs = one.agent("keeper").seen, other.agent("keeper").seen
        assert mine == theirs and len(mine) == 4
        for _, _, scratch, avoid, _ in mine:
            assert not {"host", "mine"} & scratch.keys() and not {"host", "ore"} & avoid


def test_the_one_loop_marks_the_states_it_leaves_with_nothing_to_clear():
    """The fast path is taken: after a decision, abstaining robots whose containers hold
    just their notes are marked, those whose agent wrote are not."""
    minds = [mind(Keeper(seed % 2 == 1), seed) for seed in range(6)]
    plan = BatchMinds(minds)
    plan.decide(random_batch(1, 6, 3, cycle=0))
    left = plan.groups[0].members.left
    assert [mark is not None for mark in left] == [True, False] * 3
    plan.refresh()
    assert plan.groups[0].members.left == [None] * 6


def test_a_cycle_decided_again_alone_then_in_batch_is_begun_in_full():
    """A mind decided in batch, then alone for the same cycle (its agent writing this
    time), then in batch for it once more: the last decision clears what the one alone
    wrote, as deciding alone three times does."""
    alone = [mind(Keeper(False), seed) for seed in range(3)]
    together = [mind(Keeper(False), seed) for seed in range(3)]
    plan = BatchMinds(together)
    batch = random_batch(40, 3, 3, cycle=0)
    for step in ("batch", "alone", "batch"):
        for one in [*alone, *together]:
            one.agent("keeper").write = step == "alone"
        if step == "batch":
            plan.decide(batch)
        else:
            for robot, one in enumerate(together):
                one.decide(batch.percept(robot))
        for robot, one in enumerate(alone):
            one.decide(batch.percept(robot))
    for one, other in zip(alone, together, strict=True):
        mine, theirs = one.agent("keeper").seen, other.agent("keeper").seen
        assert mine == theirs and len(mine) == 3
        assert "mine" not in mine[2][2] and "ore" not in mine[2][3]


class FlagSetter(ReactiveAgent):
    """Abstains, but leaves a descent flag of its own set in some cycles (``intent``, a
    falsy ``delegated`` that is not ``False``), and notes the flags it is handed."""

    def __init__(self) -> None:
        super().__init__("flag_setter")
        self.seen: list[tuple] = []

    def propose(self, percept, state):
        flags = (state.delegated, state.selected_by, state.intent)
        self.seen.append((percept.cycle, flags, tuple(type(flag) for flag in flags)))
        if percept.cycle == 1:
            state.intent = Move.N
        elif percept.cycle == 3:
            state.delegated = 0
        return None


def test_a_state_left_with_a_descent_flag_set_is_begun_in_full():
    """A state left clean is not touched at its next begin, flags included: one whose
    agent left ``intent`` or a falsy non-``False`` ``delegated`` is reset, as
    ``begin_cycle`` resets it alone."""
    alone = [mind(FlagSetter(), seed) for seed in range(3)]
    together = [mind(FlagSetter(), seed) for seed in range(3)]
    plan = BatchMinds(together)
    marked = []
    for cycle in range(5):
        batch = random_batch(40, 3, 3, cycle=cycle)  # the same windows: notes repeat
        plan.decide(batch)
        marked.append([mark is not None for mark in plan.groups[0].members.left])
        for robot, one in enumerate(alone):
            one.decide(batch.percept(robot))
    # Left clean after cycles 0, 2 and 4; not after cycles 1 and 3, which set a flag.
    assert marked == [[True] * 3, [False] * 3, [True] * 3, [False] * 3, [True] * 3]
    for one, other in zip(alone, together, strict=True):
        mine, theirs = one.agent("flag_setter").seen, other.agent("flag_setter").seen
        assert mine == theirs and len(mine) == 5
        assert all(flags == (False, None, None) for _, flags, _ in mine)
        assert all(types == (bool, type(None), type(None)) for *_, types in mine)


def test_a_loop_with_other_avoid_kinds_drops_every_mark():
    """Two batches of one group whose robots avoid different kinds (their ``AvoidHarm``
    differs): a loop with the other kinds drops every mark, those of the other batch's
    robots too, so no mark vouches for kinds its state does not hold."""

    def make(seed, kinds):
        reactive = reactive_agents()
        reactive[0].kinds = kinds
        layers = [
            Layer("reflexive", reflexive_agents()),
            Layer("reactive", [Keeper(False), *reactive]),
        ]
        return Mind(layers, seed=seed)

    kinds = [("bad_fungus",), ("bad_fungus",), ("ore",), ("ore",)]
    plan = BatchMinds([make(seed, kind) for seed, kind in enumerate(kinds)])
    assert len(plan.groups) == 1
    left = plan.groups[0].members.left
    batch = random_batch(40, 2, 3, cycle=0)
    plan.decide(batch, np.array([0, 1]))
    assert [mark is not None for mark in left] == [True, True, False, False]
    plan.decide(batch, np.array([2, 3]))
    assert [mark is not None for mark in left] == [False, False, True, True]
    for robot, mind_ in enumerate(plan.minds):
        assert mind_.state.avoid == set(kinds[robot])
