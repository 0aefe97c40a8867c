"""The shared BDI cycle: revise beliefs, generate options, filter by utility, choose.

Every BDI agent of a mind asks the same :class:`Deliberation` each cycle (it is made
once per cycle and kept in ``state.scratch``), so beliefs are revised once and each
option is planned once however many agents look at it. The option search is branch
and bound: options are tried best *upper bound* first (a straight path, see
:func:`~smca.deliberative.utility.upper_bound`) and A* is run only while an untried
option could still beat the best one found.

Commitment lives here too: the committed intention is valued along the rest of its
own path, and a new option replaces it only if it is better by ``switch_margin``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from smca.core import MindState, Percept
from smca.deliberative.beliefs import Beliefs, Cell, current_beliefs
from smca.deliberative.desires import EXPLORE, DesireChoice, choose_desire, desire_of
from smca.deliberative.intentions import current_intention
from smca.deliberative.parameters import BDIParameters
from smca.deliberative.planning import Planner, mind_planner
from smca.deliberative.utility import (
    Option,
    kind_value,
    path_risk,
    utility,
)


class Deliberation:
    """One cycle's BDI reasoning over the mind's beliefs.

    Attributes:
        beliefs: the mind's beliefs, revised with this cycle's percept.
        planner: the mind's A* planner.
        plans: how many A* searches this cycle ran (the cost of deliberating).
    """

    def __init__(self, percept: Percept, state: MindState, params: BDIParameters) -> None:
        self.state = state
        self.params = params
        self.beliefs: Beliefs = current_beliefs(percept, state)
        self.planner: Planner = mind_planner(state)
        self.plans = 0
        self._options: dict[tuple[str, Cell], Option | None] = {}
        self._best: dict[tuple[str, ...], Option | None] = {}
        self._choice: DesireChoice | None = None
        self._explore: Option | None | bool = False  # False: not searched yet

    # -- options -------------------------------------------------------------------
    def evaluate(self, kind: str, target: Cell) -> Option | None:
        """The option of going to the ``kind`` at ``target``, planned with A*."""
        key = (kind, target)
        if key not in self._options:
            self._options[key] = self._evaluate(kind, target)
        return self._options[key]

    def _evaluate(self, kind: str, target: Cell) -> Option | None:
        value = kind_value(kind, self.beliefs, self.params)
        if value <= 0 or target == self.beliefs.position:
            return None
        plan = self.planner.plan(self.beliefs, self.params, target)
        self.plans += 1
        if plan is None or plan.steps * self.params.step_energy >= self.beliefs.energy:
            return None
        risk = path_risk(plan.cells, target, self.beliefs, self.params)
        u = utility(value, plan.cost, risk, self.params)
        return Option(desire_of(kind), kind, target, plan.cells, value, plan.cost, risk, u)

    def committed(self, kinds: Sequence[str] | None = None) -> Option | None:
        """The committed intention's option valued now, if it still stands.

        ``None`` if there is no intention, it is exploration or not about ``kinds``, its
        target is gone, it is stale, or its target can no longer be reached. A path
        that is blocked or left is replaced by a fresh A* path to the same target.
        """
        intention = current_intention(self.state)
        if intention is None or intention.kind is None:
            return None
        if kinds is not None and intention.kind not in kinds:
            return None
        beliefs = self.beliefs
        if (
            intention.achieved(beliefs)
            or intention.gone(beliefs)
            or intention.stale(beliefs.cycle, self.params)
        ):
            return None
        if intention.path_problem(beliefs, self.params):
            return self.evaluate(intention.kind, intention.target)
        return intention.as_option(beliefs, self.params)

    def best(self, kinds: Sequence[str]) -> Option | None:
        """The best-utility reachable option among the known items of ``kinds``.

        The committed intention, if it is about one of ``kinds``, keeps its place
        unless another option beats it by ``switch_margin``.
        """
        kinds = tuple(kinds)
        if kinds not in self._best:
            self._best[kinds] = self._search(kinds)
        return self._best[kinds]

    def _search(self, kinds: tuple[str, ...]) -> Option | None:
        beliefs, params = self.beliefs, self.params
        sticky = self.committed(kinds)
        floor = sticky.utility + params.switch_margin if sticky is not None else -math.inf
        # upper_bound and chebyshev inline: this runs for every known item every cycle
        position, skip = beliefs.position, sticky.target if sticky is not None else None
        row, col, age_of = position[0], position[1], beliefs.age
        candidates = []
        for kind in kinds:
            value = kind_value(kind, beliefs, params)
            if value <= 0:
                continue
            for cell in beliefs.cells_of(kind):
                if cell == position or cell == skip:
                    continue
                distance = max(abs(cell[0] - row), abs(cell[1] - col))
                bound = value - params.path_cost * distance - params.age_risk * (age_of(cell) or 0)
                candidates.append((-bound, distance, cell, kind))
        candidates.sort()
        best: Option | None = None
        planned = 0
        for negative_bound, _, cell, kind in candidates:
            bound = -negative_bound
            bar = max(floor, best.utility if best is not None else -math.inf)
            if bound <= bar or planned >= params.max_evaluations:
                break
            fresh = (kind, cell) not in self._options
            option = self.evaluate(kind, cell)
            planned += int(fresh)
            if option is not None and option.utility > bar:
                best = option
        return best if best is not None else sticky

    # -- the dominant desire ---------------------------------------------------------
    @property
    def choice(self) -> DesireChoice:
        """The dominant desire this cycle and the option chosen for it."""
        if self._choice is None:
            self._choice = choose_desire(self.beliefs, self.best, self.params, self.explore)
        return self._choice

    # -- exploring -------------------------------------------------------------------
    def explore(self, desire: str) -> Option | None:
        """Where to look next, as an option serving ``desire`` (``kind`` None).

        A cell never seen next to a known open cell, worth ``explore_value`` times the
        share of a fresh view it would show (less along the world's edge), the best
        worth net of distance first (ties: the one most ahead of the heading). With the
        whole reachable map known, the cell seen longest ago (items respawn), worth
        nothing. ``None`` if nowhere is reachable.
        """
        if self._explore is False:
            self._explore = self._search_frontier()
        if self._explore is None:
            return None
        return replace(self._explore, desire=desire)

    def _search_frontier(self) -> Option | None:
        beliefs, params = self.beliefs, self.params
        grid = self.planner.grid(beliefs, params)
        top, left, bottom, right = grid.box
        open_, unknown = grid.open_, grid.unknown
        mask = unknown & _dilate(open_) if params.unknown_passable else open_ & _dilate(unknown)
        position = beliefs.position
        here = (position[0] - top, position[1] - left)
        mask[here] = False
        if mask.any():
            # worth: the share of a fresh view the target would show (less along the edge)
            r = max(beliefs.radius, 1)
            _, wide = beliefs.open_and_unknown(top - r, left - r, bottom + r, right + r)
            fresh = _box_sum(wide, r)[r:-r, r:-r] / float((2 * r + 1) * (r + 1))
            worth = params.explore_value * np.minimum(fresh, 1.0)
        else:  # all known: revisit the ground seen longest ago, worth nothing
            _, _, seen = beliefs.region(top, left, bottom, right)
            mask = open_ & (seen < beliefs.cycle)
            mask[here] = False
            if not mask.any():
                return None
            mask &= seen == seen[mask].min()
            worth = np.zeros(mask.shape)
        rows, cols = mask.nonzero()
        dr, dc = rows - here[0], cols - here[1]
        heading = beliefs.heading.offset
        ahead = (dr * heading[0] + dc * heading[1]) / np.maximum(np.hypot(dr, dc), 1.0)
        net = params.path_cost * np.maximum(np.abs(dr), np.abs(dc)) - worth[rows, cols]
        # cheapest net of worth first, then the most ahead; ties keep row-major order
        order = np.lexsort((-ahead, net))[: params.max_evaluations]
        for i, j in zip(rows[order].tolist(), cols[order].tolist(), strict=True):
            cell = (top + i, left + j)
            plan = self.planner.plan(beliefs, params, cell)
            self.plans += 1
            if plan is None or plan.steps == 0:
                continue
            value = float(worth[i, j])
            risk = path_risk(plan.cells, cell, beliefs, params)
            u = utility(value, plan.cost, risk, params)
            return Option(EXPLORE, None, cell, plan.cells, value, plan.cost, risk, u)
        return None


def _box_sum(mask: np.ndarray, r: int) -> np.ndarray:
    """How many True cells lie within Chebyshev distance ``r`` of each cell."""
    rows, cols = mask.shape
    padded = np.zeros((rows + 2 * r + 1, cols + 2 * r + 1), dtype=np.int32)
    padded[r + 1 : r + 1 + rows, r + 1 : r + 1 + cols] = mask
    table = padded.cumsum(0).cumsum(1)
    k = 2 * r + 1
    return (
        table[k : k + rows, k : k + cols]
        - table[:rows, k : k + cols]
        - table[k : k + rows, :cols]
        + table[:rows, :cols]
    )


def _dilate(mask: np.ndarray) -> np.ndarray:
    """Cells with a True cell among their 8 neighbours (or themselves)."""
    rows, cols = mask.shape
    padded = np.zeros((rows + 2, cols + 2), dtype=bool)
    padded[1:-1, 1:-1] = mask
    out = np.zeros_like(mask)
    for dr in (0, 1, 2):
        for dc in (0, 1, 2):
            out |= padded[dr : dr + rows, dc : dc + cols]
    return out


_KEY = "bdi_deliberation"


def deliberate(percept: Percept, state: MindState, params: BDIParameters) -> Deliberation:
    """This cycle's deliberation for ``params`` (made on first use, then shared)."""
    key = (_KEY, id(params))
    deliberation = state.scratch.get(key)
    if deliberation is None:
        deliberation = state.scratch[key] = Deliberation(percept, state, params)
    return deliberation
