"""Experiment sweeps: many (config, seed) runs, recorded as they finish, resumable, summarised.

Names load on first use, so importing the package (as every worker process does) pulls in
neither numpy, rich, torch nor Ray.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

_EXPORTS = {
    "RunSpec": "smca_experiments.specs",
    "make_specs": "smca_experiments.specs",
    "spawn_seeds": "smca_experiments.specs",
    "load_records": "smca_experiments.records",
    "CorruptRecordsError": "smca_experiments.records",
    "run_sweep": "smca_experiments.runner",
    "SweepError": "smca_experiments.runner",
    "Interval": "smca_experiments.stats",
    "mean_ci": "smca_experiments.stats",
    "t_quantile": "smca_experiments.stats",
}

__all__ = [
    "CorruptRecordsError",
    "Interval",
    "RunSpec",
    "SweepError",
    "load_records",
    "make_specs",
    "mean_ci",
    "run_sweep",
    "spawn_seeds",
    "t_quantile",
]

if TYPE_CHECKING:
    from smca_experiments.records import CorruptRecordsError, load_records
    from smca_experiments.runner import SweepError, run_sweep
    from smca_experiments.specs import RunSpec, make_specs, spawn_seeds
    from smca_experiments.stats import Interval, mean_ci, t_quantile


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'experiments' has no attribute {name!r}")
    return getattr(import_module(module), name)
