"""The classic world's learning layer: a Q-learner that picks which BDI agent controls.

What is checked, on drawn percepts and in the real classic world with fixed seeds:
the observation (energy band, diseased, best visible class); the learner's action as a
``select`` of the named lower agent, or abstaining for ``"defer"``; a choice held for
``hold`` cycles; the reward (score gained + energy_weight * energy change - bad fungus
penalty) and the final reward with the death penalty; the learner picked by config;
epsilon and learning rate tuned through ``mind.adjust``; and real learning in the world.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import run_minds
from smca.core import Agent, AgentError, Layer, Mind, MindState, Proposal
from smca.deliberative.situation import STANDARD_BDI_AGENTS
from smca.learning import Learner, MADQRLLearner, TabularQLearner
from smca.learning.controller import (
    BDI_OPTIONS,
    DEFER,
    ControllerLearner,
    default_controller_learner,
)
from smca.mindconfig import mind_spec_from_mapping
from smca.minds import build_mind, standard_layer
from smca.testing import percept_from_rows

OPEN = [".....", ".....", "..@..", ".....", "....."]
FUNGUS = [".....", ".F...", "..@..", ".....", "....."]
BAND = {"low": 0, "mid": 1, "high": 2}
CLASS = {"none": 0, "fungus": 1, "ore": 2, "crystal": 3, "golden_ore": 4, "medicine": 5}


def drawn(rows=OPEN, **kw):
    return percept_from_rows(rows, **kw)


@dataclass
class Transition:
    observation: list[float]
    action: int
    reward: float
    next_observation: list[float]
    done: bool


class RecordingLearner:
    """A :class:`Learner` that plays back scripted actions and records what it is shown."""

    def __init__(self, n_actions: int, actions=(0,)) -> None:
        self.n_actions = n_actions
        self.steps = 0
        self.learning_rate = 0.1
        self.epsilon: float | None = None
        self.script = list(actions)
        self.acted_on: list[list[float]] = []
        self.seen: list[Transition] = []

    def act(self, observation):
        self.acted_on.append(np.asarray(observation).tolist())
        action = self.script[min(self.steps, len(self.script) - 1)]
        self.steps += 1
        return action

    def greedy(self, observation):
        return self.script[0]

    def observe(self, observation, action, reward, next_observation, done=False):
        self.seen.append(
            Transition(
                np.asarray(observation).tolist(),
                int(action),
                float(reward),
                np.asarray(next_observation).tolist(),
                bool(done),
            )
        )
        return None

    def begin_episode(self):
        pass

    def q_values(self, observation):
        return np.zeros(self.n_actions)

    def memory_bytes(self):
        return 0

    def memory_breakdown(self):
        return {}

    def save(self, path):
        raise NotImplementedError

    @classmethod
    def load(cls, path):
        raise NotImplementedError


def recording(*actions, **kw) -> ControllerLearner:
    learner = RecordingLearner(len(BDI_OPTIONS), actions)
    assert isinstance(learner, Learner)
    return ControllerLearner(learner=learner, **kw)


def prefers(option: str, **kw) -> ControllerLearner:
    """A real tabular controller whose priors make ``option`` the greedy choice, epsilon 0."""
    config = default_controller_learner(len(BDI_OPTIONS), seed=0)
    config["initial_q"] = [1.0 if o == option else 0.0 for o in BDI_OPTIONS]
    config["epsilon"] = {"start": 0.0, "end": 0.0, "decay_steps": 0}
    return ControllerLearner(learner=config, **kw)


def learning_mind(agent: ControllerLearner, seed: int = 0) -> Mind:
    layers = [standard_layer(level) for level in ("reflexive", "reactive", "deliberative")]
    return Mind([*layers, Layer("learning", [agent])], seed=seed, record_trace=True)


# -- the observation -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("rows", "energy", "diseased", "band", "best"),
    [
        (OPEN, 10.0, False, "low", "none"),
        (FUNGUS, 29.9, False, "low", "fungus"),
        (FUNGUS, 30.0, True, "mid", "fungus"),
        ([".....", ".f...", "..@.o", ".....", "....."], 59.9, False, "mid", "ore"),
        ([".....", ".o...", "..@..", "...c.", "....."], 60.0, False, "high", "crystal"),
        ([".....", ".c..g", "..@..", ".F...", "....."], 95.0, True, "high", "golden_ore"),
        (["m....", ".g...", "..@..", ".o...", "....."], 45.0, True, "mid", "medicine"),
        ([".....", ".b...", "..@.b", ".....", "....."], 45.0, False, "mid", "none"),
    ],
)
def test_observation_is_energy_band_health_and_best_visible_class(
    rows, energy, diseased, band, best
):
    agent = ControllerLearner()
    observation = agent.observation(drawn(rows, energy=energy, diseased=diseased), MindState(0))
    assert observation.tolist() == [BAND[band], float(diseased), CLASS[best]]


@pytest.mark.parametrize(
    ("rows", "energy", "diseased", "agent"),
    [
        (FUNGUS, 20.0, False, "bdi_eat"),
        ([".....", ".....", "..@.c", ".....", "....."], 80.0, False, "bdi_collect_crystal"),
        ([".....", ".g...", "..@.o", ".....", "....."], 80.0, False, "bdi_collect_golden_ore"),
        (["m....", ".....", "..@..", ".....", "....."], 80.0, True, "bdi_cure"),
        (OPEN, 80.0, False, "bdi_explore"),
    ],
)
def test_the_desire_view_is_the_bdi_layers_own_choice(rows, energy, diseased, agent):
    controller = ControllerLearner(view="desire")
    mind = learning_mind(controller)
    percept = drawn(rows, energy=energy, diseased=diseased)
    mind.state.begin_cycle(percept.cycle)
    observation = controller.observation(percept, mind.state)
    assert observation.tolist()[2] == STANDARD_BDI_AGENTS.index(agent)
    sight = ControllerLearner(view="sight").observation(percept, mind.state)
    assert sight.tolist()[:2] == observation.tolist()[:2]


def test_an_unknown_view_is_refused():
    with pytest.raises(ValueError, match="view must be one of"):
        ControllerLearner(view="smell")


def test_band_edges_follow_the_agents_own_thresholds():
    agent = ControllerLearner(e_low=10.0, e_high=20.0)
    bands = [agent.observation(drawn(energy=e), MindState(0))[0] for e in (9.0, 10.0, 19.0, 20.0)]
    assert bands == [0, 1, 1, 2]


# -- what a learner action means -------------------------------------------------------


@pytest.mark.parametrize("option", [o for o in BDI_OPTIONS if o != DEFER])
def test_learner_action_selects_the_named_lower_agent(option):
    agent = prefers(option)
    proposal = agent.propose(drawn(FUNGUS, energy=40.0), MindState(0))
    assert proposal is not None
    assert proposal.delegate == option
    assert proposal.action is None
    assert f"learned choice {option}" in proposal.reason
    assert agent.learner.steps == 1


def test_defer_abstains_so_the_layer_below_decides():
    agent = prefers(DEFER)
    assert agent.propose(drawn(FUNGUS, energy=40.0), MindState(0)) is None
    mind = learning_mind(prefers(DEFER))
    mind.decide(drawn(FUNGUS, energy=40.0))
    levels = [entry.level for entry in mind.last_trace.entries]
    assert "learning" not in levels
    # the deliberative layer chose on its own: bdi_eat, as the BDI thresholds say
    assert mind.last_trace.entries[0].level == "deliberative"
    assert mind.last_trace.entries[0].agent == "bdi_eat"


def test_a_selected_agent_runs_next_in_the_mind():
    mind = learning_mind(prefers("bdi_explore"))
    mind.decide(drawn(FUNGUS, energy=80.0))
    first, second = mind.last_trace.entries[:2]
    assert (first.level, first.agent, first.choice) == (
        "learning",
        "q_learner",
        "select bdi_explore",
    )
    assert (second.level, second.agent) == ("deliberative", "bdi_explore")
    assert second.choice != "abstain"


# -- holding a choice ------------------------------------------------------------------


def test_a_choice_is_held_for_hold_cycles():
    agent = recording(4, 5, 6, hold=3)
    state = MindState(0)
    proposals = [agent.propose(drawn(cycle=i, score=0.0), state) for i in range(7)]
    assert agent.learner.steps == 3  # asked at cycles 0, 3 and 6 only
    assert [p.delegate if p else None for p in proposals] == [
        "bdi_collect_ore",
        "bdi_collect_ore",
        "bdi_collect_ore",
        "bdi_explore",
        "bdi_explore",
        "bdi_explore",
        None,  # defer
    ]
    assert proposals[1].reason == "holding bdi_collect_ore (2/3)"
    assert proposals[2].reason == "holding bdi_collect_ore (3/3)"
    assert proposals[3].reason.startswith("learned choice bdi_explore")
    # one transition per finished choice
    assert [t.action for t in agent.learner.seen] == [4, 5]


class TakeOver(Agent):
    """A metacontrol agent that puts bdi_explore in charge in the given cycles."""

    level = "metacontrol"

    def __init__(self, cycles) -> None:
        super().__init__("take_over", dominates=["bdi_explore", "q_learner"])
        self.cycles = set(cycles)

    def propose(self, percept, state):
        if percept.cycle in self.cycles:
            return Proposal.select("bdi_explore", "taking over")
        return Proposal.select("q_learner", "the learner decides")


def test_a_higher_layer_taking_control_ends_the_choice_where_it_lost_control():
    agent = recording(4, 5, hold=3)
    layers = [standard_layer(level) for level in ("reflexive", "reactive", "deliberative")]
    mind = Mind([*layers, Layer("learning", [agent]), Layer("metacontrol", [TakeOver({2, 3})])])
    for cycle in range(5):  # one point scored each cycle
        mind.decide(drawn(energy=80.0, cycle=cycle, score=float(cycle), position=(0, cycle)))
    assert agent.learner.steps == 2  # chose at cycles 0 and 4
    (transition,) = agent.learner.seen
    # carried out in cycles 0 and 1: rewarded with their two points, ending at cycle 2
    assert transition.action == 4 and transition.reward == pytest.approx(2.0)
    assert agent.interrupted == 1
    assert mind.last_trace.entries[1].choice == "select bdi_explore"  # the second choice


def test_hold_is_tunable_through_the_mind():
    agent = recording(1, 2, 3, 4, hold=3)
    mind = learning_mind(agent)
    mind.adjust("q_learner.hold", 1)
    for cycle in range(4):
        mind.decide(drawn(FUNGUS, energy=80.0, cycle=cycle, position=(cycle, 0)))
    assert agent.learner.steps == 4


def test_held_cycles_in_the_world_ask_the_learner_once_per_hold():
    agent = ControllerLearner(hold=4, seed=1)
    mind = learning_mind(agent)
    world = FungusWorld(WorldConfig(), seed=1)
    world.reset()
    run_minds(world, [mind], cycles=22, batch=False)
    assert agent.learner.steps == math.ceil(22 / 4)


# -- rewards ---------------------------------------------------------------------------


def held_sequence(agent: ControllerLearner, rows: list[tuple[float, float, bool]]):
    state = MindState(0)
    for cycle, (score, energy, diseased) in enumerate(rows):
        agent.propose(drawn(cycle=cycle, score=score, energy=energy, diseased=diseased), state)
    return state


def test_reward_is_score_plus_weighted_energy_minus_bad_fungus_over_the_held_cycles():
    agent = recording(4, 0, hold=3)
    # choice at cycle 0, held through 1 and 2, judged at 3: +4 score, +6 energy, one onset
    held_sequence(agent, [(0, 50, False), (1, 48, False), (1, 58, True), (4, 56, True)])
    (transition,) = agent.learner.seen
    assert transition.action == 4
    assert transition.reward == pytest.approx(4 + 0.25 * 6 - 1.0)
    assert transition.observation == [1.0, 0.0, 0.0]
    assert transition.next_observation == [1.0, 1.0, 0.0]
    assert not transition.done
    assert agent.total_reward == pytest.approx(4.5)


def test_reward_weights_are_parameters():
    agent = recording(4, 0, hold=3, energy_weight=1.0, bad_fungus_penalty=3.0)
    held_sequence(agent, [(0, 50, False), (1, 48, False), (1, 58, True), (4, 56, True)])
    assert agent.learner.seen[0].reward == pytest.approx(4 + 6 - 3)


def test_staying_ill_is_not_penalised_again():
    agent = recording(0, hold=1)
    held_sequence(agent, [(0, 50, True), (0, 49, True)])
    assert agent.learner.seen[0].reward == pytest.approx(0.25 * -1)


def test_final_reward_carries_the_death_penalty():
    agent = recording(2, hold=3)
    state = held_sequence(agent, [(0, 10, False), (1, 8, False)])  # earned 1 - 0.5
    agent.on_end(state, True)
    (transition,) = agent.learner.seen
    assert transition.done
    assert transition.action == 2
    assert transition.reward == pytest.approx(0.5 - 20.0)
    agent.on_end(state, True)  # told twice: nothing more to learn from
    assert len(agent.learner.seen) == 1


def test_a_time_out_teaches_no_terminal_transition():
    agent = recording(2, hold=3)
    state = held_sequence(agent, [(0, 10, False), (1, 8, False)])
    agent.on_end(state, False)
    assert agent.learner.seen == []


def test_death_in_the_world_ends_the_episode_with_the_penalty():
    agent = recording(5, hold=3, death_penalty=20.0)
    mind = learning_mind(agent)
    world = FungusWorld(WorldConfig(energy_start=7.0), seed=0)
    world.reset()
    metrics = run_minds(world, [mind], cycles=50, batch=False)
    assert metrics.summary()["deaths"] == 1
    finals = [t for t in agent.learner.seen if t.done]
    assert len(finals) == 1 and agent.learner.seen[-1].done
    # the held cycles only lost energy, so the final reward is the penalty and a bit more
    assert -20.0 - 7.0 < finals[0].reward <= -20.0


# -- which learner, and its knobs ------------------------------------------------------


@pytest.mark.parametrize(
    ("kind", "cls"), [("qlearning", TabularQLearner), ("madqrl", MADQRLLearner)]
)
def test_learner_kind_from_a_mind_config_runs_in_the_world(kind, cls):
    # NB: "ControllerLearner" alone is not a registered type name; the module path is.
    spec = mind_spec_from_mapping(
        {
            "name": f"learning_{kind}",
            "base": "learning",
            "layers": {
                "learning": {
                    "agents": [
                        {
                            "type": "smca.learning.controller:ControllerLearner",
                            "learner_kind": kind,
                            "seed": 3,
                        }
                    ]
                }
            },
        }
    )
    mind = spec.build(seed=0, record_trace=True)
    agent = mind.agent("q_learner")
    assert isinstance(agent.learner, cls)
    world = FungusWorld(WorldConfig(), seed=0)
    world.reset()
    metrics = run_minds(world, [mind], cycles=9, batch=False)
    assert metrics.summary()["cycles"] == 9
    assert agent.learner.steps == math.ceil(9 / agent.hold)
    assert len(mind.trace) == 9
    top = {t.entries[0].level for t in mind.trace}
    assert top <= {"learning", "deliberative"}


def test_options_never_tried_start_below_deferring():
    agent = ControllerLearner()
    q = agent.learner.q_values(np.array([0.0, 0.0, 1.0]))
    assert q[BDI_OPTIONS.index(DEFER)] == 1.0
    assert all(v == -5.0 for i, v in enumerate(q) if BDI_OPTIONS[i] != DEFER)
    # after deferring has been learned to be worth little, it still beats the untried
    state = np.array([0.0, 0.0, 1.0])
    agent.learner.observe(state, BDI_OPTIONS.index(DEFER), -4.0, state, done=True)
    assert agent.learner.greedy(np.array([0.0, 0.0, 1.0])) == BDI_OPTIONS.index(DEFER)


def test_unknown_learner_kind_is_refused():
    with pytest.raises(ValueError, match="unknown learner kind"):
        ControllerLearner(learner_kind="sarsa")


@pytest.mark.parametrize("kind", ["qlearning", "madqrl"])
def test_epsilon_and_learning_rate_are_tuned_through_the_mind(kind):
    mind = Mind(
        [
            *[standard_layer(level) for level in ("reflexive", "reactive", "deliberative")],
            Layer("learning", [ControllerLearner(learner_kind=kind)]),
        ]
    )
    agent = mind.agent("q_learner")
    mind.adjust("q_learner.epsilon", 0.1)
    mind.adjust("q_learner.learning_rate", 0.05)
    assert agent.epsilon == 0.1 and agent.learner.epsilon == 0.1
    assert agent.learner.current_epsilon == 0.1
    assert agent.learning_rate == 0.05 and agent.learner.learning_rate == 0.05
    assert agent.parameters()["epsilon"] == 0.1
    with pytest.raises(AgentError, match="not tunable"):
        mind.adjust("q_learner.gamma", 0.5)


def test_the_tuned_knobs_change_what_the_table_does():
    mind = build_mind("learning")
    agent = mind.agent("q_learner")
    learner = agent.learner
    obs = np.array([0.0, 0.0, 1.0])
    mind.adjust("q_learner.learning_rate", 0.5)
    before = learner.q_values(obs)[1]
    learner.observe(obs, 1, 3.0, obs, done=True)
    assert learner.q_values(obs)[1] == pytest.approx(before + 0.5 * (3.0 - before))
    mind.adjust("q_learner.epsilon", 0.0)
    greedy = learner.greedy(obs)
    assert {learner.act(obs) for _ in range(50)} == {greedy}
    mind.adjust("q_learner.epsilon", 1.0)
    assert len({learner.act(obs) for _ in range(200)}) == len(BDI_OPTIONS)


# -- learning in the classic world -----------------------------------------------------


def train(mind: Mind, world: FungusWorld, episodes: int, cycles: int) -> None:
    for _ in range(episodes):
        world.reset()
        mind.reset()
        run_minds(world, [mind], cycles=cycles, batch=False)


STATES = [np.array([b, d, c], dtype=float) for b in range(3) for d in range(2) for c in range(6)]
"""Every (energy band, diseased, best visible class) the controller can observe."""


def q_table(learner) -> np.ndarray:
    return np.stack([learner.q_values(state) for state in STATES])


def test_training_in_the_classic_world_changes_the_q_table():
    mind = build_mind("learning", seed=0)
    learner = mind.agent("q_learner").learner
    before = q_table(learner)
    # the untrained prior trusts the BDI layer: "defer" starts at 1, every agent at -5
    assert (before == [-5.0] * 6 + [1.0]).all()
    train(mind, FungusWorld(WorldConfig(), seed=0), episodes=4, cycles=120)
    changed = np.argwhere(q_table(learner) != before)
    assert len(changed) >= 10  # many (state, option) values moved off their priors
    assert len({int(row) for row, _ in changed}) >= 3  # in several states
    assert learner.steps > 20
    assert learner.current_epsilon < 1.0  # exploration decayed as it went


FOOD_ONLY = {
    "ore": {"count": 0},
    "golden_ore": {"count": 0},
    "crystal": {"count": 0},
    "bad_fungus": {"count": 0, "respawn_rate": 0.0},
    "medicine": {"count": 0, "respawn_rate": 0.0},
    "standard_fungus": {"count": 8, "respawn_rate": 0.1},
    "small_fungus": {"count": 4},
}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_trained_learner_prefers_eating_to_collecting_when_fungus_is_in_view(seed):
    """Two options, eat or collect ore, in a world of fungus and no ore: after ten short
    episodes the greedy choice with fungus in view (mid energy) is bdi_eat."""
    deliberative = standard_layer("deliberative")
    agent = ControllerLearner(
        options=("bdi_eat", "bdi_collect_ore"),
        dominates=[a.name for a in deliberative],
        seed=seed,
    )
    layers = [standard_layer("reflexive"), standard_layer("reactive"), deliberative]
    mind = Mind([*layers, Layer("learning", [agent])], seed=seed)
    world = FungusWorld(WorldConfig(size=12, energy_start=40.0, kinds=FOOD_ONLY), seed=seed)
    train(mind, world, episodes=10, cycles=100)
    fungus_in_view = np.array([BAND["mid"], 0.0, CLASS["fungus"]])
    q = agent.learner.q_values(fungus_in_view)
    assert agent.options[agent.learner.greedy(fungus_in_view)] == "bdi_eat"
    assert q[0] > q[1]
    assert np.any(q != 0.0)
