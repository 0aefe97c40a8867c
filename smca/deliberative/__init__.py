"""The deliberative (BDI) layer: beliefs, desires and intentions over a remembered map.

Beliefs remember what was seen in world coordinates; energy thresholds choose the
dominant desire (cure, eat, collect, explore); the artificial-economics utility
``value - path_cost * path_length - risk`` filters the options; A* over the believed
map plans the route; and each step is carried out by the lower layers: the reactive
seeker when the target is in view, a reflexive mover along the A* path otherwise.

Extension points: :class:`DeliberativeAgent` (a desire of one's own) and
:class:`BDICollect` (collect named kinds), with :class:`BDIParameters` shared by the
layer; :func:`standard_agents` is the standard layer.
"""

from smca.core import Agent
from smca.deliberative.agents import (
    BDICollect,
    BDICollectCrystal,
    BDICollectGoldenOre,
    BDICollectOre,
    BDICure,
    BDIEat,
    BDIExplore,
    DeliberativeAgent,
    deliberative_agents,
)
from smca.deliberative.beliefs import Beliefs
from smca.deliberative.deliberation import Deliberation
from smca.deliberative.desires import DesireChoice
from smca.deliberative.parameters import BDIParameters


def standard_agents(params: BDIParameters | None = None) -> list[Agent]:
    """A fresh standard deliberative layer in priority order, sharing ``params``."""
    return deliberative_agents(params)


__all__ = [
    "BDICollect",
    "BDICollectCrystal",
    "BDICollectGoldenOre",
    "BDICollectOre",
    "BDICure",
    "BDIEat",
    "BDIExplore",
    "BDIParameters",
    "Beliefs",
    "Deliberation",
    "DeliberativeAgent",
    "DesireChoice",
    "deliberative_agents",
    "standard_agents",
]
