"""A layer: the ordered agents of one SMCA level, and how they settle who acts."""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence

from smca.core.agent import Agent, MindState, Proposal, check_initialised, checked_proposal
from smca.core.errors import MindError, agent_failure, call_agent
from smca.core.levels import LEVELS
from smca.core.percept import Percept


class Layer:
    """The agents of one level, in priority order.

    By default the first agent (in order) that does not abstain wins the layer; a
    subclass can override :meth:`arbitrate` for another rule (utility, voting).
    """

    def __init__(self, level: str, agents: Iterable[Agent]) -> None:
        if level not in LEVELS:
            raise MindError(f"unknown level {level!r}; expected one of {', '.join(LEVELS)}")
        self.level = level
        self.agents: list[Agent] = list(agents)
        for agent in self.agents:
            if not isinstance(agent, Agent):
                raise MindError(f"layer {level!r}: {agent!r} is not an smca Agent")
            check_initialised(agent)
        names = [a.name for a in self.agents]
        for agent in self.agents:
            if agent.level != level:
                raise MindError(
                    f"agent {agent.name!r} is a {agent.level or 'level-less'} agent, "
                    f"not a {level} agent"
                )
            if names.count(agent.name) > 1:
                raise MindError(f"layer {level!r} has two agents named {agent.name!r}")

    def __iter__(self) -> Iterator[Agent]:
        return iter(self.agents)

    def __len__(self) -> int:
        return len(self.agents)

    def __contains__(self, name: object) -> bool:
        return any(a.name == name for a in self.agents)

    def __getitem__(self, name: str) -> Agent:
        for agent in self.agents:
            if agent.name == name:
                return agent
        raise KeyError(name)

    def arbitrate(
        self, candidates: Sequence[Agent], percept: Percept, state: MindState
    ) -> tuple[Agent, Proposal] | None:
        """The winning agent and its proposal, or ``None`` when all abstain."""
        for agent in candidates:  # call_agent() inlined: this loop runs for every agent asked
            try:
                proposal = agent.propose(percept, state)
            except BaseException as error:
                raise agent_failure(agent, "propose", state.cycle, error)  # noqa: B904
            if proposal is not None:
                return agent, checked_proposal(agent, proposal, state.cycle)
        return None

    def __repr__(self) -> str:
        return f"Layer({self.level!r}, {[a.name for a in self.agents]})"


def ask(agent: Agent, percept: Percept, state: MindState) -> Proposal | None:
    """Call ``agent.propose`` and turn any misbehaviour into an :class:`AgentError`."""
    proposal = call_agent(agent, "propose", state.cycle, percept, state)
    return checked_proposal(agent, proposal, state.cycle)
