"""Rows-first agents: one implementation, decided in batch without a twin and alone as
its one-row case, with the same moves, avoided kinds and random draws."""

from __future__ import annotations

import numpy as np
import pytest

from smca.batch import BatchMinds, RowsAgent, kernel_for
from smca.core import Layer, Mind, MindState, Move
from smca.core.errors import MindError
from smca.reactive import ReactiveAgent, reactive_agents
from smca.reflexive import reflexive_agents
from smca.testing import check_batch_mind, check_batch_twin, percept_from_rows, random_batch


class Restless(RowsAgent):
    """Steps east when well fed, with probability ``chance`` (each robot's own draw), and
    keeps every step off ``shunned`` cells."""

    level = "reactive"

    def __init__(self, name=None, *, chance=0.5, above=50.0, shunned=("ore",)):
        super().__init__(name)
        self.chance, self.above, self.shunned = chance, above, tuple(shunned)

    def propose_rows(self, batch, rows, state):
        codes = [c for c in (batch.code(k) for k in self.shunned) if c >= 0]
        state.avoid(codes, rows)
        fed = rows[batch.energy[rows] > self.above]
        going = fed[state.uniforms(fed) < self.chance]
        state.decide(going, np.full(going.size, Move.E.value))


def restless_mind(robot: int, chance: float | None = None) -> Mind:
    agent = Restless(chance=0.3 + 0.1 * (robot % 4) if chance is None else chance)
    layers = [
        Layer("reflexive", reflexive_agents()),
        Layer("reactive", [agent, *reactive_agents()]),
    ]
    return Mind(layers, seed=robot)


def cycles(seed: int, robots: int = 12, count: int = 5):
    return [random_batch(seed * 10 + c, robots, cycle=c) for c in range(count)]


def test_a_rows_first_agent_is_its_own_twin():
    assert kernel_for(Restless()) is not None
    check_batch_twin(lambda robot: restless_mind(robot, 0.5), cycles(1))


def test_robots_whose_agents_differ_decide_by_their_own_parameters():
    minds = [restless_mind(robot) for robot in range(12)]
    plan = BatchMinds(minds)
    position = [type(agent) for agent in minds[0].agents()].index(Restless)
    assert len(plan.groups) == 1 and len(plan.groups[0].values[position]) == 4
    check_batch_twin(restless_mind, cycles(2))


def test_the_one_row_case_decides_alone():
    agent = Restless(chance=1.0)
    state = MindState(0)
    state.begin_cycle(0)
    rows = [".....", ".....", "..@o.", ".....", "....."]
    proposal = agent.propose(percept_from_rows(rows, energy=80.0), state)
    assert proposal.action.move is Move.E and "ore" in state.avoid
    state.begin_cycle(1)
    assert agent.propose(percept_from_rows(rows, energy=20.0), state) is None
    assert state.avoid == {"ore"}


def test_a_subclass_that_overrides_propose_is_asked_robot_by_robot_and_agrees():
    class Careful(Restless):
        def propose(self, percept, state):
            return super().propose(percept, state)

    def make(robot):
        layers = [
            Layer("reflexive", reflexive_agents()),
            Layer("reactive", [Careful(chance=0.4), *reactive_agents()]),
        ]
        return Mind(layers, seed=robot)

    assert kernel_for(Careful()) is None
    check_batch_mind(make, cycles(3))


def test_a_rows_first_agent_below_a_user_agent_and_above_the_seekers():
    class Noting(ReactiveAgent):
        def propose(self, percept, state):
            state.memory["n"] = state.memory.get("n", 0) + 1
            return None

    def make(robot):
        reactive = [Noting(), Restless(chance=0.6), *reactive_agents()]
        return Mind(
            [Layer("reflexive", reflexive_agents()), Layer("reactive", reactive)], seed=robot
        )

    check_batch_mind(make, cycles(4))


def test_an_agent_whose_attributes_cannot_be_hashed_is_told_to_say_its_key():
    agent = Restless()
    agent.table = {"a": 1}
    with pytest.raises(MindError, match="define rows_key"):
        agent.rows_key()
