"""The radio learning agent of S minds stepped as one, its S learners as one stack.

A radio mind whose learning agent (:class:`~smca.learning.radio_agents.TransmitPowerLearner`
or :class:`~smca.learning.radio_agents.ReceiverMobilityLearner`) is asked every cycle and
keeps each choice one cycle (``hold`` 1, nothing above it that takes control: the link's
robots A and B) makes one choice a cycle: it closes the last one (its reward from the
new reading; the learner observes the transition) and, when active, makes the next
(the learner acts). :class:`StackedRadioAgents` does both for S such minds with one
``observe`` and one ``act`` of the stack (:func:`~smca.learning.stacked.stacking.stack_learners`),
reading the percepts' radio as arrays (:class:`RadioReadings`). Observations and rewards
are the agents' own expressions in double precision, so each mind's learner sees what
its agent would have shown it; the agents are read for their settings and left as they
are.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from smca.learning.radio_agents import ReceiverMobilityLearner, TransmitPowerLearner


@dataclass(frozen=True)
class RadioReadings:
    """What S robots' percepts say of the radio in one cycle, one entry per robot.

    ``rssi_dbm``, ``sinr_db``, ``delivered``: the reading (``percept.radio``; for a
    receiver also its ``reception``); the others are the percept's extras, None where
    the world leaves them out (their documented defaults: always sending, transmitted,
    no rate reported, nothing incoming, nothing heard, not moved)."""

    rssi_dbm: np.ndarray
    sinr_db: np.ndarray
    delivered: np.ndarray
    transmitted: np.ndarray | None = None
    delivered_rate_mbps: np.ndarray | None = None
    pending: np.ndarray | None = None
    incoming: np.ndarray | None = None
    heard: np.ndarray | None = None
    moved: np.ndarray | None = None


_SETTINGS = {
    TransmitPowerLearner: (
        "power_levels",
        "lowest_level",
        "power_cost_db",
        "power_cost_mbps",
        "rate_mbps",
        "sinr_floor_db",
        "hold",
    ),
    ReceiverMobilityLearner: ("move_cost_db", "sinr_floor_db", "hold"),
}


class StackedRadioAgents:
    """One radio learning agent per mind (same class and settings), stepped together.

    :meth:`step` is the agents' ``propose`` of one cycle for every mind: it returns the
    learner actions (-1 where an agent is not active); :meth:`conclude` their
    ``conclude`` at an episode cut off by time, :meth:`reset` their ``reset``.
    """

    def __init__(self, agents: Sequence[Any], stack: Any) -> None:
        if not agents:
            raise ValueError("no agents to stack")
        kind = type(agents[0])
        if kind not in _SETTINGS or any(type(agent) is not kind for agent in agents):
            names = ", ".join(sorted(c.__name__ for c in _SETTINGS))
            raise ValueError(f"a stack of radio agents takes agents of one class of {names}")
        if stack.n_seeds != len(agents):
            raise ValueError(f"the stack has {stack.n_seeds} seeds for {len(agents)} agents")
        first = [getattr(agents[0], name) for name in _SETTINGS[kind]]
        for i, agent in enumerate(agents[1:], start=1):
            if [getattr(agent, name) for name in _SETTINGS[kind]] != first:
                raise ValueError(f"agent {i} has other settings than agent 0")
        if agents[0].hold != 1:
            raise ValueError("a stack of radio agents keeps each choice one cycle (hold 1)")
        self.kind = kind
        self.agent = agents[0]
        self.stack = stack
        self.n = len(agents)
        self._open = np.zeros(self.n, bool)  # a choice awaits its outcome
        self._before = np.zeros((self.n, 2))
        self._action = np.zeros(self.n, np.int64)

    # --- the agents' own expressions, one entry per mind ---------------------------------

    def observations(self, readings: RadioReadings) -> np.ndarray:
        """[RSSI, SINR floored] of the reading (the receiver's reception)."""
        floor = self.agent.sinr_floor_db
        return np.column_stack([readings.rssi_dbm, np.maximum(readings.sinr_db, floor)])

    def rewards(self, readings: RadioReadings) -> np.ndarray:
        """What each open choice earned, as the agent's ``reward``."""
        agent = self.agent
        floor = agent.sinr_floor_db
        if self.kind is TransmitPowerLearner:
            level = self._action + agent.lowest_level
            transmitted = _or(readings.transmitted, True, self.n)
            if agent.rate_mbps is not None:
                if readings.delivered_rate_mbps is not None:
                    return readings.delivered_rate_mbps - agent.power_cost_mbps * level
                acknowledged = (level > 0) & transmitted & readings.delivered
                return agent.rate_mbps * acknowledged - agent.power_cost_mbps * level
            sent = np.where(transmitted, np.maximum(readings.sinr_db, floor), floor)
            sinr = np.where(level > 0, sent, floor)
            return sinr - agent.power_cost_db * level
        heard = _or(readings.heard, False, self.n)
        sinr = np.where(heard, np.maximum(readings.sinr_db, floor), floor)
        moved = (self._action != 0) & _or(readings.moved, False, self.n)
        return sinr - agent.move_cost_db * moved

    def active(self, readings: RadioReadings) -> np.ndarray:
        if self.kind is TransmitPowerLearner:
            return _or(readings.pending, 1, self.n) > 0
        return _or(readings.incoming, 0, self.n) > 0

    # --- one cycle -----------------------------------------------------------------------

    def step(self, readings: RadioReadings) -> np.ndarray:
        """Close every open choice on ``readings`` and make the next where active."""
        observations = self.observations(readings)
        self._close(readings, observations)
        active = self.active(readings)
        mask = None if active.all() else active
        actions = self.stack.act(observations, mask)
        self._open = active
        self._before = observations
        self._action = np.where(active, actions, 0)
        return np.where(active, actions, -1)

    def conclude(self, readings: RadioReadings) -> None:
        """Learn the open choices' transitions ending at ``readings``, choosing nothing."""
        self._close(readings, self.observations(readings))
        self._open = np.zeros(self.n, bool)

    def reset(self) -> None:
        """A new episode: open choices dropped, the learners' histories forgotten."""
        self._open = np.zeros(self.n, bool)
        self.stack.begin_episode()

    def _close(self, readings: RadioReadings, observations: np.ndarray) -> None:
        if not self._open.any():
            return
        rewards = self.rewards(readings)
        mask = None if self._open.all() else self._open
        actions = np.where(self._open, self._action, 0)
        self.stack.observe(self._before, actions, rewards, observations, active=mask)

    def levels(self, actions: np.ndarray) -> np.ndarray:
        """The power level each power agent asks the body for (its action + the lowest)."""
        return actions + self.agent.lowest_level


def _or(values: np.ndarray | None, default: Any, n: int) -> np.ndarray:
    return np.full(n, default) if values is None else np.asarray(values)
