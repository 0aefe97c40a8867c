"""The Mind: construction rules and the top-down flow of the Additive Dominating Structure."""

from __future__ import annotations

import numpy as np
import pytest

from smca.core import (
    DEFAULT_DECISION_COSTS,
    Action,
    Agent,
    AgentError,
    Guard,
    Layer,
    Mind,
    MindError,
    MindState,
    Move,
    Proposal,
    only_when_selected,
)
from smca.minds import build_mind
from smca.reactive import reactive_agents
from smca.reflexive import CollisionGuard, Wander, reflexive_agents
from smca.testing import percept_from_rows

OPEN = [".....", ".....", "..@..", ".....", "....."]
ORE_N_GOLD_S = [".....", "..o..", "..@..", "..g..", "....."]
FUNGUS_N_ORE_S = [".....", "..F..", "..@..", "..o..", "....."]
BOXED_N = [".....", ".###.", ".#@#.", ".###.", "....."]


class Scripted(Agent):
    """A deliberative stand-in whose proposal comes from a function or a constant."""

    level = "deliberative"

    def __init__(self, name="top", script=None, **kw):
        super().__init__(name, **kw)
        self.script = script
        self.seen = []

    def propose(self, percept, state):
        self.seen.append((state.delegated, state.selected_by))
        return self.script(percept, state) if callable(self.script) else self.script


class Probe(Agent):
    """A reactive agent that records how it was asked and then steps east."""

    level = "reactive"

    def __init__(self, name="probe", answer=None, **kw):
        super().__init__(name, **kw)
        self.seen = []
        self.answer = answer

    def propose(self, percept, state):
        self.seen.append((state.delegated, state.selected_by))
        if callable(self.answer):
            return self.answer()
        return self.answer


def mind_with_top(top, reactive=None, **kw):
    layers = [
        Layer("reflexive", reflexive_agents()),
        Layer("reactive", reactive if reactive is not None else reactive_agents()),
        Layer("deliberative", [top]),
    ]
    return Mind(layers, seed=0, **kw)


def reactive_names():
    return [a.name for a in reactive_agents()]


# -- construction ------------------------------------------------------------------------


def test_a_mind_needs_layers():
    with pytest.raises(MindError, match="at least the reflexive layer"):
        Mind([])


def test_the_bottom_layer_must_be_reflexive():
    with pytest.raises(MindError, match="bottom layer"):
        Mind([Layer("reactive", reactive_agents())])


def test_layers_must_be_bottom_up_without_repeats():
    reflexive = Layer("reflexive", reflexive_agents())
    reactive = Layer("reactive", reactive_agents())
    deliberative = Layer("deliberative", [Scripted()])
    with pytest.raises(MindError, match="bottom up"):
        Mind([reflexive, deliberative, reactive])
    with pytest.raises(MindError, match="bottom up"):
        Mind([reactive, reflexive])
    with pytest.raises(MindError, match="bottom up"):
        Mind([reflexive, Layer("reflexive", [Wander("w2")])])


def test_the_reflexive_layer_needs_exactly_one_guard():
    with pytest.raises(MindError, match="exactly one Guard.*found 0"):
        Mind([Layer("reflexive", [Wander()])])
    with pytest.raises(MindError, match="exactly one Guard.*found 2"):
        Mind([Layer("reflexive", [Wander(), CollisionGuard(), CollisionGuard("guard2")])])


def test_a_guard_cannot_sit_in_a_higher_layer():
    with pytest.raises(MindError):
        Layer("reactive", [CollisionGuard()])


def test_unknown_decision_cost_levels_are_refused():
    with pytest.raises(MindError, match="telepathy"):
        build_mind("reflexive", decision_costs={"telepathy": 1.0})


def test_introspection():
    mind = mind_with_top(Scripted())
    assert mind.name == "deliberative"
    assert mind.level == "deliberative"
    assert mind.levels == ["reflexive", "reactive", "deliberative"]
    assert isinstance(mind.guard, CollisionGuard)
    assert mind.agent("seek_ore").name == "seek_ore"
    assert len(mind.agents()) == len(reflexive_agents()) + len(reactive_agents()) + 1
    assert mind.layer("reactive").level == "reactive"
    with pytest.raises(KeyError, match="ghost"):
        mind.agent("ghost")
    with pytest.raises(KeyError):
        mind.layer("metacognition")
    assert build_mind("reactive").name == "reactive"


# -- delegation --------------------------------------------------------------------------


def test_without_a_higher_choice_the_reactive_layer_follows_its_own_priorities():
    mind = mind_with_top(Scripted(script=None))
    action = mind.decide(percept_from_rows(ORE_N_GOLD_S, energy=90))
    assert action.move is Move.S  # golden ore outranks ore
    assert mind.last_trace.dominant.agent == "seek_golden_ore"
    assert "top" not in mind.last_trace.agents()


def test_a_delegating_top_agent_makes_the_named_agent_act():
    top = Scripted(script=Proposal.select("seek_ore", "ore first"))
    mind = mind_with_top(top)
    action = mind.decide(percept_from_rows(ORE_N_GOLD_S, energy=90))
    assert action.move is Move.N
    trace = mind.last_trace
    assert trace.agents() == ["top", "seek_ore", "collision_guard"]
    assert trace.entries[0].level == "deliberative"
    assert trace.entries[0].choice == "select seek_ore"
    assert trace.entries[0].reason == "ore first"
    assert trace.entries[1].level == "reactive"
    assert trace.entries[1].choice == "move N"
    assert trace.dominant is trace.entries[0]
    assert trace.by_level()["reactive"].agent == "seek_ore"


def test_the_delegated_agent_knows_who_chose_it():
    probe = Probe(answer=lambda: Proposal.act(Move.E, "east"))
    top = Scripted(script=Proposal.select("probe", "probe it"))
    mind = mind_with_top(top, reactive=[probe])
    assert mind.decide(percept_from_rows(OPEN)).move is Move.E
    assert top.seen == [(False, None)]
    assert probe.seen == [(True, "top")]


def test_a_delegated_agent_acts_even_when_its_own_drive_is_off():
    fungus = [".....", "..F..", "..@..", ".....", "....."]
    top = Scripted(script=Proposal.select("seek_standard_fungus", "eat now"))
    mind = mind_with_top(top)
    assert mind.decide(percept_from_rows(fungus, energy=95)).move is Move.N
    assert mind.last_trace.entries[1].agent == "seek_standard_fungus"


def test_an_abstaining_selected_agent_leaves_the_choice_to_its_layer():
    top = Scripted(script=Proposal.select("seek_crystal", "want crystal"))
    mind = mind_with_top(top)
    action = mind.decide(percept_from_rows(ORE_N_GOLD_S, energy=90))
    trace = mind.last_trace
    assert trace.entries[0].agent == "top"
    assert trace.entries[1].agent == "seek_crystal"
    assert trace.entries[1].choice == "abstain"
    assert trace.entries[2].level == "reactive"
    assert trace.entries[2].agent == "seek_golden_ore"
    assert trace.entries[-1].agent == "collision_guard"
    assert trace.dominant is trace.entries[0]
    assert action.move is Move.S


def test_when_the_whole_layer_abstains_control_goes_down():
    top = Scripted(script=Proposal.select("seek_crystal", "want crystal"))
    mind = mind_with_top(top)
    action = mind.decide(percept_from_rows(OPEN, energy=90))
    trace = mind.last_trace
    assert trace.entries[1].agent == "seek_crystal"
    assert trace.entries[1].choice == "abstain"
    assert trace.entries[2].level == "reflexive"
    assert trace.entries[2].agent == "wander"
    assert action.move is not Move.STAY


def test_a_top_agent_may_delegate_past_a_layer():
    top = Scripted(
        script=Proposal.select("move_backward", "back off"),
        dominates=[*reactive_names(), "move_backward"],
    )
    mind = mind_with_top(top)
    action = mind.decide(percept_from_rows(ORE_N_GOLD_S, heading=Move.N, energy=90))
    assert action.move is Move.S
    assert mind.last_trace.agents() == ["top", "move_backward", "collision_guard"]


def test_delegating_to_an_agent_it_may_not_dominate_is_an_agent_error():
    mind = mind_with_top(Scripted(script=Proposal.select("wander", "skip a layer")))
    with pytest.raises(AgentError, match="may not dominate") as info:
        mind.decide(percept_from_rows(OPEN, cycle=4))
    assert info.value.agent == "top"
    assert info.value.cycle == 4


def test_delegating_to_a_missing_agent_is_an_agent_error():
    mind = mind_with_top(Scripted(script=Proposal.select("ghost", "who?")))
    with pytest.raises(AgentError, match="'ghost'"):
        mind.decide(percept_from_rows(OPEN))


# -- adjustments -------------------------------------------------------------------------


def test_an_adjust_only_proposal_tunes_and_control_continues_down():
    tune = Proposal.tune("eat earlier", {"seek_standard_fungus.hungry_below": 95.0})
    plain = mind_with_top(Scripted(script=None))
    assert plain.decide(percept_from_rows(FUNGUS_N_ORE_S, energy=90)).move is Move.S

    mind = mind_with_top(Scripted(script=tune))
    action = mind.decide(percept_from_rows(FUNGUS_N_ORE_S, energy=90))
    assert mind.agent("seek_standard_fungus").hungry_below == 95.0
    assert action.move is Move.N
    trace = mind.last_trace
    assert trace.entries[0].agent == "top"
    assert trace.entries[0].choice.startswith("adjust seek_standard_fungus.hungry_below=95")
    assert trace.entries[1].level == "reactive"
    assert trace.entries[1].agent == "seek_standard_fungus"


def test_a_selection_may_carry_adjustments():
    top = Scripted(script=Proposal.select("seek_ore", "ore", **{"wander.turn_probability": 0.0}))
    mind = mind_with_top(top)
    assert mind.agent("wander").turn_probability == 0.1
    mind.decide(percept_from_rows(ORE_N_GOLD_S))
    assert mind.agent("wander").turn_probability == 0.0


def test_the_user_can_adjust_a_tunable_parameter():
    mind = build_mind("reactive")
    mind.adjust("seek_ore.avoid", ())
    assert mind.agent("seek_ore").avoid == ()


@pytest.mark.parametrize(
    ("key", "fragment"),
    [
        ("wander.speed", "'speed' is not tunable on 'wander'"),
        ("seek_ore.kinds", "'kinds' is not tunable on 'seek_ore'"),
        ("ghost.threshold", "no agent 'ghost'"),
        ("body.speed", "unknown body request 'speed'"),
    ],
)
def test_adjusting_an_unknown_or_untunable_parameter_is_an_agent_error(key, fragment):
    mind = mind_with_top(Scripted(script=Proposal.tune("meddle", {key: 1})))
    with pytest.raises(AgentError) as info:
        mind.decide(percept_from_rows(OPEN, cycle=7))
    assert info.value.agent == "top"
    assert info.value.cycle == 7
    message = str(info.value)
    assert "'top'" in message and "cycle 7" in message and fragment in message


def test_a_perception_radius_request_reaches_the_action_for_one_cycle():
    calls = iter([Proposal.tune("look further", {"body.perception_radius": 4}), None])
    mind = mind_with_top(Scripted(script=lambda p, s: next(calls)))
    action = mind.decide(percept_from_rows(OPEN, cycle=0))
    assert action.perception_radius == 4
    assert mind.last_trace.action == action
    assert mind.decide(percept_from_rows(OPEN, cycle=1)).perception_radius is None


def test_a_power_level_request_passes_through_the_guard():
    proposal = Proposal(reason="shout", action=Action(move=Move.N, power_level=2))
    mind = mind_with_top(Scripted(script=proposal))
    action = mind.decide(percept_from_rows(BOXED_N))
    assert action.power_level == 2
    assert action.move is Move.STAY  # boxed in: the guard still has the last word


# -- misbehaving agents ------------------------------------------------------------------


def _reactive_mind(agent):
    return Mind([Layer("reflexive", reflexive_agents()), Layer("reactive", [agent])], seed=0)


def test_an_agent_that_raises_is_an_agent_error_naming_it_and_the_cycle():
    def boom():
        raise ValueError("kaput")

    mind = _reactive_mind(Probe("boom", answer=boom))
    with pytest.raises(AgentError) as info:
        mind.decide(percept_from_rows(OPEN, cycle=3))
    assert info.value.agent == "boom"
    assert info.value.cycle == 3
    assert "ValueError" in str(info.value) and "kaput" in str(info.value)
    assert isinstance(info.value.__cause__, ValueError)


def test_an_agent_returning_a_wrong_type_is_an_agent_error():
    mind = _reactive_mind(Probe("sloppy", answer="N"))
    with pytest.raises(AgentError, match="'sloppy' at cycle 5: returned str"):
        mind.decide(percept_from_rows(OPEN, cycle=5))


def test_a_proposal_with_a_non_action_is_an_agent_error():
    mind = _reactive_mind(Probe("raw", answer=Proposal(reason="raw", action="north")))
    with pytest.raises(AgentError, match="'raw' at cycle 2: proposed the action 'north'"):
        mind.decide(percept_from_rows(OPEN, cycle=2))


@pytest.mark.parametrize("action", [Move.N, 1, np.int64(1)])
def test_a_bare_move_or_move_code_as_the_action_is_taken_as_that_move(action):
    mind = _reactive_mind(Probe("raw", answer=Proposal(reason="raw", action=action)))
    assert mind.decide(percept_from_rows(OPEN, cycle=2)).move is Move.N
    assert "raw -> move N" in str(mind.last_trace)


class BrokenGuard(Guard):
    """A guard that misbehaves in a chosen way."""

    def __init__(self, result, **kw):
        super().__init__(**kw)
        self.result = result

    def legalise(self, percept, state, move):
        if isinstance(self.result, Exception):
            raise self.result
        return self.result


@pytest.mark.parametrize(
    ("result", "fragment"),
    [(RuntimeError("no legs"), "raised RuntimeError: no legs"), (("N", "why"), "not return")],
)
def test_a_misbehaving_guard_is_an_agent_error(result, fragment):
    mind = Mind([Layer("reflexive", [Wander(), BrokenGuard(result)])])
    with pytest.raises(AgentError, match=fragment) as info:
        mind.decide(percept_from_rows(OPEN, cycle=9))
    assert info.value.agent == "broken_guard"
    assert info.value.cycle == 9


# -- decision cost -----------------------------------------------------------------------

COSTS = {"reflexive": 1.0, "reactive": 2.0, "deliberative": 4.0}


def test_decision_cost_sums_every_layer_consulted_down_to_reflexive():
    mind = mind_with_top(Scripted(script=None), decision_costs=COSTS)
    action = mind.decide(percept_from_rows(OPEN))
    assert mind.last_trace.dominant.agent == "wander"
    assert action.decision_cost == pytest.approx(7.0)
    assert mind.last_trace.decision_cost == pytest.approx(7.0)


def test_decision_cost_stops_at_the_layer_that_acts():
    mind = mind_with_top(Scripted(script=Proposal.select("seek_ore", "ore")), decision_costs=COSTS)
    assert mind.decide(percept_from_rows(ORE_N_GOLD_S)).decision_cost == pytest.approx(6.0)


@pytest.mark.parametrize(("charge_bypassed", "expected"), [(True, 7.0), (False, 5.0)])
def test_a_layer_delegated_past_pays_only_under_the_bypass_rule(charge_bypassed, expected):
    top = Scripted(
        script=Proposal.select("move_forward", "ahead"),
        dominates=[*reactive_names(), "move_forward"],
    )
    mind = mind_with_top(top, decision_costs=COSTS)
    assert mind.charge_bypassed_layers is True  # the default
    mind.charge_bypassed_layers = charge_bypassed
    # deliberative 4 (it selected) + reflexive 1 (it acted); reactive's 2 only if bypassed
    assert mind.decide(percept_from_rows(OPEN)).decision_cost == pytest.approx(expected)


def test_the_charging_rule_is_a_mind_setting():
    with pytest.raises(MindError, match="charge_bypassed_layers"):
        Mind(list(build_mind("reactive").layers), charge_bypassed_layers="yes")
    assert build_mind("learning", charge_bypassed_layers=False).charge_bypassed_layers is False


def test_default_decision_costs():
    assert build_mind("reactive").decide(percept_from_rows(OPEN)).decision_cost == 0.0
    mind = mind_with_top(Scripted(script=None))
    expected = DEFAULT_DECISION_COSTS["deliberative"] + DEFAULT_DECISION_COSTS["reactive"]
    expected += DEFAULT_DECISION_COSTS["reflexive"]
    assert mind.decide(percept_from_rows(OPEN)).decision_cost == pytest.approx(expected)


# -- traces ------------------------------------------------------------------------------


def _run(mind, cycles, rows=OPEN):
    return [mind.decide(percept_from_rows(rows, cycle=c)) for c in range(cycles)]


def test_trace_is_not_kept_unless_asked_but_last_trace_is():
    mind = build_mind("reactive", seed=0)
    _run(mind, 5)
    assert mind.trace == []
    assert mind.last_trace is not None and mind.last_trace.cycle == 4


def test_trace_keeps_every_cycle_when_asked():
    mind = build_mind("reactive", seed=0, record_trace=True)
    actions = _run(mind, 5)
    assert [t.cycle for t in mind.trace] == [0, 1, 2, 3, 4]
    assert [t.action for t in mind.trace] == actions
    assert mind.trace[-1] is mind.last_trace
    assert actions[-1].move.name in str(mind.last_trace)


def test_trace_limit_keeps_the_newest_cycles():
    layers = [Layer("reflexive", reflexive_agents()), Layer("reactive", reactive_agents())]
    mind = Mind(layers, seed=0, record_trace=True, trace_limit=3)
    _run(mind, 5)
    assert [t.cycle for t in mind.trace] == [2, 3, 4]


def test_every_trace_ends_with_the_guard():
    mind = build_mind("reactive", seed=0)
    for rows in (OPEN, ORE_N_GOLD_S, BOXED_N):
        action = mind.decide(percept_from_rows(rows))
        last = mind.last_trace.entries[-1]
        assert (last.level, last.agent) == ("reflexive", "collision_guard")
        assert last.choice == f"move {action.move.name}"


# -- reset and determinism ---------------------------------------------------------------


def _random_percepts(n, seed=123, size=7):
    rng = np.random.default_rng(seed)
    chars = np.array(list(".......#FfbogcmR"))
    percepts = []
    for cycle in range(n):
        grid = rng.choice(chars, size=(size, size))
        grid[size // 2, size // 2] = "@"
        rows = ["".join(row) for row in grid]
        heading = Move(int(rng.integers(1, 9)))
        energy = float(rng.uniform(0, 100))
        percepts.append(
            percept_from_rows(
                rows, cycle=cycle, heading=heading, energy=energy, diseased=bool(cycle % 3 == 0)
            )
        )
    return percepts


def _decisions(mind, percepts):
    out = []
    for percept in percepts:
        action = mind.decide(percept)
        out.append((action, str(mind.last_trace)))
    return out


@pytest.mark.parametrize("name", ["reflexive", "reactive"])
def test_reset_replays_identical_decisions_with_the_same_seed(name):
    percepts = _random_percepts(80)
    mind = build_mind(name, seed=11, record_trace=True)
    first = _decisions(mind, percepts)
    mind.reset()
    assert mind.trace == [] and mind.last_trace is None
    assert _decisions(mind, percepts) == first
    assert _decisions(build_mind(name, seed=11), percepts) == first


def test_different_seeds_give_different_wandering():
    percepts = [percept_from_rows(OPEN, cycle=c) for c in range(200)]
    one, two = build_mind("reflexive", seed=1), build_mind("reflexive", seed=2)
    a = [one.decide(p).move for p in percepts]
    b = [two.decide(p).move for p in percepts]
    assert len(set(a)) > 1  # it does turn now and then
    assert a != b


def test_reset_with_a_new_seed_matches_a_fresh_mind_with_that_seed():
    percepts = _random_percepts(60, seed=5)
    mind = build_mind("reflexive", seed=1)
    _decisions(mind, percepts)
    mind.reset(seed=9)
    assert mind.seed == 9
    assert _decisions(mind, percepts) == _decisions(build_mind("reflexive", seed=9), percepts)


class Lifecycle(Agent):
    """Counts resets and episode ends."""

    level = "reactive"

    def __init__(self):
        super().__init__()
        self.resets = 0
        self.ends = []

    def propose(self, percept, state):
        return None

    def reset(self):
        self.resets += 1

    def on_end(self, state, died):
        self.ends.append(died)


def test_reset_and_end_reach_every_agent():
    agent = Lifecycle()
    mind = _reactive_mind(agent)
    mind.reset()
    mind.end(died=True)
    mind.end(died=False)
    assert agent.resets == 1
    assert agent.ends == [True, False]


def test_scratch_and_avoid_do_not_leak_between_cycles():
    mind = build_mind("reflexive", seed=0)
    mind.adjust("wander.turn_probability", 0.0)
    mind.decide(percept_from_rows(OPEN))
    mind.state.scratch["stale"] = True
    mind.state.avoid.add("ore")
    # the ore north would be stepped around if the avoid set leaked into the next cycle
    action = mind.decide(percept_from_rows(ORE_N_GOLD_S, cycle=1, heading=Move.N))
    assert "stale" not in mind.state.scratch
    assert "ore" not in mind.state.avoid
    assert action.move is Move.N


def test_a_power_level_request_reaches_the_action():
    class Transmitter(Agent):
        level = "deliberative"

        def propose(self, percept, state):
            return Proposal.tune("loud", {"body.power_level": 7})

    mind = mind_with_top(Transmitter("tx"))
    assert mind.decide(percept_from_rows(OPEN)).power_level == 7
    assert mind.decide(percept_from_rows(OPEN, cycle=1)).power_level == 7


def test_an_abstaining_agent_can_still_ask_the_body_and_is_traced():
    class Transmitter(Agent):
        level = "deliberative"

        def propose(self, percept, state):
            if percept.cycle == 0:
                state.request(self, "power_level", 3, "quiet channel")
            return None  # the layers below choose the move

    mind = mind_with_top(Transmitter("tx"))
    mind.record_trace = True
    action = mind.decide(percept_from_rows(OPEN))
    assert action.power_level == 3 and action.move is not Move.STAY
    entry = next(e for e in mind.last_trace.entries if e.agent == "tx")
    assert (entry.level, entry.choice, entry.reason) == (
        "deliberative",
        "body power_level=3",
        "quiet channel",
    )
    # a request lasts one cycle
    assert mind.decide(percept_from_rows(OPEN, cycle=1)).power_level is None


def test_an_unknown_body_request_names_the_agent():
    class Asker(Agent):
        level = "deliberative"

        def propose(self, percept, state):
            state.request(self, "speed", 2)

    mind = mind_with_top(Asker("asker"))
    with pytest.raises(
        AgentError, match="agent 'asker' at cycle 0: .*unknown body request 'speed'"
    ):
        mind.decide(percept_from_rows(OPEN))


# -- agents that act only when selected ----------------------------------------------------


class OnCall(Probe):
    """A probe that, like the relative movers, acts only when a higher layer selects it."""

    @only_when_selected
    def propose(self, percept, state):
        return super().propose(percept, state)


class Eager(OnCall):
    """Overrides the marked method without marking it: asked as usual."""

    def propose(self, percept, state):
        return Probe.propose(self, percept, state)


def test_an_agent_marked_only_when_selected_is_asked_only_when_selected():
    on_call = OnCall("on_call", answer=Proposal.act(Move.E, "asked"))
    idle = mind_with_top(Scripted(script=None), reactive=[on_call])
    for _ in range(3):
        idle.decide(percept_from_rows(OPEN))
    assert on_call.seen == []  # never asked on its own initiative
    assert idle.last_trace.entries[0].agent == "wander"

    on_call = OnCall("on_call", answer=Proposal.act(Move.E, "asked"))
    top = Scripted(script=Proposal.select("on_call", "needs it"))
    chooser = mind_with_top(top, reactive=[on_call])
    assert chooser.decide(percept_from_rows(OPEN)).move == Move.E
    assert on_call.seen == [(True, "top")]


def test_overriding_a_marked_propose_without_the_mark_is_asked_again():
    eager = Eager("eager", answer=Proposal.act(Move.W, "volunteered"))
    mind = mind_with_top(Scripted(script=None), reactive=[eager])
    assert mind.decide(percept_from_rows(OPEN)).move == Move.W
    assert eager.seen == [(False, None)]


def test_a_layer_of_agents_on_call_still_costs_its_decision():
    mind = mind_with_top(Scripted(script=None), reactive=[OnCall("on_call")])
    cost = mind.decide(percept_from_rows(OPEN)).decision_cost
    assert cost == pytest.approx(sum(DEFAULT_DECISION_COSTS[level] for level in mind.levels))


def test_an_agent_error_names_the_robot_the_percept_is_of():
    from dataclasses import replace

    class Ending(Probe):
        def on_end(self, state, died):
            raise RuntimeError("no goodbye")

    percept = percept_from_rows(OPEN, cycle=4)
    percept = replace(percept, extras={"robot": 7})
    mind = _reactive_mind(Probe("sloppy", answer="N"))
    with pytest.raises(AgentError, match="'sloppy' at cycle 4, robot 7: returned str") as info:
        mind.decide(percept)
    assert info.value.robot == 7
    ending = _reactive_mind(Ending("ending", answer=None))
    ending.decide(percept)
    with pytest.raises(AgentError, match="'ending' at cycle 4, robot 7: on_end\\(\\) raised"):
        ending.end(died=True)


def test_begin_cycle_clears_the_per_cycle_containers_in_place():
    """The state's per-cycle containers are its own all episode: a kept one is the
    state's current one, emptied when a cycle begins; memory stays."""
    state = MindState(0)
    kept = (state.scratch, state.avoid, state.body, state.requests)
    state.scratch["path"], state.body["perception_radius"] = 1, 2
    state.avoid.add("ore")
    state.requests.append(("reactive", "a", "perception_radius", 2, ""))
    state.memory["beliefs"] = 3
    state.delegated, state.selected_by, state.intent = True, "x", Move.N
    state.begin_cycle(4)
    assert (state.scratch, state.avoid, state.body, state.requests) == ({}, set(), {}, [])
    assert all(
        a is b
        for a, b in zip(kept, (state.scratch, state.avoid, state.body, state.requests), strict=True)
    )
    assert (state.cycle, state.delegated, state.selected_by, state.intent) == (4, False, None, None)
    assert state.memory == {"beliefs": 3}
