"""The minds of one group as a batch decision reads them: each member's agents by
position, its state and its generator."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from smca.batch.state import Generators
from smca.core.agent import Agent, MindState
from smca.core.mind import Mind


class Members:
    """The minds of a group (member ``i`` is ``minds[i]``), their agents numbered bottom
    layer first, and what :meth:`refresh` reads again: their states and generators."""

    def __init__(self, minds: Sequence[Mind]) -> None:
        self.minds = list(minds)
        self.agents = [[a for layer in m.layers for a in layer] for m in self.minds]
        """Per member, its agents by position."""
        self.order = np.arange(len(self.minds))
        self._columns: dict[int, list[Agent]] = {}
        self.dirty: set[int] = set()
        """Members whose agents' parameters a proposal changed during a decision."""
        self.refresh()

    def __len__(self) -> int:
        return len(self.minds)

    def refresh(self) -> None:
        """Read every member's state and generator again (a hook may have reset a mind)."""
        self.states: list[MindState] = [mind.state for mind in self.minds]
        self.generators = Generators([state.rng for state in self.states])

    def column(self, position: int) -> list[Agent]:
        """The agent at ``position`` of every member."""
        column = self._columns.get(position)
        if column is None:
            column = self._columns[position] = [agents[position] for agents in self.agents]
        return column
