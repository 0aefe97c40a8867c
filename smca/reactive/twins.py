"""The reactive agents' batch twins: avoid harm and seek the nearest target, for many
robots at once (see :mod:`smca.batch`).

The per-robot :class:`~smca.reactive.pathing.PathMap` is a breadth-first search whose
first move to a cell is the first move of the first-found path. Unrolled, that is the
lexicographically smallest list of compass steps among the shortest paths, so the first
move to a cell at distance s is the smallest direction d whose neighbour starts some
shortest path to it. :func:`path_layers` grows all eight "paths starting with d" sets at
once as bit planes, one distance layer at a time, over every robot's window together;
:func:`first_hits` and :func:`first_move` then pick, like ``PathMap.nearest``, the
closest target, the first kind in the agent's order, then the first cell in row-major
order.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass

import numpy as np

from smca.batch.contract import Notes, Slot, twin_of
from smca.batch.state import BatchState
from smca.reactive.seek import AvoidHarm, SeekKind
from smca.reflexive.twins import WindowBits, WindowKernel, spread


@dataclass(frozen=True)
class PathLayers:
    """Breadth-first layers of every robot's window for one set of impassable kinds.

    ``layers[s]`` (m,) are the cells at distance s + 1; ``first[s]`` (m, 8) splits them
    by the first move (compass order) of their earliest-found shortest path.
    """

    layers: np.ndarray
    first: np.ndarray


def path_layers(
    bits: WindowBits,
    avoid: frozenset[int],
    rows: np.ndarray | None = None,
    until: np.ndarray | None = None,
) -> PathLayers:
    """The twin of ``PathMap.build`` for ``rows`` (all rows by default), in that order:
    cells of ``avoid`` codes, blocks and robots are impassable; the robot's own cell is
    never entered again. With ``until`` (one word per row) the search stops once every
    passable cell of it has been reached; farther layers are not asked for (in a batch
    of :data:`_DROP_ROWS` rows or more, each row's may be left empty once its own are
    reached)."""
    geo = bits.geometry
    stop = bits.stop if rows is None else bits.stop[rows]
    passable = ~(stop | bits.union(sorted(avoid), rows)) & geo.full & ~geo.centre
    # Column 0: the layer; columns 1-8: the layer split by first move. One spread grows all.
    grown = passable[:, None] & geo.seeds
    unvisited = passable & ~geo.near
    if until is not None and len(grown) >= _DROP_ROWS:
        return _layers_until(grown, unvisited, until)
    found = []
    while np.count_nonzero(grown[:, 0]):
        found.append(grown)
        if until is not None and not np.count_nonzero(until & unvisited):
            break
        grown = spread(grown)
        layer = grown[:, 0] & unvisited
        unvisited ^= layer
        grown &= layer[:, None]
    if found:  # concatenate and reshape: np.stack's own bookkeeping costs more at this size
        stacked = np.concatenate(found).reshape(len(found), *found[0].shape)
    else:
        stacked = np.zeros((0, len(passable), 9), dtype=np.uint64)
    return PathLayers(stacked[:, :, 0], stacked[:, :, 1:])


_DROP_ROWS = 128
"""Rows from which a search with ``until`` drops the rows that are done: below it, the
calls that find them cost more than searching on with them."""


def _layers_until(grown: np.ndarray, unvisited: np.ndarray, until: np.ndarray) -> PathLayers:
    """:func:`path_layers`' search with ``until``, the rows that have reached every
    passable cell of their ``until`` word or run out of cells dropped as they add up:
    the rows of a big batch (the robots of many worlds) mostly find their targets in a
    layer or two, and the one that searches its whole window no longer takes every
    row's search along."""
    m = len(grown)
    found: list[tuple[np.ndarray | None, np.ndarray]] = []
    at: np.ndarray | None = None  # the rows still searching (None: all)
    while np.count_nonzero(grown[:, 0]):
        found.append((at, grown))
        going = (until & unvisited) != 0
        going &= grown[:, 0] != 0
        count = np.count_nonzero(going)
        if count == 0:
            break
        if 4 * count < 3 * going.size:  # a quarter done: search on without them
            keep = going.nonzero()[0]
            at = keep if at is None else at[keep]
            grown, unvisited, until = grown[keep], unvisited[keep], until[keep]
        grown = spread(grown)
        layer = grown[:, 0] & unvisited
        unvisited ^= layer
        grown &= layer[:, None]
    stacked = np.zeros((len(found), m, 9), dtype=np.uint64)
    for s, (at, layer) in enumerate(found):
        if at is None:
            stacked[s] = layer
        else:
            stacked[s, at] = layer
    return PathLayers(stacked[:, :, 0], stacked[:, :, 1:])


def first_hits(paths: PathLayers, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For n target sets (n, m): whether one is reachable, and the index of the first
    layer that holds one (the distance of the nearest, less one)."""
    if len(paths.layers) == 0:
        n, m = targets.shape
        return np.zeros((n, m), dtype=bool), np.zeros((n, m), dtype=np.int64)
    hits = (paths.layers[:, None, :] & targets[None]) != 0
    return hits.any(axis=0), hits.argmax(axis=0)


def first_move(
    paths: PathLayers, rows: np.ndarray, layer: np.ndarray, targets: np.ndarray
) -> np.ndarray:
    """Twin of ``PathMap.nearest``'s move for ``rows`` whose nearest target lies in
    ``layer``: ``targets`` (len(rows), P) are each row's target cells split into kinds
    in the agent's order; the first kind among the closest cells wins, then the first
    cell in row-major order, then the first move of its earliest-found path."""
    closest = paths.layers[layer, rows][:, None] & targets
    if targets.shape[1] > 1:
        kind = (closest != 0).argmax(axis=1)
        closest = closest[np.arange(rows.size), kind]
    else:
        closest = closest[:, 0]
    cell = closest & (~closest + np.uint64(1))  # lowest bit: first in row-major order
    direction = ((paths.first[layer, rows] & cell[:, None]) != 0).argmax(axis=1)
    return direction + 1


@twin_of(AvoidHarm)
class AvoidHarmKernel(WindowKernel):
    """Batch twin of :class:`AvoidHarm`: its kinds join every row's avoid set."""

    writes = ("avoid",)

    def parameters(self, agent: AvoidHarm) -> Hashable:
        return tuple(agent.kinds)

    def perceive(self, slot: Slot, state: BatchState) -> None:
        for value, kinds in enumerate(slot.values):
            codes = state.avoid_codes(kinds)
            state.avoid(codes, None if slot.uniform else slot.ids == value)

    def notes(self, slot: Slot, state: BatchState, rows: Sequence[int]) -> Notes:
        """:meth:`AvoidHarm.perceive`: the agent's kinds join each robot's avoid set."""
        if slot.uniform:
            return Notes(avoid=[slot.values[0]] * len(rows))
        return Notes(avoid=list(map(slot.values.__getitem__, slot.ids[rows].tolist())))


@dataclass(frozen=True)
class _Task:
    """One seek agent position with one parameter value: what it wants and seeks."""

    slot: int
    value: int | None
    """Which of the slot's parameter values (``None``: the slot has only one)."""
    hungry: float
    """Acts when energy <= hungry (+inf: always, -inf: only when diseased)."""
    diseased: bool


@dataclass(frozen=True)
class _PathGroup:
    """The tasks whose paths avoid the same codes, with their target codes (n, kinds)."""

    avoid: frozenset[int]
    tasks: tuple[_Task, ...]
    codes: np.ndarray
    thresholds: np.ndarray
    diseased: np.ndarray
    any_diseased: bool


@twin_of(SeekKind)
class SeekKindKernel(WindowKernel):
    """Batch twin of a run of :class:`SeekKind` agents asked in order: each row goes to
    the first agent that wants to act and reaches a target, toward its nearest one."""

    mirrors = ("propose", "perceive", "wants")
    reads = ("delegated", "avoid", "scratch")
    writes = ("avoid", "scratch")

    def __init__(self) -> None:
        self._plans: dict[int, tuple[Sequence[Slot], object, tuple[_PathGroup, ...]]] = {}
        self._plans_by_values: dict[tuple, tuple[object, tuple[_PathGroup, ...]]] = {}
        self._parameters: dict[Hashable, Hashable] = {}

    def parameters(self, agent: SeekKind) -> Hashable:
        """The agent's drive as the energy at or below which it acts (+inf: always,
        -inf: only when diseased), its kinds and the kinds its paths avoid. Worked out
        once per distinct settings (a mind group reads every member's agents)."""
        drive = agent.drive
        settings = (drive, agent.kinds, agent.avoid, agent.hungry_below if drive == "hungry" else 0)
        try:
            return self._parameters[settings]
        except KeyError:
            pass
        except TypeError:  # a list of kinds, say: not a key
            return self._parameters_of(agent)
        if len(self._parameters) > 4096:
            self._parameters.clear()
        value = self._parameters[settings] = self._parameters_of(agent)
        return value

    @staticmethod
    def _parameters_of(agent: SeekKind) -> Hashable:
        drive = agent.drive
        hungry = float(agent.hungry_below) if drive == "hungry" else 0.0
        avoid = frozenset(agent.avoid) - frozenset(agent.kinds)
        return drive, tuple(agent.kinds), avoid, hungry

    def plan(self, slots: Sequence[Slot], state: BatchState) -> tuple[_PathGroup, ...]:
        """The run's tasks grouped by avoided codes, cached while the list of slots and the
        legend stay the same objects (a mind group hands over the same list while its
        members and their parameters stay), and while the slots' parameter values and the
        legend stay (a batch whose robots die hands over new lists of the same values)."""
        legend = state.batch.legend
        cached = self._plans.get(id(slots))
        if cached is not None and cached[0] is slots and cached[1] is legend:
            return cached[2]
        values = tuple(slot.values for slot in slots)
        known = self._plans_by_values.get(values)
        if known is not None and known[0] is legend:
            plan = known[1]
        else:
            plan = self._plan(slots, state)
            if len(self._plans_by_values) > 64:
                self._plans_by_values.clear()
            self._plans_by_values[values] = (legend, plan)
        if len(self._plans) > 64:
            self._plans.clear()
        self._plans[id(slots)] = (slots, legend, plan)
        return plan

    def _plan(self, slots: Sequence[Slot], state: BatchState) -> tuple[_PathGroup, ...]:
        grouped: dict[frozenset[int], list[tuple[_Task, list[int]]]] = {}
        for j, slot in enumerate(slots):
            for value, (drive, kinds, avoid, hungry) in enumerate(slot.values):
                threshold = {"always": np.inf, "hungry": hungry, "diseased": -np.inf}[drive]
                task = _Task(j, None if slot.uniform else value, threshold, drive == "diseased")
                codes = [state.batch.code(kind) for kind in kinds]
                avoided = frozenset(state.avoid_codes(sorted(avoid)))
                grouped.setdefault(avoided, []).append((task, codes))
        width = max(len(codes) for group in grouped.values() for _, codes in group)
        plan = tuple(
            _PathGroup(
                avoid=avoid,
                tasks=tuple(task for task, _ in group),
                codes=np.array([codes + [-1] * (width - len(codes)) for _, codes in group]),
                thresholds=np.array([task.hungry for task, _ in group]),
                diseased=np.array([task.diseased for task, _ in group]),
                any_diseased=any(task.diseased for task, _ in group),
            )
            for avoid, group in grouped.items()
        )
        return plan

    def propose(self, slots: Sequence[Slot], state: BatchState) -> None:
        batch, m = state.batch, state.rows
        bits = WindowBits.of(state)
        plan = self.plan(slots, state)
        found = []  # per group: rows that seek, their paths, and per task: acts, first layer
        for group in plan:
            planes = bits.planes(group.codes)  # (tasks, kinds, m)
            union = planes[:, 0] if planes.shape[1] == 1 else np.bitwise_or.reduce(planes, axis=1)
            wants = batch.energy[None, :] <= group.thresholds[:, None]
            if group.any_diseased:
                wants |= group.diseased[:, None] & batch.diseased[None, :].astype(bool)
            wants &= state.pending
            sought = np.bitwise_or.reduce(np.where(wants, union, 0), axis=0)
            rows = sought.nonzero()[0]  # only rows that want a target in view search
            paths = path_layers(bits, group.avoid, rows, sought[rows])
            reach, layer = first_hits(paths, union[:, rows])
            found.append(_Found(rows, paths, planes, reach & wants[:, rows], layer))
        if len(plan) == 1 and all(task.value is None for task in plan[0].tasks):
            # The common case: one set of avoided kinds, every slot alike for all rows,
            # so the tasks are the slots, in order.
            seeking = found[0]
            local = seeking.acts.any(axis=0).nonzero()[0]
            if local.size:
                won = seeking.acts[:, local].argmax(axis=0)
                decided = seeking.rows[local]
                targets = seeking.planes[won, :, decided]
                moves = first_move(seeking.paths, local, seeking.layer[won, local], targets)
                state.avoid(plan[0].avoid, decided)  # the winner's avoid set joins the guard's
                state.decide(decided, moves)
            return
        acts, layer, group_of, task_of, local_of = _by_slot(slots, m, plan, found)
        decided = acts.any(axis=0).nonzero()[0]
        if decided.size == 0:
            return
        winner = acts[:, decided].argmax(axis=0)
        moves = np.zeros(decided.size, dtype=np.int64)
        group_won = group_of[winner, decided]
        for g, group in enumerate(plan):
            sel = (group_won == g).nonzero()[0]
            rows, won = decided[sel], winner[sel]
            targets = found[g].planes[task_of[won, rows], :, rows]
            local = local_of[g, rows]
            moves[sel] = first_move(found[g].paths, local, layer[won, rows], targets)
            state.avoid(group.avoid, rows)
        state.decide(decided, moves)


@dataclass(frozen=True)
class _Found:
    """One path group's search: the rows that sought (``rows``), their paths, the target
    planes of all rows, and per task and seeking row: acts, first layer with a target."""

    rows: np.ndarray
    paths: PathLayers
    planes: np.ndarray
    acts: np.ndarray
    layer: np.ndarray


def _by_slot(slots: Sequence[Slot], m: int, plan, found) -> tuple[np.ndarray, ...]:
    """Per (slot, row): act, first layer, path group and task; per (group, row): the
    row's place among the group's seeking rows."""
    shape = (len(slots), m)
    acts = np.zeros(shape, dtype=bool)
    layer = np.zeros(shape, dtype=np.int64)
    group_of = np.zeros(shape, dtype=np.int64)
    task_of = np.zeros(shape, dtype=np.int64)
    local_of = np.zeros((len(plan), m), dtype=np.int64)
    for g, group in enumerate(plan):
        seeking = found[g]
        local_of[g, seeking.rows] = np.arange(seeking.rows.size)
        for t, task in enumerate(group.tasks):
            rows = seeking.rows
            if task.value is not None:
                mine = slots[task.slot].ids[rows] == task.value
                rows, task_acts, task_layer = (
                    rows[mine],
                    seeking.acts[t, mine],
                    seeking.layer[t, mine],
                )
            else:
                task_acts, task_layer = seeking.acts[t], seeking.layer[t]
            acts[task.slot, rows] = task_acts
            layer[task.slot, rows] = task_layer
            group_of[task.slot, rows], task_of[task.slot, rows] = g, t
    return acts, layer, group_of, task_of, local_of
