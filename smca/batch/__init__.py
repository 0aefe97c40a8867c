"""Deciding for many robots at once, beside the reference cycle of :mod:`smca.core`.

A world hands its minds one :class:`PerceptBatch` per window radius; :class:`BatchMinds`
decides every row with the vectorised twins of the agents (:class:`BatchKernel`) and asks
the agents without one robot by robot, making exactly the moves, costs and random draws
of :meth:`smca.core.Mind.decide`. An agent written rows-first (:class:`RowsAgent`)
needs no twin; shadow mode (``BatchMinds(minds, shadow=True)``) checks the whole engine
against the reference as it runs.
"""

from smca.batch.contract import (
    BatchKernel,
    Slot,
    kernel_for,
    register_kernel,
    registered_kernels,
    twin_of,
)
from smca.batch.engine import BatchDecision, BatchMinds, BatchWarning, decide_batch
from smca.batch.percepts import PerceptBatch, RowPercept
from smca.batch.rows_agent import RowsAgent
from smca.batch.shadow import ShadowMismatch
from smca.batch.state import BatchState

__all__ = [
    "BatchDecision",
    "BatchKernel",
    "BatchMinds",
    "BatchState",
    "BatchWarning",
    "PerceptBatch",
    "RowPercept",
    "RowsAgent",
    "ShadowMismatch",
    "Slot",
    "decide_batch",
    "kernel_for",
    "register_kernel",
    "registered_kernels",
    "twin_of",
]
