"""The architecture's own errors: one type per kind of mistake, each with one clear line."""

from __future__ import annotations

from typing import Any

AGENT_FAILURES: tuple[type[BaseException], ...] = (Exception, SystemExit)
"""What an agent's own code may raise that stops the run as an :class:`AgentError`:
any exception, and ``SystemExit`` (an agent calling ``sys.exit`` must not end the run
as if it had finished). ``KeyboardInterrupt`` is the user's and passes through."""


def printable(text: str) -> str:
    """``text`` with every control or format character (a terminal escape sequence's
    ESC, a newline, a bidi override) written as its Python escape (``\\x1b``): a name
    read from a file reaches the terminal as text, never as a command to it."""
    if text.isprintable():
        return text
    return "".join(
        char if char.isprintable() or char == " " else char.encode("unicode_escape").decode("ascii")
        for char in text
    )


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


def agent_failure(agent: Any, method: str, cycle: int, error: BaseException) -> BaseException:
    """What to raise for ``error``, raised in ``agent.<method>``: an :class:`AgentError`
    naming the agent, the method and the cycle, ``error`` its ``__cause__``, for what the
    agent's code raised (:data:`AGENT_FAILURES`); an :class:`AgentError`, and
    ``KeyboardInterrupt``, as they are. Every call into agent code, robot by robot or in
    batch, goes through here."""
    if isinstance(error, AgentError) or not isinstance(error, AGENT_FAILURES):
        return error
    failure = AgentError(agent.name, cycle, f"{method}() raised {type(error).__name__}: {error}")
    failure.__cause__ = error
    return failure


def call_agent(agent: Any, method: str, cycle: int, *args: Any) -> Any:
    """``agent.<method>(*args)``, what it raises turned into :func:`agent_failure`'s."""
    try:
        return getattr(agent, method)(*args)
    except BaseException as error:
        raise agent_failure(agent, method, cycle, error)  # noqa: B904  (its cause is set)
