"""The field's radio links: communicating pairs along the task DAG, and repositioning.

**Pairs.** Every edge ``before -> after`` of the task pipeline is a set of links: the
``j``-th robot of ``before``'s crew streams to the ``(j mod n)``-th of ``after``'s crew
(``n`` robots). Each link is the paper's robots A (the sender, picking its power) and B
(the receiver, picking stay or a repositioning move), run every slot as Algorithm 1.

**Channels.** Each edge of the pipeline has its own frequency channel (ours: 802.11p has
seven 10 MHz channels), so the links of one edge, the pairs of the same two crews,
interfere with one another, while a robot in the middle of the pipeline hears its
predecessor on one channel and streams to its successor on another.

**Repositioning.** A robot's antenna sits at its cell's centre plus an offset it can
change in steps of ``reposition_m`` (the link's scale, 10 m) in the eight compass
directions (a diagonal step moves ``reposition_m`` along each axis), within
``reposition_reach_m`` of the centre on each axis, so it never leaves its cell. Rule: a
repositioning step does not delay work (the robot works its cell that slot as if it had
stayed: a step takes 10 s of a 100 s slot); it costs the motion energy of its length. A
task move to another cell arrives at that cell's centre, and a robot that makes one
does not reposition in the same slot.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fungus_world.classic import movement
from smca.core import Move


@dataclass(frozen=True)
class FieldLink:
    """Robot ``sender`` streams to robot ``receiver`` on the channel of pipeline edge
    ``edge`` (its index in the config's edges)."""

    sender: int
    receiver: int
    edge: int


def pipeline_links(
    crew_sizes: Sequence[int], edges: Sequence[tuple[int, int]]
) -> tuple[FieldLink, ...]:
    """The links of a pipeline whose task ``k`` has ``crew_sizes[k]`` robots, numbered
    task by task; ``edges`` are (before, after) task indices."""
    first = np.concatenate([[0], np.cumsum(crew_sizes)]).astype(int)
    links = []
    for e, (before, after) in enumerate(edges):
        n_before, n_after = crew_sizes[before], crew_sizes[after]
        if n_after == 0:
            continue
        for j in range(n_before):
            sender = int(first[before] + j)
            receiver = int(first[after] + j % n_after)
            links.append(FieldLink(sender, receiver, e))
    return tuple(links)


def co_channel(links: Sequence[FieldLink]) -> np.ndarray:
    """(k, k) True where link j's sender interferes at link i's receiver: same channel,
    another link."""
    edge = np.array([link.edge for link in links], dtype=np.int64)
    same = edge[:, None] == edge[None, :]
    return same & ~np.eye(len(links), dtype=bool)


def reposition_steps(step_m: float) -> np.ndarray:
    """(9, 2) [x, y] metres of each Move's repositioning step (Move.STAY: none). A move's
    (row, col) offset becomes (y, x): rows grow along y, columns along x."""
    offsets = movement.OFFSETS.astype(float)
    return np.stack([offsets[:, 1], offsets[:, 0]], axis=1) * step_m


def reachable_offsets(step_m: float, reach_m: float) -> np.ndarray:
    """(n, 2) every offset on the repositioning lattice within ``reach_m`` on each axis."""
    k = int(np.floor(reach_m / step_m + 1e-9))
    axis = np.arange(-k, k + 1) * step_m
    xs, ys = np.meshgrid(axis, axis)
    return np.stack([xs.ravel(), ys.ravel()], axis=1)


def path_length_m(start: np.ndarray, end: np.ndarray, step_m: float) -> np.ndarray:
    """Length of the shortest walk of repositioning steps from ``start`` to ``end`` (any
    broadcastable (..., 2) lattice offsets): diagonal steps first, then straight ones."""
    delta = np.abs(np.asarray(end, dtype=float) - np.asarray(start, dtype=float)) / step_m
    diagonal = np.minimum(delta[..., 0], delta[..., 1])
    straight = np.maximum(delta[..., 0], delta[..., 1]) - diagonal
    return step_m * (np.sqrt(2.0) * diagonal + straight)


def first_step(start: np.ndarray, end: np.ndarray) -> int:
    """The Move (as an int) of the first step of that walk (0: already there)."""
    d = np.sign(np.round(np.asarray(end, dtype=float) - np.asarray(start, dtype=float), 9))
    dx, dy = int(d[0]), int(d[1])
    if dx == 0 and dy == 0:
        return 0
    return int(Move.from_offset(dy, dx))
