"""smca: the Society of Mind Cognitive Architecture.

Six layers of small agents (reflexive, reactive, deliberative, learning, metacontrol,
metacognition) composed into minds by the Additive Dominating Structure. The
architecture knows no world: it speaks through :class:`smca.core.Percept` and
:class:`smca.core.Action`.
"""

__version__ = "0.1.0"
