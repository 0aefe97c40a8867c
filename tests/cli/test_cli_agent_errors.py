"""A user's agent that misbehaves under ``smca run``: one line naming the agent, cycle and
robot, exit 2; ``--debug`` shows the traceback into the user's own code."""

from __future__ import annotations

import pytest

AGENTS = """
from smca.core import Proposal
from smca.reactive import ReactiveAgent


class EastByName(ReactiveAgent):
    def propose(self, percept, state):
        return Proposal.act("east", "a name where a Move belongs")


class EastByCode(ReactiveAgent):
    def propose(self, percept, state):
        return Proposal.act(3, "the code of Move.E")


class Divides(ReactiveAgent):
    def propose(self, percept, state):
        if percept.cycle == 4:
            return self.ratio(0)
        return None

    def ratio(self, count):
        return 1 / count
"""


@pytest.fixture
def user_agents(tmp_path):
    (tmp_path / "user_agents.py").write_text(AGENTS)

    def mind(agent: str) -> str:
        (tmp_path / "mind.toml").write_text(
            f'base = "reactive"\n[layers.reactive]\nprepend = ["user_agents:{agent}"]\n'
        )
        return "mind.toml"

    return mind, {"PYTHONPATH": str(tmp_path)}


def test_a_move_code_is_taken_as_its_move(smca, user_agents):
    mind, env = user_agents
    done = smca(
        "run", "classic", "--mind-config", mind("EastByCode"), "--cycles", "5", "--trace", env=env
    )
    assert done.returncode == 0, done.stderr
    assert "reactive:east_by_code -> move E (the code of Move.E)" in done.stdout


def test_a_move_that_is_not_one_names_agent_cycle_and_robot(smca, user_agents):
    mind, env = user_agents
    done = smca(
        "run",
        "classic",
        "--mind-config",
        mind("EastByName"),
        "--robots",
        "2",
        "--cycles",
        "5",
        env=env,
    )
    assert done.returncode == 2, done.stdout
    (line,) = done.stderr.strip().splitlines()
    assert "agent 'east_by_name' at cycle 0, robot 0: proposed the move 'east' (a str)" in line
    assert "Traceback" not in done.stderr


def test_an_error_in_user_code_is_one_line_and_debug_shows_its_traceback(smca, user_agents):
    mind, env = user_agents
    args = ("run", "classic", "--mind-config", mind("Divides"), "--cycles", "9")
    quiet = smca(*args, env=env)
    assert quiet.returncode == 2
    (line,) = quiet.stderr.strip().splitlines()
    assert "'divides' at cycle 4, robot 0: propose() raised ZeroDivisionError" in line
    assert "--debug" in line
    loud = smca(*args, "--debug", env=env)
    assert loud.returncode == 2
    assert "Traceback" in loud.stderr
    assert "user_agents.py" in loud.stderr and "in ratio" in loud.stderr
    assert loud.stderr.strip().splitlines()[-1].startswith("smca: error: agent 'divides'")
