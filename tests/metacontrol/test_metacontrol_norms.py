"""The metacontrol layer: affect (hunger, illness, boredom) and the norms that pick the
controlling BDI agent or the learner, with thresholds a higher layer or a user may tune."""

from __future__ import annotations

import pytest

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import run_minds
from smca.core import AgentError, MindState
from smca.metacontrol import AffectNorms
from smca.metacontrol.affect import AFFECT_KEY, current_affect, update_affect
from smca.minds import build_mind
from smca.testing import percept_from_rows

OPEN = [".....", ".....", "..@..", ".....", "....."]
FUNGUS = [".....", ".F...", "..@..", "...o.", "....."]


def drawn(rows=OPEN, **kw):
    return percept_from_rows(rows, **kw)


def metacontrol_mind(seed: int = 0):
    return build_mind("metacontrol", seed=seed, record_trace=True)


def norm_entry(mind):
    """The metacontrol layer's entry of the last cycle (it is the top layer)."""
    first = mind.last_trace.entries[0]
    assert (first.level, first.agent) == ("metacontrol", "affect_norms")
    return first


# -- affect ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("energy", "cap", "hunger"), [(100, 100, 0.0), (70, 100, 0.3), (0, 100, 1.0), (50, 200, 0.75)]
)
def test_hunger_is_one_minus_energy_over_cap(energy, cap, hunger):
    affect = update_affect(drawn(energy=energy, energy_cap=cap), MindState(0))
    assert affect.hunger == pytest.approx(hunger)


def test_illness_is_one_while_diseased():
    state = MindState(0)
    assert update_affect(drawn(diseased=True), state).illness == 1.0
    assert update_affect(drawn(diseased=False), state).illness == 0.0


def test_boredom_counts_cycles_without_score_gain_and_resets_on_collection():
    state = MindState(0)
    scores = [0, 0, 0, 0, 1, 1, 1, 4, 4, 3]
    boredom = [update_affect(drawn(score=s, cycle=i), state).boredom for i, s in enumerate(scores)]
    assert boredom == [0, 1, 2, 3, 0, 1, 2, 0, 1, 2]
    assert current_affect(state) is state.memory[AFFECT_KEY]
    assert current_affect(state).boredom == 2


def test_affect_is_kept_every_cycle_even_when_a_higher_layer_dominates():
    # perceive runs for every perceiving agent, so boredom counts in any mind
    mind = build_mind("metacognition", seed=0)
    for cycle in range(5):
        mind.decide(drawn(FUNGUS, energy=80, cycle=cycle, position=(cycle, 0)))
    assert current_affect(mind.state).boredom == 4


# -- the norms switch the controller at their thresholds --------------------------------


@pytest.mark.parametrize(
    ("energy", "controller"), [(31.0, "q_learner"), (30.5, "q_learner"), (29.5, "bdi_eat")]
)
def test_hunger_norm_switches_to_bdi_eat_just_below_the_threshold(energy, controller):
    mind = metacontrol_mind()
    mind.decide(drawn(FUNGUS, energy=energy))
    entry = norm_entry(mind)
    assert entry.choice == f"select {controller}"
    # the selected controller is the next to act
    assert mind.last_trace.entries[1].agent == controller
    if controller == "bdi_eat":
        assert entry.reason == f"hungry (hunger {1 - energy / 100:.2f} > 0.70): eat"
    else:
        assert entry.reason.startswith("content (hunger")


@pytest.mark.parametrize("energy", [90.0, 20.0])
def test_illness_norm_selects_bdi_cure_before_hunger(energy):
    mind = metacontrol_mind()
    mind.decide(drawn(FUNGUS, energy=energy, diseased=True))
    entry = norm_entry(mind)
    assert entry.choice == "select bdi_cure"
    assert entry.reason.startswith("ill (")
    assert "illness 1" in entry.reason
    assert mind.last_trace.entries[1].agent == "bdi_cure"


def feed_bored(mind, cycles: int, energy: float = 80.0, score: float = 0.0):
    for cycle in range(cycles):
        mind.decide(drawn(FUNGUS, energy=energy, score=score, cycle=cycle, position=(0, cycle)))


def test_boredom_norm_selects_bdi_explore_past_its_threshold():
    mind = metacontrol_mind()
    feed_bored(mind, 61)  # boredom 0..60: not yet past 60
    assert norm_entry(mind).choice == "select q_learner"
    mind.decide(drawn(FUNGUS, energy=80, cycle=61, position=(0, 61)))  # boredom 61
    entry = norm_entry(mind)
    assert entry.choice == "select bdi_explore"
    assert entry.reason == "bored (61 cycles without collecting > 60): explore"
    assert mind.last_trace.entries[1].agent == "bdi_explore"
    # collecting something resets boredom, and the default controller is back
    mind.decide(drawn(FUNGUS, energy=80, score=1.0, cycle=62, position=(0, 62)))
    assert norm_entry(mind).choice == "select q_learner"


def test_hunger_outranks_boredom():
    mind = metacontrol_mind()
    mind.adjust("affect_norms.boredom_threshold", 2)
    feed_bored(mind, 5, energy=20.0)
    assert norm_entry(mind).choice == "select bdi_eat"


@pytest.mark.parametrize("threshold", [0.3, 0.5, 0.85])
def test_the_hunger_switch_moves_with_the_tuned_threshold(threshold):
    above = (1 - threshold) * 100 + 1.0  # not hungry enough
    below = (1 - threshold) * 100 - 1.0
    for energy, controller in ((above, "q_learner"), (below, "bdi_eat")):
        mind = metacontrol_mind()
        mind.adjust("affect_norms.hunger_threshold", threshold)
        assert mind.agent("affect_norms").hunger_threshold == threshold
        mind.decide(drawn(FUNGUS, energy=energy))
        assert norm_entry(mind).choice == f"select {controller}", (threshold, energy)
        if controller == "bdi_eat":
            assert f"> {threshold:.2f}" in norm_entry(mind).reason


def test_the_default_threshold_would_not_have_switched():
    mind = metacontrol_mind()
    mind.decide(drawn(FUNGUS, energy=45.0))
    assert norm_entry(mind).choice == "select q_learner"
    mind = metacontrol_mind()
    mind.adjust("affect_norms.hunger_threshold", 0.5)
    mind.decide(drawn(FUNGUS, energy=45.0))
    assert norm_entry(mind).choice == "select bdi_eat"


def test_the_boredom_switch_moves_with_the_tuned_threshold():
    mind = metacontrol_mind()
    mind.adjust("affect_norms.boredom_threshold", 5)
    feed_bored(mind, 6)  # boredom 5
    assert norm_entry(mind).choice == "select q_learner"
    feed_bored(mind, 1)  # boredom 6
    entry = norm_entry(mind)
    assert entry.choice == "select bdi_explore"
    assert "> 5" in entry.reason


def test_raising_the_illness_threshold_to_one_turns_the_illness_norm_off():
    mind = metacontrol_mind()
    mind.adjust("affect_norms.illness_threshold", 1.0)
    mind.decide(drawn(FUNGUS, energy=80.0, diseased=True))
    assert norm_entry(mind).choice == "select q_learner"


def test_without_a_default_controller_a_content_mind_hands_control_down():
    mind = metacontrol_mind()
    mind.adjust("affect_norms.default_controller", None)
    mind.decide(drawn(FUNGUS, energy=80.0))
    assert "metacontrol" not in [e.level for e in mind.last_trace.entries]
    mind.decide(drawn(FUNGUS, energy=10.0, cycle=1))
    assert norm_entry(mind).choice == "select bdi_eat"


def test_unknown_parameters_and_bad_thresholds_are_refused():
    mind = metacontrol_mind()
    with pytest.raises(AgentError, match="not tunable"):
        mind.adjust("affect_norms.cure_controller", "bdi_eat")
    with pytest.raises(ValueError, match="hunger_threshold"):
        AffectNorms(hunger_threshold=1.5)
    with pytest.raises(ValueError, match="boredom_threshold"):
        AffectNorms(boredom_threshold=0)


def test_trace_text_names_the_norm_and_its_reason():
    mind = metacontrol_mind()
    mind.decide(drawn(FUNGUS, energy=20.0))
    text = str(mind.last_trace)
    assert "metacontrol:affect_norms -> select bdi_eat (hungry (hunger 0.80 > 0.70): eat)" in text
    mind.decide(drawn(FUNGUS, energy=80.0, diseased=True, cycle=1))
    assert "metacontrol:affect_norms -> select bdi_cure (ill (" in str(mind.last_trace)


# -- in the classic world ---------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_in_the_world_every_cycle_follows_the_norms(seed):
    """Each cycle of a real run, the norm's choice matches the percept it was made on."""
    mind = metacontrol_mind(seed)
    seen = []
    decide = mind.decide

    def recording(percept):
        seen.append(percept)
        return decide(percept)

    mind.decide = recording
    world = FungusWorld(WorldConfig(), seed=seed)
    world.reset()
    run_minds(world, [mind], cycles=150, batch=False)
    assert len(seen) == len(mind.trace) > 20
    boredom, last_score, chosen = 0, None, set()
    for percept, trace in zip(seen, mind.trace, strict=True):
        if last_score is not None:
            boredom = 0 if percept.score > last_score else boredom + 1
        last_score = percept.score
        if percept.diseased:
            expected = "bdi_cure"
        elif 1 - percept.energy / percept.energy_cap > 0.7:
            expected = "bdi_eat"
        elif boredom > 60:
            expected = "bdi_explore"
        else:
            expected = "q_learner"
        first = trace.entries[0]
        assert (first.agent, first.choice) == ("affect_norms", f"select {expected}"), trace
        assert trace.entries[1].agent == expected
        chosen.add(expected)
    assert {"q_learner", "bdi_eat"} <= chosen  # it did get hungry
