"""The architecture's own errors: one type per kind of mistake, each with one clear line."""

from __future__ import annotations


class SmcaError(Exception):
    """Base of every error the architecture raises on purpose."""


class MindError(SmcaError, ValueError):
    """A mind or its dominance structure is put together wrongly."""


class AgentError(SmcaError, RuntimeError):
    """An agent misbehaved while deciding: it raised, or returned something unusable.

    The message names the agent and the cycle so a researcher can find the culprit.
    """

    def __init__(self, agent: str, cycle: int, problem: str) -> None:
        self.agent = agent
        self.cycle = cycle
        self.problem = problem
        super().__init__(f"agent {agent!r} at cycle {cycle}: {problem}")
