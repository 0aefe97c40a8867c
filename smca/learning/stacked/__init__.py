"""Learners of many seeds stepped as one computation, each seed equal to its own learner.

:class:`StackedMADQRL` holds S MADQRL networks as stacked weights (one batched forward
and backward per SGD step for all of them); :class:`StackedTabularQ` holds S Q-tables as
one array. Both read any seed out as an ordinary learner. The torch-based names load on
first use, so the tables never import torch.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from smca.learning.stacked.tabular import StackedTabularQ

if TYPE_CHECKING:
    from smca.learning.stacked.madqrl import StackedMADQRL

_ON_FIRST_USE = {"StackedMADQRL": "smca.learning.stacked.madqrl"}


def __getattr__(name: str) -> Any:
    module = _ON_FIRST_USE.get(name)
    if module is None:
        raise AttributeError(f"module 'smca.learning.stacked' has no attribute {name!r}")
    return getattr(import_module(module), name)


__all__ = ["StackedMADQRL", "StackedTabularQ"]
