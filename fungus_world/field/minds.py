"""Minds for field robots: reflexive, reactive, deliberative (BDI) and learning layers.

Reactive layer, in priority order:

- :class:`Recharge`: when the battery is low, head for a charger (the nearest visible one,
  else the one the robot knows of) and stay on it until the battery is nearly full;
- :class:`WorkCell`: on a cell ready for the robot's task, stay and work it;
- :class:`SeekTask`: steer to the nearest visible ready cell, else head for the nearest
  one the robot knows of (``extras["nearest_task"]``); with none known it abstains and the
  reflexive layer wanders.

Deliberative layer: :mod:`fungus_world.field.deliberative` (recharge and work desires,
committed target cells). Learning layer: built by :func:`fungus_world.radio_minds.radio_mind`,
the factory the link's robots come from too: the
:class:`~smca.learning.radio_agents.TransmitPowerLearner` (the robot as sender) and the
:class:`~smca.learning.radio_agents.ReceiverMobilityLearner` (the robot as receiver,
robot B of Algorithm 1) or, with ``mobility="sender"``, the
:class:`~smca.learning.radio_agents.LinkMobilityLearner`.

Levels: ``"reactive"`` and ``"deliberative"`` send at the world's default power (full
power) and never move for the link; ``"learning"`` adds the learning layer (on the BDI
layer when ``FieldMinds.deliberative``, as Fig. 1).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from fungus_world.field.deliberative import field_deliberative_agents
from fungus_world.field.mindconfig import FieldMinds
from fungus_world.radio_minds import CHOOSERS, MobilityRole, PowerRole, radio_mind
from smca.core import Layer, Mind, MindState, Move, Percept, Proposal
from smca.reactive import ReactiveAgent, SeekKind
from smca.reflexive import reflexive_agents

MIND_LEVELS: tuple[str, ...] = ("reactive", "deliberative", "learning")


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
    minds: FieldMinds | None = None,
    power_levels: int = 50,
    sinr_floor_db: float = -30.0,
    move_energy_per_cell_j: float = 0.0,
    link_rate_mbps: float = 3.0,
    learner_overrides: Mapping[str, Mapping[str, Any]] | None = None,
    record_trace: bool = False,
) -> Mind:
    """A field robot's mind.

    Args:
        level: "reactive", "deliberative" (both: the world's default power, no link
            moves) or "learning" (+ the power and mobility learners).
        learner_kind: what drives the learning layer: "madqrl", "qlearning",
            "qlearning-compact" or "uniform" (random choices at the same moments).
        seed: seeds the mind's generator and its learners.
        minds: the settings (layers, D_U, D_S, battery rules, learners); default
            :class:`FieldMinds` (the paper preset). D_S and D_U' left to their formulas
            (None) are those of the default field; a runner passes
            :attr:`FieldConfig.resolved_minds`.
        power_levels: L of the world's radio.
        move_energy_per_cell_j: what a one-cell move costs, for the BDI layer's battery
            reserve.
        link_rate_mbps: the radio's bit rate, for the power learner's 'rate' utility.
        learner_overrides: ``{"power": {...}, "mobility": {...}}`` fields of the learner
            configs to change.
    """
    if level not in MIND_LEVELS:
        raise ValueError(f"unknown field mind level {level!r}; use one of {', '.join(MIND_LEVELS)}")
    if learner_kind not in CHOOSERS:
        raise ValueError(f"unknown learner kind {learner_kind!r}; use one of {', '.join(CHOOSERS)}")
    m = minds if minds is not None else FieldMinds()
    if m.move_cost_db is None or m.power_cost_mbps is None:  # the default field's energies
        from fungus_world.field.config import FieldConfig

        m = FieldConfig(minds=m).resolved_minds
    sequence = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    mind_seq, power_seq, mobility_seq = sequence.spawn(3)
    layers = [
        Layer("reflexive", reflexive_agents()),
        Layer("reactive", field_reactive_agents(m.low_battery, m.resume_battery)),
    ]
    if level == "deliberative" or (level == "learning" and m.deliberative):
        bdi = field_deliberative_agents(
            path_cost=m.bdi.path_cost,
            switch_margin=m.bdi.switch_margin,
            reserve_fraction=m.bdi.reserve_fraction,
            wait_when_idle=m.bdi.wait_when_idle,
            low_battery=m.low_battery,
            resume_battery=m.resume_battery,
            move_energy_per_cell_j=move_energy_per_cell_j,
        )
        layers.append(Layer("deliberative", bdi))
    name = f"field-{level}" if level != "learning" else f"field-{learner_kind}"
    if level != "learning":
        return Mind(layers, name=name, seed=mind_seq, record_trace=record_trace)
    overrides = dict(learner_overrides or {})

    def config_of(role: str, n_actions: int, seed: int) -> Any:
        config = m.learning.learner_config(learner_kind, role, n_actions, seed)
        extra = dict(overrides.get("power" if role == "transmitter" else "mobility", {}))
        if extra:
            config = type(config).model_validate({**config.model_dump(), **extra})
        return config

    return radio_mind(
        layers,
        learner_kind,
        config_of,
        power=PowerRole(
            power_levels,
            silent_level=m.silent_level,
            utility=m.transmitter_utility,
            power_cost_db=m.power_cost_db,
            power_cost_mbps=m.power_cost_mbps,
            link_rate_mbps=link_rate_mbps,
            sinr_floor_db=sinr_floor_db,
        ),
        mobility=None
        if m.mobility == "none"
        else MobilityRole(m.mobility, m.move_cost_db, sinr_floor_db),
        seeds=(int(power_seq.generate_state(1)[0]), int(mobility_seq.generate_state(1)[0])),
        mind_seed=mind_seq,
        name=name,
        record_trace=record_trace,
    )
