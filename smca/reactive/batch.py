"""The reactive agents' batch twins: avoid harm and seek the nearest target, for many
robots at once (see :mod:`smca.core.batch`).

The per-robot :class:`~smca.reactive.pathing.PathMap` is a breadth-first search whose
first move to a cell is the first move of the first-found path. Unrolled, that is the
lexicographically smallest list of compass steps among the shortest paths, so the first
move to a cell at distance s is the smallest direction d whose neighbour starts some
shortest path to it. :func:`path_layers` grows all eight "paths starting with d" sets at
once as bit planes, one distance layer at a time, over every robot's window together;
:func:`nearest` then picks, like ``PathMap.nearest``, the closest target, the first kind
in the agent's order, then the first cell in row-major order.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass

import numpy as np

from smca.core import Agent
from smca.core.batch import BatchState, Slot, register_kernel
from smca.reactive.seek import AvoidHarm, SeekKind, SeekMedicine, SeekStandardFungus
from smca.reflexive.batch import WindowBits, WindowKernel, spread

ALWAYS, HUNGRY, DISEASED = 0, 1, 2
DRIVES = {SeekKind.wants: ALWAYS, SeekStandardFungus.wants: HUNGRY, SeekMedicine.wants: DISEASED}
"""The ``wants`` methods the seek kernel knows: always, energy <= hungry_below, diseased."""


@dataclass(frozen=True)
class PathLayers:
    """Breadth-first layers of every robot's window for one set of impassable kinds.

    ``layers[s]`` (m,) are the cells at distance s + 1; ``first[s]`` (m, 8) splits them
    by the first move (compass order) of their earliest-found shortest path.
    """

    layers: np.ndarray
    first: np.ndarray


def path_layers(bits: WindowBits, avoid: frozenset[int]) -> PathLayers:
    """The twin of ``PathMap.build`` for all rows: cells of ``avoid`` codes, blocks and
    robots are impassable; the robot's own cell is never entered again."""
    geo = bits.geometry
    passable = ~(bits.stop | bits.union(sorted(avoid))) & geo.full & ~geo.centre
    first = passable[:, None] & geo.steps[None, :]
    layer = passable & geo.near
    unvisited = passable & ~geo.near
    layers, firsts = [], []
    while np.count_nonzero(layer):
        layers.append(layer)
        firsts.append(first)
        layer = spread(layer) & unvisited
        unvisited = unvisited ^ layer
        first = spread(first) & layer[:, None]
    m = len(passable)
    if not layers:
        return PathLayers(np.zeros((0, m), np.uint64), np.zeros((0, m, 8), np.uint64))
    return PathLayers(np.stack(layers), np.stack(firsts))


def path_layers_of(state: BatchState, avoid: frozenset[int]) -> PathLayers:
    """This decision's path layers for ``avoid``, built once (the ``path_map`` cache)."""
    key = ("path_layers", avoid)
    found = state.scratch.get(key)
    if found is None:
        found = state.scratch[key] = path_layers(WindowBits.of(state), avoid)
    return found


def nearest(paths: PathLayers, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Twin of ``PathMap.nearest`` for many target sets at once.

    ``targets`` (n, P, m) are n target sets, each split into P kinds in priority order
    (empty planes pad shorter lists). Returns (n, m) whether a target is reachable and
    the first move (a move code) toward the one ``PathMap.nearest`` picks.
    """
    n, kinds, m = targets.shape
    if len(paths.layers) == 0:
        return np.zeros((n, m), dtype=bool), np.zeros((n, m), dtype=np.int64)
    union = targets[:, 0] if kinds == 1 else np.bitwise_or.reduce(targets, axis=1)
    hits = (paths.layers[:, None, :] & union[None]) != 0
    found = hits.any(axis=0)
    step = hits.argmax(axis=0)
    robots = np.arange(m)[None, :]
    closest = paths.layers[step, robots] & union
    if kinds > 1:  # the first kind (in the agent's order) among the closest cells
        by_kind = closest[:, None, :] & targets
        pick = (by_kind != 0).argmax(axis=1)
        closest = np.take_along_axis(by_kind, pick[:, None, :], axis=1)[:, 0]
    cell = closest & (~closest + np.uint64(1))  # lowest bit: first in row-major order
    direction = ((paths.first[step, robots] & cell[..., None]) != 0).argmax(axis=-1)
    return found, np.where(found, direction + 1, 0)


class AvoidHarmKernel(WindowKernel):
    """Batch twin of :class:`AvoidHarm`: its kinds join every row's avoid set."""

    agent_class = AvoidHarm
    proposes = False
    perceives = True

    def parameters(self, agent: AvoidHarm) -> Hashable:
        return tuple(agent.kinds)

    def perceive(self, slot: Slot, state: BatchState) -> None:
        for value, kinds in enumerate(slot.values):
            codes = state.avoid_codes(kinds)
            if not codes:
                continue
            if len(slot.values) == 1:
                state.avoid[:, codes] = True
            else:
                state.avoid[np.ix_(slot.ids == value, codes)] = True


class SeekKindKernel(WindowKernel):
    """Batch twin of a run of :class:`SeekKind` agents asked in order: each row goes to
    the first agent that wants to act and reaches a target, toward its nearest one."""

    agent_class = SeekKind
    mirrors = ("propose", "perceive")

    def accepts(self, agent: Agent) -> bool:
        return super().accepts(agent) and type(agent).wants in DRIVES

    def parameters(self, agent: SeekKind) -> Hashable:
        drive = DRIVES[type(agent).wants]
        hungry = float(agent.hungry_below) if drive == HUNGRY else 0.0
        avoid = frozenset(agent.avoid) - frozenset(agent.kinds)
        return drive, tuple(agent.kinds), avoid, hungry

    def propose(self, slots: Sequence[Slot], state: BatchState) -> None:
        batch = state.batch
        bits = WindowBits.of(state)
        m = state.rows
        # One task per (agent, parameter value): its rows, drive and target planes.
        tasks: list[tuple[int, np.ndarray | None, tuple, frozenset[int]]] = []
        for j, slot in enumerate(slots):
            single = len(slot.values) == 1
            for value, params in enumerate(slot.values):
                rows = None if single else slot.ids == value
                avoid = frozenset(state.avoid_codes(sorted(params[2])))
                tasks.append((j, rows, params, avoid))
        kinds = max(len(params[1]) for _, _, params, _ in tasks)
        wants = np.zeros((len(slots), m), dtype=bool)
        found = np.zeros((len(slots), m), dtype=bool)
        moves = np.zeros((len(slots), m), dtype=np.int64)
        avoid_of = np.zeros((len(slots), m), dtype=np.int64)
        avoids: list[frozenset[int]] = []
        by_avoid: dict[frozenset[int], list[int]] = {}
        for t, (_, _, _, avoid) in enumerate(tasks):
            by_avoid.setdefault(avoid, []).append(t)
        for avoid, members in by_avoid.items():
            paths = path_layers_of(state, avoid)
            planes = np.zeros((len(members), kinds, m), dtype=np.uint64)
            for i, t in enumerate(members):
                for p, kind in enumerate(tasks[t][2][1]):
                    planes[i, p] = bits.plane(batch.code(kind))
            reach, step = nearest(paths, planes)
            avoids.append(avoid)
            for i, t in enumerate(members):
                j, rows, (drive, _, _, hungry), _ = tasks[t]
                want = _drive(drive, hungry, state)
                where = slice(None) if rows is None else rows
                wants[j, where] = want if np.ndim(want) == 0 else want[where]
                found[j, where] = reach[i, where]
                moves[j, where] = step[i, where]
                avoid_of[j, where] = len(avoids) - 1
        acts = wants & found & state.pending[None, :]
        decided = acts.any(axis=0)
        if not decided.any():
            return
        winner = acts.argmax(axis=0)
        robots = np.arange(m)
        state.decide(decided, moves[winner, robots][decided])
        chosen = avoid_of[winner, robots]
        for a, avoid in enumerate(avoids):
            if avoid:
                state.avoid[np.ix_(decided & (chosen == a), sorted(avoid))] = True


def _drive(drive: int, hungry: float, state: BatchState) -> np.ndarray | bool:
    if drive == HUNGRY:
        return state.batch.energy <= hungry
    if drive == DISEASED:
        return state.batch.diseased.astype(bool)
    return True


for _kernel in (AvoidHarmKernel, SeekKindKernel):
    register_kernel(_kernel())
