"""The radio learning agents: power levels within 0..L, moves when the link fails, the
power level carried to the body, rewards per the utilities, both learner kinds."""

from __future__ import annotations

import dataclasses
from types import MappingProxyType

import numpy as np
import pytest

from smca.core import Action, Layer, Mind, Move, Percept, RadioReading
from smca.learning import MADQRLConfig, StateQuantiser, TabularQConfig
from smca.learning.radio_agents import (
    LinkMobilityLearner,
    ReceiverMobilityLearner,
    TransmitPowerLearner,
)
from smca.reactive import SeekKind
from smca.reflexive import reflexive_agents

L = 10
QUANTISER = StateQuantiser(low=[-100.0, -10.0], high=[-40.0, 30.0], bins=[30, 20])


def _config(kind: str, n_actions: int, seed: int = 0):
    if kind == "qlearning":
        return TabularQConfig(n_actions=n_actions, quantiser=QUANTISER, seed=seed)
    return MADQRLConfig(n_actions=n_actions, seed=seed, replay_capacity=64, batch_size=4)


def _percept(
    *,
    pending: int = 1,
    failed: bool = False,
    transmitted: bool = True,
    sinr: float = 5.0,
    rssi: float = -80.0,
    position: tuple[int, int] = (3, 3),
    cycle: int = 0,
    target: bool = False,
) -> Percept:
    window = np.zeros((3, 3), dtype=np.int8)
    if target:
        window[0, 1] = 1  # a "task" cell just north
    return Percept(
        cycle=cycle,
        position=position,
        heading=Move.N,
        energy=50.0,
        energy_cap=100.0,
        diseased=False,
        window=window,
        blocked=np.zeros((3, 3), dtype=bool),
        robots=np.zeros((3, 3), dtype=bool),
        legend=MappingProxyType({"empty": 0, "task": 1}),
        radius=1,
        radio=RadioReading(rssi, sinr, not failed),
        extras=MappingProxyType(
            {"pending_messages": pending, "last_tx_failed": failed, "transmitted": transmitted}
        ),
    )


def _mind(kind: str, seed: int = 0) -> Mind:
    learning = Layer(
        "learning",
        [
            TransmitPowerLearner(_config(kind, L + 1, seed), L, power_cost_db=0.5),
            LinkMobilityLearner(_config(kind, len(Move), seed + 1), move_cost_db=2.0),
        ],
    )
    reactive = Layer("reactive", [SeekKind("seek_task", kinds=("task",), avoid=())])
    return Mind(
        [Layer("reflexive", reflexive_agents()), reactive, learning], seed=seed, record_trace=True
    )


class RecordingLearner:
    """A stub learner: fixed action, records every transition."""

    learning_rate = 0.1
    epsilon = None
    steps = 0

    def __init__(self, n_actions: int, action: int) -> None:
        self.n_actions, self.action, self.seen = n_actions, action, []

    def act(self, observation):
        self.steps += 1
        return self.action

    def greedy(self, observation):
        return self.action

    def observe(self, observation, action, reward, next_observation, done=False):
        self.seen.append((tuple(observation), action, reward, tuple(next_observation), done))

    def begin_episode(self):
        pass

    def q_values(self, observation):
        return np.zeros(self.n_actions)

    def memory_bytes(self):
        return 0

    def memory_breakdown(self):
        return {}

    def save(self, path):
        pass

    @classmethod
    def load(cls, path):
        raise NotImplementedError


@pytest.mark.parametrize("kind", ["qlearning", "madqrl"])
def test_power_levels_stay_within_0_to_L_and_moves_are_moves(kind):
    mind = _mind(kind)
    levels, moves = set(), set()
    for cycle in range(90):
        failed = cycle % 3 == 0
        action = mind.decide(_percept(cycle=cycle, failed=failed, sinr=float(cycle % 20 - 5)))
        assert isinstance(action, Action) and isinstance(action.move, Move)
        assert action.power_level is not None and 0 <= action.power_level <= L  # always sending
        levels.add(action.power_level)
        if failed:
            moves.add(action.move)
    assert len(levels) > 3 and len(moves) > 3  # explores, within the bounds


def test_the_power_agent_abstains_and_its_level_reaches_the_body():
    mind = _mind("qlearning")
    action = mind.decide(_percept(target=True))  # the seek agent moves north
    assert action.move is Move.N
    assert action.power_level == mind.state.body["power_level"]
    assert mind.agent("transmit_power_learner").learner.steps == 1
    entries = {e.agent: e.choice for e in mind.last_trace.entries}
    assert entries["seek_task"] == "move N"
    assert entries["transmit_power_learner"] == f"body power_level={action.power_level}"
    assert mind.last_trace.dominant.agent == "seek_task"
    assert mind.last_trace.action == action


def test_nothing_to_send_means_no_power_choice_and_the_worlds_default_level():
    mind = _mind("qlearning")
    power = mind.agent("transmit_power_learner")
    action = mind.decide(_percept(pending=0, target=True))
    assert "power_level" not in mind.state.body and action.power_level is None
    assert power.learner.steps == 0


def test_the_mobility_agent_moves_only_when_a_pending_message_failed():
    mind = _mind("madqrl")
    mobility = mind.agent("link_mobility_learner")
    mind.decide(_percept(failed=False, target=True))
    assert mobility.learner.steps == 0
    assert mind.last_trace.dominant.agent == "seek_task"
    mind.decide(_percept(failed=True, target=True))
    assert mobility.learner.steps == 1
    assert mind.last_trace.dominant.agent == "link_mobility_learner"


def test_rewards_follow_the_utilities():
    power = TransmitPowerLearner(RecordingLearner(L + 1, action=4), L, power_cost_db=0.5)
    mobility = LinkMobilityLearner(RecordingLearner(len(Move), action=3), move_cost_db=2.0)
    mind = Mind([Layer("reflexive", reflexive_agents()), Layer("learning", [power, mobility])])
    mind.decide(_percept(failed=True, sinr=1.0, position=(3, 3)))
    mind.decide(_percept(failed=True, sinr=7.0, position=(3, 4)))  # moved east, SINR 7
    (p,) = power.learner.seen
    assert p[1] == 4 and p[2] == pytest.approx(7.0 - 0.5 * 4)
    assert p[0] == (-80.0, 1.0) and p[3] == (-80.0, 7.0)
    (m,) = mobility.learner.seen
    assert m[1] == 3 and m[2] == pytest.approx(7.0 - 2.0)
    mind.decide(_percept(failed=True, sinr=9.0, transmitted=False, position=(3, 4)))
    assert power.learner.seen[-1][2] == pytest.approx(-30.0 - 2.0)  # nothing sent: floor
    assert mobility.learner.seen[-1][2] == pytest.approx(-30.0)  # stayed: no move cost


def test_silence_earns_the_floor():
    power = TransmitPowerLearner(RecordingLearner(L + 1, action=0), L)
    mind = Mind([Layer("reflexive", reflexive_agents()), Layer("learning", [power])])
    mind.decide(_percept())
    mind.decide(_percept(sinr=12.0))
    assert power.learner.seen[0][2] == -30.0


def test_inactive_cycles_start_no_transition_and_episodes_drop_the_last_choice():
    power = TransmitPowerLearner(RecordingLearner(L + 1, action=5), L)
    mind = Mind([Layer("reflexive", reflexive_agents()), Layer("learning", [power])])
    mind.decide(_percept(pending=1))
    mind.decide(_percept(pending=0))
    mind.decide(_percept(pending=0))
    assert len(power.learner.seen) == 1 and power.learner.steps == 1
    mind.decide(_percept(pending=2))
    mind.end(died=False)
    assert len(power.learner.seen) == 1  # the unfinished transition is not learned from


def test_learner_sizes_are_checked():
    with pytest.raises(ValueError, match="power levels 0..10 need 11"):
        TransmitPowerLearner(_config("qlearning", 10), L)
    with pytest.raises(ValueError, match="stay \\+ 8 moves need 9"):
        LinkMobilityLearner(_config("qlearning", 8))


def test_epsilon_and_costs_are_tunable_from_above():
    mind = _mind("qlearning")
    mind.adjust("transmit_power_learner.epsilon", 0.0)
    mind.adjust("transmit_power_learner.power_cost_db", 1.0)
    mind.adjust("link_mobility_learner.move_cost_db", 4.0)
    assert mind.agent("transmit_power_learner").learner.epsilon == 0.0
    assert mind.agent("transmit_power_learner").power_cost_db == 1.0
    assert mind.agent("link_mobility_learner").move_cost_db == 4.0


def _receiving(*, incoming: int, heard: bool, sinr: float, position=(3, 3), cycle=0) -> Percept:
    base = _percept(position=position, cycle=cycle)
    extras = dict(base.extras)
    extras.update(incoming=incoming, heard=heard, reception=RadioReading(-75.0, sinr, heard))
    return dataclasses.replace(base, extras=MappingProxyType(extras))


def test_the_receiver_decides_every_slot_a_message_waits_and_its_stay_lets_lower_layers_steer():
    stay = RecordingLearner(len(Move), 0)
    agent = ReceiverMobilityLearner(stay, move_cost_db=2.0)
    mind = Mind([Layer("reflexive", reflexive_agents()), Layer("learning", [agent])], seed=0)
    mind.decide(_receiving(incoming=0, heard=False, sinr=1.0))
    assert stay.steps == 0  # nothing waits for it: no decision
    mind.decide(_receiving(incoming=1, heard=True, sinr=1.0, cycle=1))
    assert stay.steps == 1 and not agent.chose_move
    assert mind.last_trace.dominant.agent != agent.name  # "no link move" abstains
    mind.decide(_receiving(incoming=1, heard=True, sinr=4.0, cycle=2))
    assert stay.seen[-1][0] == (-75.0, 1.0) and stay.seen[-1][2] == pytest.approx(4.0)

    move = RecordingLearner(len(Move), int(Move.E))
    agent = ReceiverMobilityLearner(move, move_cost_db=2.0)
    mind = Mind([Layer("reflexive", reflexive_agents()), Layer("learning", [agent])], seed=0)
    action = mind.decide(_receiving(incoming=1, heard=True, sinr=1.0))
    assert action.move == Move.E and agent.chose_move
    mind.decide(_receiving(incoming=1, heard=False, sinr=9.0, position=(3, 4), cycle=1))
    assert move.seen[-1][2] == pytest.approx(agent.sinr_floor_db - 2.0)  # nothing heard, moved


def test_without_a_silent_level_the_power_agent_sends_at_1_to_L():
    lowest = RecordingLearner(L, 0)
    agent = TransmitPowerLearner(lowest, L, power_cost_db=0.5, silent_level=False)
    mind = Mind([Layer("reflexive", reflexive_agents()), Layer("learning", [agent])], seed=0)
    assert mind.decide(_percept()).power_level == 1  # action 0 is level 1
    mind.decide(_percept(sinr=7.0, cycle=1))
    assert lowest.seen[-1][2] == pytest.approx(7.0 - 0.5 * 1)
    with pytest.raises(ValueError, match="levels 1..10 need 10"):
        TransmitPowerLearner(RecordingLearner(L + 1, 0), L, silent_level=False)


def test_the_rate_utility_pays_the_acknowledged_rate_minus_the_power_cost():
    fixed = RecordingLearner(L, 4)
    agent = TransmitPowerLearner(fixed, L, silent_level=False, rate_mbps=3.0, power_cost_mbps=0.01)
    mind = Mind([Layer("reflexive", reflexive_agents()), Layer("learning", [agent])], seed=0)
    mind.decide(_percept())
    mind.decide(_percept(cycle=1))  # acknowledged
    assert fixed.seen[-1][2] == pytest.approx(3.0 - 0.01 * 5)
    mind.decide(_percept(failed=True, cycle=2))  # lost
    assert fixed.seen[-1][2] == pytest.approx(-0.01 * 5)
