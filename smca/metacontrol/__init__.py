"""The metacontrol layer: affect norms (hunger, illness, boredom) that pick which BDI agent
or learner controls the robot.

Extension points: :class:`MetacontrolAgent` (another way to pick the controller) and
:class:`AffectNorms` (its thresholds); :func:`standard_agents` is the standard layer.
"""

from smca.core import Agent
from smca.metacontrol.affect import Affect
from smca.metacontrol.norms import AffectNorms, MetacontrolAgent, metacontrol_agents


def standard_agents(has_learner: bool = True) -> list[Agent]:
    """A fresh standard metacontrol layer (handing control to the learner by default)."""
    return metacontrol_agents(has_learner)


__all__ = [
    "Affect",
    "AffectNorms",
    "MetacontrolAgent",
    "metacontrol_agents",
    "standard_agents",
]
