"""The parts of a cycle that are the same array work for the robots of one world and for
those of a stack of worlds (:class:`~fungus_world.classic.stack.WorldStack`): feeding the
robots that entered an item's cell, and charging every robot's energy."""

from __future__ import annotations

import numpy as np

from fungus_world.classic import placement
from smca.core.action import MOVES


class RobotSteps:
    """Steps over arrays indexed by robot (``_energy``, ``_diseased``, ``_flat``, ``_pos``,
    ``_heading``) and a flat padded grid (``_cells_flat``, ``_width`` wide, ``_pad``
    around), with ``table``, ``config``, ``n_robots`` and ``_recorder``."""

    def _step_inputs(
        self, moves: np.ndarray, decision_cost: np.ndarray | None, no_cost: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """A step's move codes and decision costs as arrays over the robots, checked
        (``no_cost``: the zeros to use when no cost is given)."""
        n = self.n_robots
        moves = np.asarray(moves, dtype=np.int64)
        cost = no_cost if decision_cost is None else np.asarray(decision_cost, dtype=float)
        if moves.shape != (n,) or cost.shape != (n,):
            raise ValueError(f"moves and decision_cost need shape ({n},)")
        # As unsigned, a negative code is huge: one reduction checks both ends.
        if moves.view(np.uint64).max() >= len(MOVES):
            raise ValueError("move codes must lie in 0..8")
        if not (cost.min() >= 0.0 and cost.max() < np.inf):  # NaN fails the first test
            raise ValueError("decision costs must be finite and >= 0")
        return moves, cost

    def _settle(
        self,
        movers: np.ndarray,
        cells: np.ndarray,
        moves: np.ndarray,
        living: np.ndarray,
        everyone: bool,
    ) -> None:
        """Put the movers on their new flat ``cells`` of their own grid (position too) and
        turn every living robot that chose a move to face it, moved or blocked."""
        if movers.size:
            self._flat[movers] = cells
            row, col = np.divmod(cells, self._width)
            self._pos[movers, 0] = row - self._pad
            self._pos[movers, 1] = col - self._pad
        turned = moves != 0
        if everyone:
            np.copyto(self._heading, moves, where=turned)
        else:
            self._heading[living[turned]] = moves[turned]

    def _consume(self, movers: np.ndarray, new: np.ndarray) -> np.ndarray:
        """Apply the effect of each entered cell and empty it; returns, per robot, the code
        of the item it took (0 for none)."""
        table = self.table
        entered = np.zeros(self.n_robots, dtype=np.int8)
        codes = self._cells_flat[new]
        take = table.consumable[codes]
        if not np.count_nonzero(take):
            return entered
        got, got_codes, where = movers[take], codes[take], new[take]
        self._energy[got] = np.minimum(
            self._energy[got] + table.energy_delta[got_codes], self.config.energy_cap
        )
        sick, cured = table.diseases[got_codes], table.cures[got_codes]
        self._diseased[got] = (self._diseased[got] | sick) & ~cured
        self._cells_flat[where] = placement.EMPTY_CODE
        self._recorder.entered(got, got_codes)
        entered[got] = got_codes
        return entered

    def _burn(
        self,
        tried: np.ndarray,
        cost: np.ndarray,
        living: np.ndarray,
        everyone: bool,
        was_alive: np.ndarray,
    ) -> np.ndarray:
        """Charge the living robots' metabolism, moves, disease and (when the config says
        so) decisions; returns the robots that died of it."""
        cfg = self.config
        burn = cfg.base_cost + cfg.move_cost * tried
        if cfg.disease_cost:
            burn += cfg.disease_cost * self._diseased
        if cfg.charge_decision_cost:
            burn += cost
        if everyone:
            self._energy -= burn
        else:
            self._energy[living] -= burn[living]
        return was_alive & (self._energy <= 0)
