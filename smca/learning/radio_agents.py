"""Learning-layer agents for robots with a radio: transmit power and link mobility.

The paper's learning layer "controls the communication power and mobility of agents"
(section II). Two agents share the work, each wrapping a :class:`Learner` that sees the
slot observation t(l) = [RSSI, SINR] of the robot's last transmission (``percept.radio``):

- :class:`TransmitPowerLearner` picks the power level (1..L, and 0 = silence if allowed)
  of every slot in which the robot has a message to send; utility v = SINR - D_U * level
  (notes 1.5), or the delivered rate the acknowledgement reports - D_U' * level.
- :class:`ReceiverMobilityLearner` is robot B of Algorithm 1: every slot in which a
  transmission for the robot waits (every slot, where its link streams every slot), it
  chooses from its reading of what it receives whether to move (one of the 8 moves: a
  link move, or a short repositioning step asked of the body beside the task's move) or
  not (action 0: "if y != 0 then move", so the lower layers steer); utility
  v = SINR - D_S * [moved] (eq. 7).
- :class:`LinkMobilityLearner` is the sender-side variant: stay or one of the 8 moves,
  only when a message is pending and the robot's own last transmission failed.

How the power level reaches the body: a power choice does not decide the move, so the
power agent never dominates the layer; it asks the body for its level
(:meth:`MindState.request`, ``"power_level"``) and abstains. Whichever agent then chooses
the move, the mind's action carries that level; in a cycle with nothing to send there is
no request and the world uses its own default level.

What a world must put in the percept: ``radio`` (the last transmission's reading) and, in
``extras``, ``pending_messages`` (queued messages) or ``sends`` (it transmits this slot),
``transmitted`` (whether the robot sent last slot), ``last_tx_failed`` and, where the
acknowledgement reports it, ``delivered_rate_mbps`` (the rate the last slot delivered); for
the receiver, ``incoming`` (transmissions waiting for it), ``heard`` (a transmission to
it arrived last slot), ``reception`` (its reading of the latest one) and, where positions
are not a grid's, ``moved`` (the body carried out its last move) or, for repositioning,
``repositioned`` (its step was made). Missing extras mean "always sending", "nothing
incoming", "the rate if acknowledged", "moved if the position changed".
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from smca.core import Action, MindState, Move, Percept, Proposal
from smca.core.tunable import FiniteFloat, Tunable
from smca.learning.agent import LearningAgent
from smca.learning.protocol import Learner

SILENT_RSSI_DBM = -100.0
"""RSSI assumed before any reading (about the noise floor of a 10 MHz receiver)."""


def _moved(before: Percept, after: Percept) -> bool:
    """Whether the body carried out its last move: as the world says (``moved``), else
    whether its position changed."""
    said = after.extras.get("moved")
    return bool(said) if said is not None else before.position != after.position


class RadioLearningAgent(LearningAgent):
    """Shared parts of the radio agents: the [RSSI, SINR] observation and SINR reward.

    Each takes part only in the cycles its :meth:`~LearningAgent.active` allows; a choice
    is judged at the next percept, and inactive cycles start no transition, so the learner
    learns only from choices that were carried out."""

    def __init__(
        self,
        learner: Learner | Mapping[str, Any] | Any,
        name: str | None = None,
        *,
        sinr_floor_db: float = -30.0,
        **kw: Any,
    ) -> None:
        super().__init__(learner, name, **kw)
        self.sinr_floor_db = float(sinr_floor_db)

    def observation(self, percept: Percept, state: MindState) -> np.ndarray:
        radio = percept.radio
        if radio is None:
            return np.array([SILENT_RSSI_DBM, self.sinr_floor_db])
        return np.array([radio.rssi_dbm, max(radio.sinr_db, self.sinr_floor_db)])

    def slot_sinr(self, after: Percept) -> float:
        """SINR the last choice earned: the new reading, or the floor if nothing was sent."""
        radio = after.radio
        if radio is None or not after.extras.get("transmitted", True):
            return self.sinr_floor_db
        return max(radio.sinr_db, self.sinr_floor_db)

    @staticmethod
    def pending(percept: Percept) -> int:
        return int(percept.extras.get("pending_messages", 1))


class TransmitPowerLearner(RadioLearningAgent):
    """Learns the transmit power level (0..L) of each slot with a message to send.

    Reward v = SINR - ``power_cost_db`` * level (a silent slot earns the SINR floor), or,
    with ``rate_mbps``, v = R - ``power_cost_mbps`` * level (the IIT-Lab code's rate - C p)
    with R the delivered rate the acknowledgement reports (``delivered_rate_mbps``), else
    rate_mbps * [acknowledged]. It never dominates: it asks the body for the level and
    abstains.
    """

    tunable: ClassVar[tuple[str, ...]] = ("learning_rate", "epsilon", "power_cost_db")
    power_cost_db = Tunable(FiniteFloat)

    def __init__(
        self,
        learner: Learner | Mapping[str, Any] | Any,
        power_levels: int,
        name: str | None = None,
        *,
        power_cost_db: float = 0.5,
        sinr_floor_db: float = -30.0,
        silent_level: bool = True,
        rate_mbps: float | None = None,
        power_cost_mbps: float = 0.01,
        **kw: Any,
    ) -> None:
        super().__init__(learner, name, sinr_floor_db=sinr_floor_db, **kw)
        self.rate_mbps = rate_mbps
        self.power_cost_mbps = float(power_cost_mbps)
        low = 0 if silent_level else 1
        if self.learner.n_actions != power_levels + 1 - low:
            raise ValueError(
                f"{self.name}: the learner has {self.learner.n_actions} actions, power "
                f"levels {low}..{power_levels} need {power_levels + 1 - low}"
            )
        self.power_levels = int(power_levels)
        self.power_cost_db = power_cost_db
        self.lowest_level = low

    def active(self, percept: Percept, state: MindState) -> bool:
        """Every slot the robot transmits: the world's ``sends`` where it says (a link
        that streams every slot), else a queued message."""
        sends = percept.extras.get("sends")
        return bool(sends) if sends is not None else self.pending(percept) > 0

    def reward(self, before: Percept, after: Percept, state: MindState) -> float:
        assert self._last is not None
        level = self._last[1] + self.lowest_level
        if self.rate_mbps is not None:
            reported = after.extras.get("delivered_rate_mbps")
            if reported is not None:
                return reported - self.power_cost_mbps * level
            radio = after.radio
            sent = level > 0 and after.extras.get("transmitted", True)
            acknowledged = sent and radio is not None and radio.delivered
            return self.rate_mbps * acknowledged - self.power_cost_mbps * level
        sinr = self.slot_sinr(after) if level > 0 else self.sinr_floor_db
        return sinr - self.power_cost_db * level

    def proposal(self, action: int, percept: Percept, state: MindState) -> Proposal | None:
        level = action + self.lowest_level
        state.request(self, "power_level", level, f"{self.pending(percept)} message(s) to send")
        return None


class RadioMoveLearner(RadioLearningAgent):
    """Shared parts of the radio agents that choose a link move: nine actions (action 0,
    then the 8 steps) and a move's cost in dB (D_S) that their rewards take off."""

    tunable: ClassVar[tuple[str, ...]] = ("learning_rate", "epsilon", "move_cost_db")
    move_cost_db = Tunable(FiniteFloat)
    action_zero: ClassVar[str] = "stay"
    """What action 0 means, for the error message."""

    def __init__(
        self,
        learner: Learner | Mapping[str, Any] | Any,
        name: str | None = None,
        *,
        move_cost_db: float = 2.0,
        **kw: Any,
    ) -> None:
        super().__init__(learner, name, **kw)
        if self.learner.n_actions != len(Move):
            raise ValueError(
                f"{self.name}: the learner has {self.learner.n_actions} actions, "
                f"{self.action_zero} + 8 moves need {len(Move)}"
            )
        self.move_cost_db = move_cost_db


class LinkMobilityLearner(RadioMoveLearner):
    """Learns to stay or move (one of 8 steps) when the link fails a pending message.

    Active only when a message is pending and the last transmission failed; reward
    v = SINR - ``move_cost_db`` * [moved]. The mind's action still carries the power level
    the power agent asked for this cycle (if any).
    """

    action_zero: ClassVar[str] = "stay"

    def active(self, percept: Percept, state: MindState) -> bool:
        return self.pending(percept) > 0 and bool(percept.extras.get("last_tx_failed", False))

    def reward(self, before: Percept, after: Percept, state: MindState) -> float:
        moved = _moved(before, after)
        return self.slot_sinr(after) - self.move_cost_db * moved

    def proposal(self, action: int, percept: Percept, state: MindState) -> Proposal:
        reason = "last transmission failed"
        if percept.radio is not None:
            reason += f" at SINR {percept.radio.sinr_db:.1f} dB"
        return Proposal(reason=reason, action=Action(move=Move(action)))


class ReceiverMobilityLearner(RadioMoveLearner):
    """Robot B of Algorithm 1: every slot a transmission for the robot waits, it decides
    from what it receives whether to move (actions 1..8) or not (action 0).

    Observation: its reading [RSSI, SINR] of the latest transmission addressed to it.
    Reward v = SINR of the slot's transmission to it (the floor if none came) - D_S *
    [it moved]. Action 0 abstains, so the layers below steer (the robot goes on with its
    task). With ``reposition`` a move is a short repositioning step asked of the body
    (:meth:`MindState.request`, ``"reposition"``) beside whatever move the layers below
    choose, and it counts as made when the world says so (``extras["repositioned"]``);
    without, a move is a step that dominates the layers below. :attr:`chose_move` tells
    whether it chose a move this cycle (so a scenario can count the energy of the moves
    the learner chose).
    """

    action_zero: ClassVar[str] = "no move"

    def __init__(
        self,
        learner: Learner | Mapping[str, Any] | Any,
        name: str | None = None,
        *,
        reposition: bool = False,
        **kw: Any,
    ) -> None:
        super().__init__(learner, name, **kw)
        self.reposition = bool(reposition)
        self.chose_move = False

    def observation(self, percept: Percept, state: MindState) -> np.ndarray:
        reading = percept.extras.get("reception")
        if reading is None:
            return np.array([SILENT_RSSI_DBM, self.sinr_floor_db])
        return np.array([reading.rssi_dbm, max(reading.sinr_db, self.sinr_floor_db)])

    def active(self, percept: Percept, state: MindState) -> bool:
        return int(percept.extras.get("incoming", 0)) > 0

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        self.chose_move = False
        return super().propose(percept, state)

    def reward(self, before: Percept, after: Percept, state: MindState) -> float:
        assert self._last is not None
        reading = after.extras.get("reception")
        heard = bool(after.extras.get("heard", False)) and reading is not None
        sinr = max(reading.sinr_db, self.sinr_floor_db) if heard else self.sinr_floor_db
        if self.reposition:
            moved = self._last[1] != 0 and bool(after.extras.get("repositioned", False))
        else:
            moved = self._last[1] != 0 and _moved(before, after)
        return sinr - self.move_cost_db * moved

    def proposal(self, action: int, percept: Percept, state: MindState) -> Proposal | None:
        if action == 0:
            return None
        self.chose_move = True
        reading = percept.extras.get("reception")
        reason = "receiving"
        if reading is not None:
            reason += f" at SINR {reading.sinr_db:.1f} dB"
        if self.reposition:
            state.request(self, "reposition", Move(action), reason)
            return None
        return Proposal(reason=reason, action=Action(move=Move(action)))
