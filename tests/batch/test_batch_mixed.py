"""Minds that mix batch twins and a user's agents without one: decided together, with the
moves, costs, body requests and random draws of deciding robot by robot, wherever the
user's agents sit in the Additive Dominating Structure."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import mind_seeds, run_minds
from smca.batch import BatchMinds, BatchWarning
from smca.core import (
    COMPASS,
    Action,
    Agent,
    AgentError,
    Layer,
    Mind,
    MindState,
    Move,
    Proposal,
    only_when_selected,
)
from smca.minds import build_mind
from smca.reactive import reactive_agents
from smca.reflexive import reflexive_agents
from smca.testing import check_batch_mind, check_batch_twin, random_batch

BEHAVIOURS = (
    "abstain",  # looks at the percept and the senses' notes, abstains
    "act",  # steps somewhere now and then
    "draw",  # draws from the robot's generator, sometimes acts on the draw
    "avoid",  # adds ore to the cycle's avoid set (the guard must honour it)
    "unavoid",  # takes bad fungus out of the avoid set (the twins cannot follow)
    "tune",  # a proposal that only tunes Wander's turn probability
    "body",  # asks the body for a perception radius, sometimes acts with a power level
    "note",  # overwrites the border notes Wander reads
    "memory",  # remembers across cycles and compares with state.last_percept
    "keep",  # keeps last cycle's percept object and acts on what it showed
    "keep_some",  # keeps the percept of some robots only, and acts on what it showed
)


class Probe(Agent):
    """A user's agent without a batch twin, doing one of :data:`BEHAVIOURS`."""

    def __init__(self, name: str, *, behaviour: str, **kw) -> None:
        super().__init__(name, **kw)
        self.behaviour = behaviour

    def propose(self, percept, state):
        behaviour, energy = self.behaviour, int(percept.energy)
        if behaviour == "abstain":
            state.scratch.get("at_border")
            return None
        if behaviour == "act":
            if (energy + percept.cycle) % 3 == 0:
                return Proposal.act(COMPASS[energy % 8], "probe")
            return None
        if behaviour == "draw":
            if state.rng.random() < 0.3:
                return Proposal.act(COMPASS[int(state.rng.integers(8))], "drawn")
            return None
        if behaviour == "avoid":
            if percept.sees("ore"):
                state.avoid.add("ore")
            return None
        if behaviour == "unavoid":
            if energy % 2:
                state.avoid.discard("bad_fungus")
                if energy % 3 == 0:
                    return Proposal.act(COMPASS[energy % 8], "straight through")
            return None
        if behaviour == "tune":
            if energy % 4 == 0:
                return Proposal.tune("tune", {"wander.turn_probability": (energy % 10) / 10})
            return None
        if behaviour == "body":
            state.request(self, "perception_radius", 2 + energy % 2, "look")
            if energy % 5 == 0:
                return Proposal(reason="shout", action=Action(Move.N, power_level=energy % 3))
            return None
        if behaviour == "note":
            if energy % 3 == 0:
                state.scratch.update(at_border=True, toward_middle=COMPASS[energy % 8])
            return None
        if behaviour == "keep":
            kept = state.memory.get("kept")
            state.memory["kept"] = percept
            if kept is not None and kept.energy > percept.energy and kept.cycle % 2:
                return Proposal.act(Move.E, f"was at {kept.position}, energy {kept.energy}")
            return None
        if behaviour == "keep_some":
            kept = state.memory.pop("kept", None)
            if energy % 3 == 0:
                state.memory["kept"] = percept
            if kept is not None and kept.position != percept.position and energy % 2:
                return Proposal.act(Move.S, f"moved from {kept.position}, energy {kept.energy}")
            return None
        if behaviour == "memory":
            seen = state.memory.get(self.name, 0) + 1
            state.memory[self.name] = seen
            last = state.last_percept
            if last is not None and last.energy > percept.energy and seen % 2:
                return Proposal.act(Move.W, "weaker than last cycle")
            return None
        raise AssertionError(behaviour)


class SensingProbe(Probe):
    """A probe that also perceives: it keeps a count and notes the energy in scratch."""

    def perceive(self, percept, state):
        state.memory["perceived"] = state.memory.get("perceived", 0) + 1
        energy = int(percept.energy)
        if self.behaviour == "avoid":
            state.scratch["energy"] = percept.energy
        elif self.behaviour == "unavoid" and energy % 2:
            state.avoid.discard("bad_fungus")
        elif self.behaviour == "note" and energy % 3 == 1:
            state.scratch["toward_middle"] = COMPASS[energy % 8]


class Helper(Agent):
    """A user's agent that acts only when a higher layer selects it."""

    @only_when_selected
    def propose(self, percept, state):
        if not state.delegated:
            return None
        if int(percept.energy) % 3 == 0:
            return None  # selected, but nothing to do: its layer decides
        return Proposal.act(percept.heading.rotated(2), f"chosen by {state.selected_by}")


class Chooser(Agent):
    """A deliberative user agent: selects one of ``choices``, tunes, or abstains."""

    level = "deliberative"

    def __init__(self, choices, **kw) -> None:
        super().__init__(**kw)
        self.choices = tuple(choices)

    def propose(self, percept, state):
        choice = int(percept.energy) % 5
        if choice < len(self.choices):
            return Proposal.select(self.choices[choice], "chosen")
        if choice == 4:
            return Proposal.tune("tune", {"wander.turn_probability": 0.5})
        return None


def _kind(base: type[Agent], level: str) -> type[Agent]:
    return type(f"{level.title()}{base.__name__}", (base,), {"level": level})


PROBES = {
    (level, base): _kind(base, level)
    for level in ("reflexive", "reactive")
    for base in (Probe, SensingProbe)
}
HELPERS = {level: _kind(Helper, level) for level in ("reflexive", "reactive")}
TARGETS = ("seek_ore", "seek_standard_fungus", "move_forward", "move_left", "wander", "helper")

placement = st.tuples(
    st.sampled_from(BEHAVIOURS),
    st.sampled_from(("reflexive", "reactive")),
    st.integers(0, 12),
    st.booleans(),
)


class LastFirst(Layer):
    """A user's layer that asks its agents in reverse order."""

    def arbitrate(self, candidates, percept, state):
        return super().arbitrate(list(reversed(candidates)), percept, state)


def mixed_mind(seed, placements, helper, chooser, reverse=False, **options) -> Mind:
    reflexive, reactive = reflexive_agents(), reactive_agents()
    layers = {"reflexive": reflexive, "reactive": reactive}
    for i, (behaviour, level, index, sensing) in enumerate(placements):
        agents = layers[level]
        top = len(agents) - 1 if level == "reflexive" else len(agents)  # the guard stays last
        probe = PROBES[level, SensingProbe if sensing else Probe](f"probe{i}", behaviour=behaviour)
        agents.insert(min(index, top), probe)
    if helper is not None:
        layers[helper].insert(0, HELPERS[helper]("helper"))
    mind_layers = [
        Layer("reflexive", reflexive),
        (LastFirst if reverse else Layer)("reactive", reactive),
    ]
    if chooser:
        targets = [t for t in chooser if t != "helper" or helper is not None] or ["wander"]
        reach = dict.fromkeys([*targets, *(a.name for a in reactive)])
        mind_layers.append(Layer("deliberative", [Chooser(targets, dominates=list(reach))]))
    return Mind(mind_layers, seed=seed, **options)


def batches(seed: int, robots: int = 10, cycles: int = 4, radius: int = 3):
    return [random_batch(seed * 100 + c, robots, radius, cycle=c) for c in range(cycles)]


@settings(max_examples=40, deadline=None)
@given(
    placements=st.lists(placement, min_size=1, max_size=3),
    helper=st.sampled_from((None, "reflexive", "reactive")),
    chooser=st.one_of(
        st.none(), st.lists(st.sampled_from(TARGETS), min_size=1, max_size=3, unique=True)
    ),
    reverse=st.booleans(),
    seed=st.integers(0, 1000),
)
def test_user_agents_anywhere_decide_as_one_by_one(placements, helper, chooser, reverse, seed):
    check_batch_mind(
        lambda robot: mixed_mind(seed + robot, placements, helper, chooser, reverse),
        batches(seed),
    )


@pytest.mark.parametrize("behaviour", BEHAVIOURS)
@pytest.mark.parametrize(
    ("level", "index"),
    [
        ("reactive", 0),
        ("reactive", 3),
        ("reactive", 12),
        ("reflexive", 0),
        ("reflexive", 9),
        ("reflexive", 12),
    ],
    ids=["first", "between", "last-reactive", "first-reflexive", "before-wander", "after-wander"],
)
def test_each_behaviour_at_each_position(behaviour, level, index):
    for sensing in (False, True):
        place = [(behaviour, level, index, sensing)]
        check_batch_mind(
            lambda robot, p=place: mixed_mind(robot, p, None, None), batches(index + 3)
        )


@pytest.mark.parametrize("target", TARGETS)
def test_delegating_to_twins_and_to_user_agents(target):
    place = [("abstain", "reactive", 0, False)]
    check_batch_mind(
        lambda robot: mixed_mind(robot, place, "reflexive", [target, "wander"]),
        batches(7, cycles=5),
    )


@pytest.mark.parametrize("charge", [True, False])
@pytest.mark.parametrize("target", ["helper", "move_forward", "seek_ore"])
def test_a_bypassed_layer_pays_in_batch_as_alone(target, charge):
    """The deliberative chooser selecting a reflexive agent bypasses the reactive layer,
    which pays its cost under the default rule and not under the other, in batch as one
    by one; selecting a reactive agent bypasses nothing."""
    place = [("abstain", "reactive", 0, False)]
    costs = {"reflexive": 0.5, "reactive": 0.25, "deliberative": 0.125}

    def make(robot, rule=charge):
        return mixed_mind(
            robot,
            place,
            "reflexive",
            [target],
            decision_costs=costs,
            charge_bypassed_layers=rule,
        )

    check_batch_mind(make, batches(7, cycles=5))
    paid = {}
    for rule in (True, False):
        plan = BatchMinds([make(robot, rule) for robot in range(10)])
        paid[rule] = sum(float(plan.decide(b).decision_costs.sum()) for b in batches(7, cycles=5))
    bypasses = target != "seek_ore"  # seek_ore is a reactive agent
    assert (paid[True] > paid[False]) is bypasses


def test_check_batch_twin_still_wants_twins_for_every_agent():
    place = [("abstain", "reactive", 0, False)]
    with pytest.raises(AssertionError, match="no batch twin for probe0"):
        check_batch_twin(lambda robot: mixed_mind(robot, place, None, None), batches(0))


def test_a_mixed_mind_is_one_group_and_asks_only_its_user_agent_robot_by_robot():
    asked = []

    class Counting(PROBES["reactive", Probe]):
        def propose(self, percept, state):
            asked.append(percept.extras["robot"])
            return None

    def make(seed):
        reactive = [Counting("counting", behaviour="abstain"), *reactive_agents()]
        return Mind(
            [Layer("reflexive", reflexive_agents()), Layer("reactive", reactive)], seed=seed
        )

    plan = BatchMinds([make(i) for i in range(8)])
    assert len(plan.groups) == 1 and plan.batched.all() and plan.groups[0].plan.mixed
    decision = plan.decide(random_batch(3, 8))
    assert sorted(asked) == list(range(8)) and decision.actions == {}


def test_agents_that_read_the_trace_are_named_once():
    class TraceReader(PROBES["reactive", Probe]):
        reads_trace = True

    def make(seed):
        reactive = [TraceReader("reader", behaviour="abstain"), *reactive_agents()]
        return Mind(
            [Layer("reflexive", reflexive_agents()), Layer("reactive", reactive)], seed=seed
        )

    config = WorldConfig.scaled(20, 6, max_cycles=3)
    with pytest.warns(
        BatchWarning, match=r"6 of 6 minds .*'reader' \(TraceReader\) reads state.last_trace"
    ):
        run_minds(FungusWorld(config, seed=0), [make(s) for s in mind_seeds(0, 6)], batch=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        run_minds(
            FungusWorld(config, seed=0), [build_mind("reactive", seed=s) for s in mind_seeds(0, 6)]
        )


def test_an_undeclared_trace_reader_is_stopped_with_a_clear_message():
    class Sneaky(PROBES["reactive", Probe]):
        def propose(self, percept, state):
            trace = state.last_trace
            return None if trace is None or trace.dominant is None else None

    def make(seed):
        reactive = [Sneaky("sneaky", behaviour="abstain"), *reactive_agents()]
        return Mind(
            [Layer("reflexive", reflexive_agents()), Layer("reactive", reactive)], seed=seed
        )

    minds = [make(i) for i in range(4)]
    plan = BatchMinds(minds)
    plan.decide(random_batch(0, 4, cycle=0))  # a fresh state: no trace yet either way
    with pytest.raises(
        AgentError, match="'sneaky' at cycle 1, robot 0: .*keeps no decision trace.*reads_trace"
    ):
        plan.decide(random_batch(1, 4, cycle=1))
    assert repr(minds[0].state.last_trace) == "NO_TRACE"


def test_a_mind_decided_in_batch_then_alone_keeps_a_plain_state():
    minds = [mixed_mind(i, [("act", "reactive", 0, False)], None, None) for i in range(3)]
    BatchMinds(minds).decide(random_batch(0, 3, cycle=0))
    state = minds[0].state
    assert type(state) is MindState and state.cycle == 0 and state.last_percept.cycle == 0
    minds[0].decide(random_batch(1, 3, cycle=1).percept(0))
    assert minds[0].state is state and state.last_trace.cycle == 1


def test_states_decided_in_batch_hold_what_the_agents_without_a_twin_saw():
    class Idle(PROBES["reactive", Probe]):
        def propose(self, percept, state):
            return None

    def make(seed):
        reactive = [Idle("idle", behaviour="abstain"), *reactive_agents()]
        return Mind(
            [Layer("reflexive", reflexive_agents()), Layer("reactive", reactive)], seed=seed
        )

    together, alone = [make(i) for i in range(4)], [make(i) for i in range(4)]
    plan = BatchMinds(together)
    for cycle in range(2):
        batch = random_batch(cycle, 4, cycle=cycle)
        plan.decide(batch)
        for robot, mind in enumerate(alone):
            mind.decide(batch.percept(robot))
    state, reference = together[1].state, alone[1].state
    assert type(state) is MindState
    assert (state.cycle, state.avoid) == (1, reference.avoid)
    assert state.scratch and state.scratch.items() <= reference.scratch.items()  # the senses' notes
    assert state.last_percept.position == reference.last_percept.position
    state.intent = Move.N  # a host's write between cycles reaches no decision
    state.delegated = True
    for cycle in range(2, 6):
        batch = random_batch(cycle, 4, cycle=cycle)
        moves = plan.decide(batch).moves.tolist()
        assert moves == [mind.decide(batch.percept(r)).move for r, mind in enumerate(alone)]


@pytest.mark.parametrize(
    "placements",
    [
        [("body", "reactive", 0, True)],
        [("tune", "reflexive", 3, False), ("memory", "reactive", 2, True)],
        [("unavoid", "reactive", 1, False), ("avoid", "reflexive", 0, True)],
    ],
)
def test_mixed_minds_run_the_same_world_both_ways(placements, logged_run):
    config = WorldConfig.scaled(24, 30, max_cycles=60, max_radius=3)

    def run(batch):
        minds = [
            mixed_mind(s, placements, "reactive", ["helper", "seek_ore"]) for s in mind_seeds(5, 30)
        ]
        moves, summary, world = logged_run(config, 5, minds, batch)
        return moves, summary, world.radius

    alone, together = run(False), run(True)
    assert len(alone[0]) == len(together[0]) > 0
    for (a, ca), (b, cb) in zip(alone[0], together[0], strict=True):
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(ca, cb)
    assert alone[1] == together[1]
    np.testing.assert_array_equal(alone[2], together[2])


@pytest.mark.parametrize("behaviour", ("abstain", "unavoid", "note", "act"))
def test_a_layer_with_its_own_arbitrate_is_asked_robot_by_robot(behaviour):
    place = [(behaviour, "reactive", 2, True)]
    check_batch_mind(lambda robot: mixed_mind(robot, place, None, None, True), batches(11))


def test_states_of_another_class_and_costs_per_mind():
    from smca.core import MindState

    def make(robot):
        mind = mixed_mind(robot, [("memory", "reactive", 0, True)], None, None)
        mind.decision_costs["reactive"] = 0.1 * (robot % 3)
        if robot % 2:
            mind.state = MindState(robot)
            mind.state.agents = mind._agents
        return mind

    check_batch_mind(make, batches(4))


def test_minds_that_cannot_be_batched_say_why():
    class Impatient(Mind):
        def decide(self, percept):
            return super().decide(percept)

    def guarded(seed, guard):
        agents = [a for a in reflexive_agents()[:-1]] + [guard]
        return Mind([Layer("reflexive", agents)], seed=seed)

    from smca.reflexive import CollisionGuard

    class Careful(CollisionGuard):
        def legalise(self, percept, state, move):
            return super().legalise(percept, state, move)

    minds = [
        Impatient([Layer("reflexive", reflexive_agents())]),
        build_mind("reactive", record_trace=True),
        guarded(0, Careful()),
        guarded(1, CollisionGuard()),
    ]
    plan = BatchMinds(minds)
    assert plan.reasons == {
        0: "Impatient overrides decide",
        1: "it records its decision trace (record_trace=True)",
        2: "its guard 'careful' (Careful) has no batch twin",
    }
    assert plan.explain().startswith("3 of 4 minds are decided robot by robot: 1 ('reflexive'")


def test_a_layer_of_only_the_guard_costs_nothing_and_is_skipped():
    from smca.reflexive import CollisionGuard

    def make(seed):
        layers = [Layer("reflexive", [CollisionGuard()]), Layer("reactive", reactive_agents())]
        return Mind(layers, seed=seed, decision_costs={"reflexive": 1.0})

    check_batch_twin(make, batches(2))


def test_misbehaving_user_agents_are_named_in_batch_too():
    class Wild(PROBES["reactive", Probe]):
        def propose(self, percept, state):
            if self.behaviour == "delegate":
                return Proposal.select("seek_nothing", "nowhere")
            if self.behaviour == "junk":
                return Proposal(reason="junk", action="N")
            return None

    class Clumsy(PROBES["reactive", SensingProbe]):
        def perceive(self, percept, state):
            raise KeyError("lost")

    def make(agent):
        reactive = [agent, *reactive_agents()]
        return Mind([Layer("reflexive", reflexive_agents()), Layer("reactive", reactive)])

    cases = [
        (Wild("wild", behaviour="delegate"), "'wild' at cycle 0, robot 0: delegated to 'seek_no"),
        (Wild("wild", behaviour="junk"), "'wild' at cycle 0, robot 0: proposed the action 'N'"),
        (Clumsy("clumsy", behaviour="abstain"), "'clumsy' at cycle 0, robot 0: perceive"),
    ]
    for agent, start in cases:
        batch = random_batch(0, 1)
        with pytest.raises(AgentError) as alone:
            make(agent).decide(batch.percept(0))
        with pytest.raises(AgentError) as together:
            BatchMinds([make(agent)]).decide(batch)
        assert start in str(alone.value)
        assert str(together.value) == str(alone.value)
        assert together.value.robot == 0


def test_a_state_begun_with_notes_is_the_state_begin_cycle_leaves_with_them():
    from smca.batch.rows import _begin

    def used(state):
        state.cycle, state.delegated, state.selected_by, state.intent = 3, True, "x", Move.N
        state.scratch["old"], state.body["perception_radius"] = 1, 2
        state.avoid.add("ore")
        state.requests.append(("reactive", "a", "perception_radius", 2, ""))
        state.memory["kept"] = 5
        return state

    notes = {"at_border": False, "toward_middle": None}
    begun, reference = used(MindState(0)), used(MindState(0))
    _begin([begun], 7, [notes], [frozenset({"bad_fungus"})])
    reference.begin_cycle(7)
    reference.scratch.update(notes)
    reference.avoid.update({"bad_fungus"})
    mine, theirs = vars(begun), vars(reference)
    assert mine.keys() == theirs.keys()
    for name in mine.keys() - {"rng", "agents"}:
        assert mine[name] == theirs[name] and type(mine[name]) is type(theirs[name]), name
    assert begun.scratch is not notes


def test_an_agent_raising_at_one_robot_leaves_the_robots_before_it_settled_first():
    """Robot 1's agent returns junk, robot 3's raises: robot by robot, robot 1's error
    comes first; in batch too, though robot 3 is asked before robot 1's answer is taken."""

    class Flaky(PROBES["reactive", Probe]):
        def propose(self, percept, state):
            robot = percept.extras["robot"]
            if robot == 1 and self.behaviour == "junk":
                return Proposal(reason="junk", action="N")
            if robot == 3:
                raise ValueError("robot three")
            return None

    def make(behaviour):
        reactive = [Flaky("flaky", behaviour=behaviour), *reactive_agents()]
        return Mind([Layer("reflexive", reflexive_agents()), Layer("reactive", reactive)])

    batch = random_batch(0, 5)
    for behaviour, robot, start in (("junk", 1, "proposed the action 'N'"), ("", 3, "propose")):
        alone = [make(behaviour) for _ in range(5)]
        with pytest.raises(AgentError) as first:
            for row in range(5):
                alone[row].decide(batch.percept(row))
        with pytest.raises(AgentError) as together:
            BatchMinds([make(behaviour) for _ in range(5)]).decide(batch)
        assert first.value.robot == together.value.robot == robot
        assert str(together.value) == str(first.value)
        assert f"robot {robot}: {start}" in str(together.value)


def test_agents_of_several_classes_or_with_a_propose_of_their_own_at_one_position():
    """Minds whose agent at one position differs in class, or has its own ``propose``,
    share a group and decide as one by one (each robot's own ``propose`` is called)."""

    class Quiet(PROBES["reactive", Probe]):
        def propose(self, percept, state):
            return None

    def make(robot):
        kind = (Quiet, PROBES["reactive", Probe])[robot % 2]
        agent = kind("user", behaviour=("act", "draw", "note")[robot % 3])
        if robot % 4 == 3:
            agent.propose = lambda percept, state: Proposal.act(Move.S, "own")
        reactive = [agent, *reactive_agents()]
        return Mind(
            [Layer("reflexive", reflexive_agents()), Layer("reactive", reactive)], seed=robot
        )

    minds = [make(robot) for robot in range(10)]
    assert len(BatchMinds(minds).groups) == 1
    check_batch_mind(make, batches(9))


def test_the_collector_is_held_off_only_while_a_decision_asks_robot_by_robot():
    import gc

    seen = []

    class Watching(PROBES["reactive", Probe]):
        def propose(self, percept, state):
            seen.append(gc.isenabled())
            if percept.extras["robot"] == 1 and percept.cycle == 1:
                raise RuntimeError("stop")
            return None

    def make(seed):
        reactive = [Watching("watching", behaviour="abstain"), *reactive_agents()]
        return Mind(
            [Layer("reflexive", reflexive_agents()), Layer("reactive", reactive)], seed=seed
        )

    plan = BatchMinds([make(i) for i in range(3)])
    assert gc.isenabled()
    plan.decide(random_batch(0, 3, cycle=0))
    assert gc.isenabled() and seen == [False] * 3
    with pytest.raises(AgentError, match="robot 1: propose"):
        plan.decide(random_batch(1, 3, cycle=1))
    assert gc.isenabled()
    gc.disable()
    try:
        plan.decide(random_batch(2, 3, cycle=2))
        assert not gc.isenabled()
    finally:
        gc.enable()


def test_a_state_begun_in_the_one_loop_is_the_state_begin_cycle_leaves():
    """The state a user's agent first in its layer is asked with, in batch, holds what
    deciding alone gives it: every field, of the same type, the avoid set and notes as
    the twins' agents write them, in the state's own containers, the same objects each
    cycle (cleared in place) both ways."""
    seen: dict[str, list] = {"alone": [], "batch": []}

    class Snapshot(PROBES["reactive", Probe]):
        def propose(self, percept, state):
            fields = {k: v for k, v in vars(state).items() if k not in ("rng", "agents")}
            ids = {k: id(fields[k]) for k in ("scratch", "avoid", "body", "requests")}
            self.where.append(({k: (type(v), copy.copy(v)) for k, v in fields.items()}, ids))
            return None

    def make(where, seed):
        agent = Snapshot("snapshot", behaviour="abstain")
        agent.where = seen[where]
        reactive = [agent, *reactive_agents()]
        return Mind(
            [Layer("reflexive", reflexive_agents()), Layer("reactive", reactive)], seed=seed
        )

    import copy

    together = BatchMinds([make("batch", i) for i in range(4)])
    alone = [make("alone", i) for i in range(4)]
    for batch in batches(5, robots=4, cycles=3):
        together.decide(batch)
        for robot, mind in enumerate(alone):
            mind.decide(batch.percept(robot))
    assert len(seen["batch"]) == len(seen["alone"]) == 12
    for (mine, _), (theirs, _) in zip(seen["batch"], seen["alone"], strict=True):
        assert mine.keys() == theirs.keys()
        for name in mine.keys() - {"last_percept", "last_trace"}:
            assert mine[name] == theirs[name], name
    for where in ("batch", "alone"):
        first, later = seen[where][0][1], seen[where][4][1]  # robot 0, cycles 0 and 1
        assert first == later, where  # the same containers, cleared in place


@pytest.mark.parametrize(
    "placements",
    [
        [("memory", "reactive", 0, False)],  # the last robot-by-robot step: told in its loop
        [("keep", "reactive", 0, False)],
        [("memory", "reactive", 0, False), ("memory", "reflexive", 0, False)],  # asked again
        [("body", "reactive", 0, False)],
    ],
)
def test_states_after_a_decision_equal_deciding_alone_in_shadow_mode(placements):
    """Shadow mode compares every robot's last_percept, cycle and memory after each
    decision, here where the one loop leaves robots as the cycle leaves them."""
    minds = [mixed_mind(seed, placements, None, None) for seed in range(12)]
    plan = BatchMinds(minds, shadow=True)
    for batch in batches(13, robots=12, cycles=5):
        plan.decide(batch)
    assert all(repr(mind.state.last_trace) == "NO_TRACE" for mind in minds)
    assert [mind.state.last_percept.cycle for mind in minds] == [4] * 12
