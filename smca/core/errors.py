"""The architecture's own errors: one type per kind of mistake, each with one clear line."""

from __future__ import annotations


class SmcaError(Exception):
    """Base of every error the architecture raises on purpose."""


class MindError(SmcaError, ValueError):
    """A mind or its dominance structure is put together wrongly."""


class AgentError(SmcaError, RuntimeError):
    """An agent misbehaved while deciding: it raised, or returned something unusable.

    The message names the agent, the cycle and (once the mind knows it) the robot, so a
    researcher can find the culprit. An error the agent's own code raised is the
    ``__cause__``, with its traceback.
    """

    def __init__(self, agent: str, cycle: int, problem: str, robot: int | None = None) -> None:
        self.agent = agent
        self.cycle = cycle
        self.problem = problem
        self.robot = robot
        super().__init__(agent, cycle, problem)

    def __str__(self) -> str:
        robot = "" if self.robot is None else f", robot {self.robot}"
        return f"agent {self.agent!r} at cycle {self.cycle}{robot}: {self.problem}"
