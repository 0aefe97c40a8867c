"""Minds for robots with a radio, in the link and in the field: the lower layers a
scenario gives, and a learning layer whose agents choose the transmit power (the robot as
sender, robot A of Algorithm 1) and a link move (the robot as receiver, robot B).

One factory builds them in both scenarios, so what drives the learning layer is a config
value there and here: a learner kind (``madqrl``, ``qlearning``, ``qlearning-compact``,
each robot's learner config from :mod:`fungus_world.radio_learning`) or ``uniform``
(random choices at the same moments, the no-learning control). Without a chooser the mind
has no learning layer: the world's default power (full power), no link moves.

MADQRL-SMCA is such a mind whose learning layer holds MADQRL learners; Q-Learning-SMCA the
same mind with tables.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from fungus_world.radio_learning import LEARNER_KINDS
from smca.core import Layer, Mind
from smca.learning import make_learner
from smca.learning.protocol import Learner
from smca.learning.radio_agents import (
    LinkMobilityLearner,
    ReceiverMobilityLearner,
    TransmitPowerLearner,
)
from smca.learning.uniform import UniformChoice

CHOOSERS: tuple[str, ...] = (*LEARNER_KINDS, "uniform")
"""What drives the learning layer: a learner kind, or uniform random choices."""

MOVE_ACTIONS = 9
"""A mobility agent's actions: action 0 (stay, or let the lower layers steer), 8 moves."""

ConfigOf = Callable[[str, int, int], Any]
"""(role, actions, seed) -> the learner config of the robot in that role."""


@dataclass(frozen=True)
class PowerRole:
    """What a robot's power agent needs to know of its radio and its utility."""

    power_levels: int
    silent_level: bool = False
    utility: Literal["sinr", "rate"] = "rate"
    power_cost_db: float = 0.1
    power_cost_mbps: float = 0.01
    link_rate_mbps: float = 3.0
    sinr_floor_db: float = -30.0

    @property
    def actions(self) -> int:
        return self.power_levels + int(self.silent_level)


@dataclass(frozen=True)
class MobilityRole:
    """Who moves for the link: the receiver every slot a message waits for it (robot B of
    Algorithm 1), with a move of its own (``"receiver"``) or a repositioning step asked
    of the body beside the lower layers' move (``"reposition"``), or the sender after its
    own failed transmission; and a move's cost."""

    who: Literal["receiver", "reposition", "sender"] = "receiver"
    move_cost_db: float = 10.0
    sinr_floor_db: float = -30.0


def radio_chooser(
    chooser: str,
    config_of: ConfigOf,
    role: str,
    n_actions: int,
    seed: int,
    rng: np.random.Generator | None = None,
) -> Learner:
    """What drives one radio agent: the learner of kind ``chooser`` built from
    ``config_of``, or a :class:`UniformChoice` (drawing from ``rng`` when given)."""
    if chooser not in CHOOSERS:
        raise ValueError(f"unknown learner kind {chooser!r}; use one of {', '.join(CHOOSERS)}")
    if chooser == "uniform":
        return UniformChoice(n_actions, seed, rng=rng)
    return make_learner(config_of(role, n_actions, seed))


def radio_mind(
    lower: Sequence[Layer],
    chooser: str | None,
    config_of: ConfigOf,
    *,
    power: PowerRole | None = None,
    mobility: MobilityRole | None = None,
    seeds: tuple[int, int] = (0, 0),
    mind_seed: int | np.random.SeedSequence | None = 0,
    name: str | None = None,
    uniform_rng: np.random.Generator | None = None,
    record_trace: bool = False,
) -> Mind:
    """A radio robot's mind: the ``lower`` layers and, with a ``chooser``, a learning layer
    of a power agent (if ``power``) and a mobility agent (if ``mobility``).

    Args:
        lower: the layers below learning, bottom up (the reflexive one first).
        chooser: a learner kind or "uniform" (see :data:`CHOOSERS`); None: no learning.
        config_of: (role, actions, seed) -> the robot's learner config for that role.
        seeds: the power learner's and the mobility learner's seeds.
        uniform_rng: one generator for the uniform choosers of this mind (else each is
            seeded from ``seeds``).
    """
    layers = list(lower)
    if chooser is not None:
        agents = []
        if power is not None:
            learner = radio_chooser(
                chooser, config_of, "transmitter", power.actions, seeds[0], uniform_rng
            )
            agents.append(
                TransmitPowerLearner(
                    learner,
                    power.power_levels,
                    power_cost_db=power.power_cost_db,
                    sinr_floor_db=power.sinr_floor_db,
                    silent_level=power.silent_level,
                    rate_mbps=power.link_rate_mbps if power.utility == "rate" else None,
                    power_cost_mbps=power.power_cost_mbps,
                )
            )
        if mobility is not None:
            learner = radio_chooser(
                chooser, config_of, "receiver", MOVE_ACTIONS, seeds[1], uniform_rng
            )
            if mobility.who == "sender":
                mover = LinkMobilityLearner(
                    learner,
                    move_cost_db=mobility.move_cost_db,
                    sinr_floor_db=mobility.sinr_floor_db,
                )
            else:
                mover = ReceiverMobilityLearner(
                    learner,
                    move_cost_db=mobility.move_cost_db,
                    sinr_floor_db=mobility.sinr_floor_db,
                    reposition=mobility.who == "reposition",
                )
            agents.append(mover)
        if agents:
            layers.append(Layer("learning", agents))
    return Mind(layers, name=name, seed=mind_seed, record_trace=record_trace)


def learning_agents(mind: Mind) -> list[Any]:
    """The mind's radio learning agents (power first), empty without a learning layer."""
    if "learning" not in mind.levels:
        return []
    return list(mind.layer("learning").agents)
