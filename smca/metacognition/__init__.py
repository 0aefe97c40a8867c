"""The metacognition layer: a monitor over the lower layers and the three SMCA strategies,
metacomprehension (remedial action), metamanagement (self-tuning) and schema training
(K-lines of what worked where).

Extension points: :class:`MetacognitiveAgent` (a strategy of one's own, reading the
:class:`Monitor`'s :class:`MonitorReport`); :func:`standard_agents` is the standard layer.
"""

from smca.core import Agent
from smca.metacognition.metacomprehension import Metacomprehension
from smca.metacognition.metamanagement import Metamanagement
from smca.metacognition.monitor import MetacognitiveAgent, Monitor, MonitorReport
from smca.metacognition.schema import SchemaTraining


def metacognition_agents() -> list[Agent]:
    """The standard metacognition layer: monitor first, then the three strategies."""
    return [Monitor(), Metacomprehension(), Metamanagement(), SchemaTraining()]


def standard_agents() -> list[Agent]:
    """A fresh standard metacognition layer: monitor first, then the three strategies."""
    return metacognition_agents()


__all__ = [
    "MetacognitiveAgent",
    "Metacomprehension",
    "Metamanagement",
    "Monitor",
    "MonitorReport",
    "SchemaTraining",
    "metacognition_agents",
    "standard_agents",
]
