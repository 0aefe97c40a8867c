"""The paper experiment's defaults per scenario, in a module the command line's help can
read without loading the scenarios (and torch with them)."""

from __future__ import annotations

DEFAULT_SEEDS: dict[str, int] = {"link": 7, "field": 6}
"""Seeds of a scenario's default run, sized so that it takes at most 10 minutes on 2 cores
(every arm on every seed; the link's MADQRL runs cost about 72 CPU seconds each; in the
field, where 12 learners decide every slot, about 100, and a seed's six arms about 180)."""

DEFAULT_SLOTS: dict[str, int] = {"link": 100, "field": 30}
"""Slots per iteration (T): the link's is its config's default, the field's is the
experiment's field (``PAPER_FIELD``); a test holds both to the configs."""

QUICK_SEEDS = 2
"""Seeds of a ``--quick`` run unless given."""
