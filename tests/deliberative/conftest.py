"""Shared builders for the deliberative tests: a BDI mind and drawn percepts."""

from __future__ import annotations

import pytest

from smca.core import Layer, Mind
from smca.deliberative import BDIParameters, deliberative_agents
from smca.reactive import reactive_agents
from smca.reflexive import reflexive_agents


def make_bdi_mind(seed: int = 0, params: BDIParameters | None = None, **kw) -> Mind:
    """reflexive + reactive + deliberative, built by hand (not via smca.minds)."""
    return Mind(
        [
            Layer("reflexive", reflexive_agents()),
            Layer("reactive", reactive_agents()),
            Layer("deliberative", deliberative_agents(params)),
        ],
        seed=seed,
        record_trace=True,
        **kw,
    )


@pytest.fixture
def bdi_mind():
    return make_bdi_mind


def open_window(size: int = 7, **cells) -> list[str]:
    """An open ``size`` x ``size`` window with ``char=(row, col)`` or a list of cells."""
    grid = [["."] * size for _ in range(size)]
    grid[size // 2][size // 2] = "@"
    for char, where in cells.items():
        for r, c in where if isinstance(where, list) else [where]:
            grid[r][c] = char
    return ["".join(row) for row in grid]


@pytest.fixture
def window():
    return open_window
