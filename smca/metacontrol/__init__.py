"""The metacontrol layer: affect norms (hunger, illness, boredom) that pick which BDI agent
or learner controls the robot."""

from smca.metacontrol.affect import AFFECT_KEY, Affect, current_affect, update_affect
from smca.metacontrol.norms import AffectNorms, MetacontrolAgent, metacontrol_agents

__all__ = [
    "AFFECT_KEY",
    "Affect",
    "AffectNorms",
    "MetacontrolAgent",
    "current_affect",
    "metacontrol_agents",
    "update_affect",
]
