"""Minds for field robots: reflexive + reactive task agents (+ the radio learning layer).

Reactive layer, in priority order:

- :class:`Recharge`: when the battery is low, head for a charger (the nearest visible one,
  else the one the robot knows of) and stay on it until the battery is nearly full;
- :class:`WorkCell`: on a cell ready for the robot's task, stay and work it;
- :class:`SeekTask`: steer to the nearest visible ready cell, else head for the nearest
  one the robot knows of (``extras["nearest_task"]``); with none known it abstains and the
  reflexive layer wanders.

Levels: ``"reactive"`` (fixed power, no learning) and ``"learning"`` (adds the
:class:`~smca.learning.radio_agents.TransmitPowerLearner` and
:class:`~smca.learning.radio_agents.LinkMobilityLearner`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from fungus_world.link.config import default_learner_config
from smca.core import Layer, Mind, MindState, Move, Percept, Proposal
from smca.learning.radio_agents import LinkMobilityLearner, TransmitPowerLearner
from smca.reactive import ReactiveAgent, SeekKind
from smca.reflexive import reflexive_agents

MIND_LEVELS: tuple[str, ...] = ("reactive", "learning")


def _head(offset: tuple[int, int] | None) -> Move | None:
    if offset is None or offset == (0, 0):
        return None
    return Move.from_offset(*offset)


class Recharge(SeekKind):
    """Goes to a charger when the battery falls to ``low_battery`` of capacity and stays
    there until it is back to ``resume_battery``."""

    kinds = ("charger",)
    tunable: ClassVar[tuple[str, ...]] = ("low_battery", "resume_battery")

    def __init__(
        self,
        name: str | None = None,
        *,
        low_battery: float = 0.3,
        resume_battery: float = 0.95,
        **kw: Any,
    ) -> None:
        super().__init__(name, avoid=(), **kw)
        self.low_battery = low_battery
        self.resume_battery = resume_battery

    def wants(self, percept: Percept, state: MindState) -> bool:
        charging = state.memory.get(self.name, False)
        level = percept.energy_fraction
        charging = level < self.resume_battery if charging else level <= self.low_battery
        state.memory[self.name] = charging
        return charging

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        if not state.delegated and not self.wants(percept, state):
            return None
        if percept.extras.get("on_charger", False):
            return Proposal.act(Move.STAY, f"charging at {percept.energy_fraction:.0%}")
        proposal = super().propose(percept, state)
        if proposal is not None:
            return proposal
        move = _head(percept.extras.get("nearest_charger"))
        if move is None:
            return None
        return Proposal.act(move, "battery low: heading for the known charger")


class WorkCell(ReactiveAgent):
    """Stays on a cell that is ready for the robot's task, so the world works it."""

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        if percept.kind_at(0, 0) != "task":
            return None
        return Proposal.act(Move.STAY, "working this cell")


class SeekTask(SeekKind):
    """Steers to the nearest cell ready for the robot's task: a visible one by the
    shortest path, else the nearest one it knows of in a straight line."""

    kinds = ("task",)

    def __init__(self, name: str | None = None, **kw: Any) -> None:
        super().__init__(name, avoid=(), **kw)

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        proposal = super().propose(percept, state)
        if proposal is not None:
            return proposal
        move = _head(percept.extras.get("nearest_task"))
        if move is None:
            return None
        return Proposal.act(move, "heading for a known ready cell")


def field_reactive_agents(
    low_battery: float = 0.3, resume_battery: float = 0.95
) -> list[ReactiveAgent]:
    """The field's reactive society, in priority order."""
    return [
        Recharge(low_battery=low_battery, resume_battery=resume_battery),
        WorkCell(),
        SeekTask(),
    ]


def field_mind(
    level: str = "learning",
    learner_kind: str = "madqrl",
    seed: int | np.random.SeedSequence | None = 0,
    *,
    power_levels: int = 10,
    power_cost_db: float = 0.5,
    move_cost_db: float = 2.0,
    sinr_floor_db: float = -30.0,
    low_battery: float = 0.3,
    resume_battery: float = 0.95,
    learner_overrides: Mapping[str, Mapping[str, Any]] | None = None,
    record_trace: bool = False,
) -> Mind:
    """A field robot's mind.

    Args:
        level: "reactive" (reflexive + reactive; it sends at the world's default power
            level) or "learning" (+ transmit-power and link-mobility learners; cycles with
            nothing to send also leave the level to the world).
        learner_kind: "qlearning" or "madqrl" (both learners).
        seed: seeds the mind's generator and its learners.
        power_levels: L of the world's radio.
        power_cost_db, move_cost_db: D_U and D_S of the learners' utilities.
        learner_overrides: ``{"power": {...}, "mobility": {...}}`` changes to
            :func:`~fungus_world.link.config.default_learner_config`.
    """
    if level not in MIND_LEVELS:
        raise ValueError(f"unknown field mind level {level!r}; use one of {', '.join(MIND_LEVELS)}")
    sequence = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    mind_seq, power_seq, mobility_seq = sequence.spawn(3)
    layers = [
        Layer("reflexive", reflexive_agents()),
        Layer("reactive", field_reactive_agents(low_battery, resume_battery)),
    ]
    if level == "learning":
        overrides = dict(learner_overrides or {})
        power = default_learner_config(
            learner_kind,
            power_levels + 1,
            int(power_seq.generate_state(1)[0]),
            **dict(overrides.get("power", {})),
        )
        mobility = default_learner_config(
            learner_kind,
            len(Move),
            int(mobility_seq.generate_state(1)[0]),
            **dict(overrides.get("mobility", {})),
        )
        layers.append(
            Layer(
                "learning",
                [
                    TransmitPowerLearner(
                        power,
                        power_levels,
                        power_cost_db=power_cost_db,
                        sinr_floor_db=sinr_floor_db,
                    ),
                    LinkMobilityLearner(
                        mobility, move_cost_db=move_cost_db, sinr_floor_db=sinr_floor_db
                    ),
                ],
            )
        )
    return Mind(layers, name=f"field-{level}", seed=mind_seq, record_trace=record_trace)
