"""Worlds of one config stepped as one: the classic world's world axis.

A :class:`WorldStack` holds W worlds of one config (of different seeds, say) and steps
them together. World ``w``'s padded grids are block ``w`` of one array and its robot
``i`` is robot ``w * k + i`` of the stack, so each part of a cycle (moving, feeding,
charging, dying, recording, cutting the next windows) is one numpy call for every robot
of every world, where W worlds stepped one after the other pay numpy's fixed cost per
call W times. What a world draws from its generator it still draws itself, in its own
order: the movement priorities, the respawned items, the revived robots, the shifted
items. A cell of one world is never another's, so no robot ever meets a robot of
another world, and each world makes exactly the moves, respawns and metrics it makes
stepped alone.

The worlds stay worlds for everything but stepping: their grids, robots, metrics and
``percepts()`` read the stack's arrays (their own block of them); ``step`` or ``reset``
on one of them is refused, since it would part its arrays from the stack's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fungus_world.classic import movement, placement
from fungus_world.classic.metrics import MetricsRecorder, WorldMetrics
from fungus_world.classic.perception import WindowCutting
from fungus_world.classic.steps import RobotSteps
from fungus_world.classic.world import FungusWorld, StepResult
from smca.batch import PerceptBatch

_ROBOT_ARRAYS = (
    "_pos",
    "_flat",
    "_heading",
    "_energy",
    "_diseased",
    "_alive",
    "_radius",
    "_failed",
)
"""A world's arrays over its robots, which become its block of the stack's."""
_RECORDER_ARRAYS = (
    "consumed",
    "score",
    "decision_cost",
    "moves",
    "failed_moves",
    "cycles_diseased",
    "deaths",
    "first_death",
    "energy_sum",
    "energy_count",
    "energy",
    "alive",
)
"""A world's metrics arrays over its robots, likewise."""


@dataclass(frozen=True, eq=False)
class StackStep:
    """What one cycle of a stack did; arrays are over the stack's robots (robot ``i`` of
    world ``w`` is ``w * robots_per_world + i``)."""

    moved: np.ndarray
    failed: np.ndarray
    entered: np.ndarray
    energy_change: np.ndarray
    score_gained: np.ndarray
    died: np.ndarray
    stepped: np.ndarray
    """(W,) the worlds this cycle stepped (those not done before it)."""
    done: np.ndarray
    """(W,) the worlds done after it."""
    cycles: np.ndarray
    """(W,) each world's cycle after it."""
    robots_per_world: int

    def world(self, w: int) -> StepResult:
        """World ``w``'s :class:`StepResult` of this cycle (views; no percepts)."""
        k = self.robots_per_world
        part = slice(w * k, (w + 1) * k)
        return StepResult(
            cycle=int(self.cycles[w]),
            percepts=None,
            moved=self.moved[part],
            failed=self.failed[part],
            entered=self.entered[part],
            energy_change=self.energy_change[part],
            score_gained=self.score_gained[part],
            died=self.died[part],
            done=bool(self.done[w]),
        )


class WorldStack(WindowCutting, RobotSteps):
    """W worlds of one config, all at one cycle, stepped as one (see the module's
    docstring). The worlds are the caller's: build them fresh (``FungusWorld(config,
    seed=s)``) and hand them over; afterwards read them, step the stack."""

    def __init__(self, worlds: Sequence[FungusWorld]) -> None:
        worlds = list(worlds)
        _check_stackable(worlds)
        first = worlds[0]
        self.worlds = worlds
        self.config, self.table = first.config, first.table
        k = first.n_robots
        self.robots_per_world = k
        n = self.n_robots = len(worlds) * k
        self._pad, self._width, self._step_flat = first._pad, first._width, first._step_flat
        cells = np.stack([world._cells for world in worlds])
        occupancy = np.stack([world._occupancy for world in worlds])
        self._cells_flat = cells.reshape(-1)
        self._occupancy_flat = occupancy.reshape(-1)
        self._window_views: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        robots = np.arange(n)
        self._world_of = robots // k
        self._local = _read_only(robots % k)
        self._grid_size = cells[0].size
        self._offset = self._world_of * self._grid_size
        """Each robot's world's first cell in the flat grids."""
        self._rank_offset = self._world_of * k
        for name in _ROBOT_ARRAYS:
            setattr(self, name, np.concatenate([getattr(world, name) for world in worlds]))
        self._energy_cap = _read_only(np.full(n, self.config.energy_cap))
        recorder = MetricsRecorder(self.table, self._energy, False, np.zeros(len(self.table.names)))
        for name in _RECORDER_ARRAYS:
            parts = [getattr(world._recorder, name) for world in worlds]
            setattr(recorder, name, np.concatenate(parts))
        recorder.cycles = first._recorder.cycles
        self._recorder = recorder
        for w, world in enumerate(worlds):
            self._bind(w, world, cells, occupancy)
        self.cycle = first.cycle
        self._living = self._alive.nonzero()[0]
        self._active = np.array([not world.done for world in worlds])

    def _bind(self, w: int, world: FungusWorld, cells: np.ndarray, occupancy: np.ndarray) -> None:
        """Make world ``w``'s arrays its block of the stack's."""
        pad, (rows, cols) = self._pad, self.config.shape
        part = slice(w * self.robots_per_world, (w + 1) * self.robots_per_world)
        world._cells, world._occupancy = cells[w], occupancy[w]
        world._cells_in = cells[w, pad : pad + rows, pad : pad + cols]
        world._occupancy_in = occupancy[w, pad : pad + rows, pad : pad + cols]
        world._cells_flat = cells[w].reshape(-1)
        world._occupancy_flat = occupancy[w].reshape(-1)
        world._window_views = {}
        for name in _ROBOT_ARRAYS:
            setattr(world, name, getattr(self, name)[part])
        for name in _RECORDER_ARRAYS:
            setattr(world._recorder, name, getattr(self._recorder, name)[part])
        world._stack = self

    # -- state ------------------------------------------------------------------------

    def __len__(self) -> int:
        return len(self.worlds)

    @property
    def done(self) -> bool:
        """Whether every world is done."""
        return not self._active.any()

    @property
    def active(self) -> np.ndarray:
        """(W,) True for the worlds not done yet."""
        return self._active.copy()

    @property
    def metrics(self) -> list[WorldMetrics]:
        """Each world's metrics so far."""
        return [world.metrics for world in self.worlds]

    def set_radius(self, robot: int, radius: int) -> int:
        """Set stack robot ``robot``'s perception radius (see ``FungusWorld.set_radius``)."""
        k = self.robots_per_world
        return self.worlds[robot // k].set_radius(robot % k, radius)

    def percept_batches(self) -> list[tuple[PerceptBatch, np.ndarray]]:
        """The living robots' percepts, one :class:`PerceptBatch` per radius in use over
        every world, each with the stack's numbers of its rows' robots. A batch's
        ``index`` holds each row's robot number in its own world, as the world alone
        would hand it out (the worlds share one legend)."""
        return self._percepts_by_radius(self._flat + self._offset, self._local)

    # -- one cycle --------------------------------------------------------------------

    def step(self, moves: np.ndarray, decision_cost: np.ndarray | None = None) -> StackStep:
        """Advance every world not done by one cycle: ``moves`` (n,) move codes and
        ``decision_cost`` (n,) energy spent thinking (default 0), over the stack's robots
        (those of dead robots and done worlds are ignored)."""
        if self.done:
            raise RuntimeError("every world of the stack is done")
        n, k = self.n_robots, self.robots_per_world
        moves, cost = self._step_inputs(moves, decision_cost, np.zeros(n))

        stepped = self._active.copy()
        indices = stepped.nonzero()[0].tolist()
        active = [self.worlds[w] for w in indices]
        living = self._living
        everyone = living.size == n
        was_alive = self._alive.copy()
        energy_before = self._energy.copy()
        score_before = self._recorder.score.copy()
        if not everyone:
            moves = np.where(was_alive, moves, 0)
        tried = moves != 0

        moved_local, new = self._move(living, moves if everyone else moves[living], active)
        movers = living[moved_local]
        entered = self._consume(movers, new)
        died = self._burn(tried, cost, living, everyone, was_alive)
        if np.count_nonzero(died):
            self._kill(died)
        self._respawn(indices, active)
        if self.config.respawn_dead:
            revived = False
            for world in active:
                if world._living.size < k:
                    world._revive()
                    revived = True
            if revived:
                self._living = self._alive.nonzero()[0]

        moved = np.zeros(n, dtype=bool)
        moved[movers] = True
        failed = tried & ~moved
        if len(active) == len(self.worlds):
            np.copyto(self._failed, failed)
        else:  # a done world keeps what its last cycle left
            np.copyto(self._failed, failed, where=stepped[self._world_of])
        self.cycle += 1
        shifts = self.config.shifts
        for world in active:
            world.cycle += 1
            if world._next_shift < len(shifts):
                world._apply_shifts()
        self._recorder.cycle(
            energy=self._energy,
            alive=self._alive,
            was_alive=was_alive,
            diseased=self._diseased,
            moved=moved,
            failed=failed,
            decision_cost=cost,
            died=died,
        )
        energy = None  # one copy of every world's energies, each world's trace its part
        for w, world in zip(indices, active, strict=True):
            recorder = world._recorder
            recorder.cycles += 1
            if recorder.trace is not None:
                if energy is None:
                    energy = self._energy.copy()
                recorder.trace.append(energy[w * k : (w + 1) * k])
        self._active = np.array([not world.done for world in self.worlds])
        return StackStep(
            moved=moved,
            failed=failed,
            entered=entered,
            energy_change=self._energy - energy_before,
            score_gained=self._recorder.score - score_before,
            died=died,
            stepped=stepped,
            done=~self._active,
            cycles=np.array([world.cycle for world in self.worlds]),
            robots_per_world=k,
        )

    def _move(
        self, living: np.ndarray, moves: np.ndarray, active: list[FungusWorld]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Resolve the living robots' moves in every world at once; returns (moved mask
        over ``living``, the movers' new cells in the stack's flat grids)."""
        everyone = living.size == self.n_robots
        start = self._flat + self._offset
        if not everyone:
            start = start[living]
        target = start + self._step_flat[moves]
        target = np.where(self.table.blocks[self._cells_flat[target]], start, target)
        priority = self._priorities(active)
        onto_robot = bool(np.count_nonzero((self._occupancy_flat[target] >= 0) & (target != start)))
        final = movement.resolve(
            start, target, priority if everyone else priority[living], onto_robot
        )
        moved = final != start
        ids, new = living[moved], final[moved]
        if ids.size:
            self._occupancy_flat[start[moved]] = placement.NO_ROBOT
            self._occupancy_flat[new] = self._local[ids]
        self._settle(ids, new - self._offset[ids], moves, living, everyone)
        return moved, new

    def _respawn(self, indices: list[int], active: list[FungusWorld]) -> None:
        """The stepped worlds' new items: each world draws its own from its generator as
        it does alone, and every world's are placed at once, the clustered kinds first
        and then the others (the order a world alone places them in)."""
        draws = [world._respawn_draws() for world in active]
        for which in (0, 1):
            parts = [(w, drawn[which]) for w, drawn in zip(indices, draws, strict=True)]
            parts = [(w, part) for w, part in parts if part is not None]
            if parts:
                self._place_items(parts)

    def _place_items(self, parts: list[tuple[int, placement.SpawnDraw]]) -> None:
        """Place drawn items of several worlds (``(world, (codes, tries))``), each on its
        first free try, the first item at a cell keeping it (as
        ``placement._first_free_tries`` does for one world), and add each world's placed
        value to its metrics."""
        sizes = [codes.size for _, (codes, _) in parts]
        if len(parts) == 1:
            codes, tries = parts[0][1]
        else:
            codes = np.concatenate([codes for _, (codes, _) in parts])
            tries = np.concatenate([tries for _, (_, tries) in parts])
        pad, width = self._pad, self._width
        first_cell = np.repeat([w * self._grid_size + pad * width + pad for w, _ in parts], sizes)
        row, col = np.divmod(tries, self.config.cols)
        flat = row * width + col + first_cell[:, None]
        free = (self._cells_flat[flat] == placement.EMPTY_CODE) & (
            self._occupancy_flat[flat] == placement.NO_ROBOT
        )
        items = free.any(axis=1).nonzero()[0]
        picked = flat[items, free[items].argmax(axis=1)]
        first = placement._first_of_each(picked)  # cells of two worlds never coincide
        placed = codes[items[first]]
        self._cells_flat[picked[first]] = placed
        ends = np.searchsorted(items[first], np.cumsum(sizes)).tolist()
        start = 0
        for (w, _), end in zip(parts, ends, strict=True):
            self.worlds[w]._recorder.respawned(placed[start:end])
            start = end

    def _priorities(self, active: list[FungusWorld]) -> np.ndarray:
        """Each stepped world's movement priorities, drawn from its own generator as it
        draws them alone, made distinct across worlds (a contest is always inside one)."""
        k = self.robots_per_world
        if k == 1:  # a robot alone in its world meets no one, and permutation(1) draws nothing
            return self._rank_offset
        drawn = [world._rng.permutation(k) for world in active]
        if len(active) == len(self.worlds):
            priority = np.concatenate(drawn)
        else:
            priority = np.zeros(self.n_robots, dtype=np.int64)
            if drawn:
                priority[self._active[self._world_of]] = np.concatenate(drawn)
        return priority + self._rank_offset

    def _kill(self, died: np.ndarray) -> None:
        dead = died.nonzero()[0]
        self._energy[dead] = 0.0
        self._alive[dead] = False
        self._occupancy_flat[self._flat[dead] + self._offset[dead]] = placement.NO_ROBOT
        self._living = self._alive.nonzero()[0]
        for w in np.unique(self._world_of[dead]).tolist():
            world = self.worlds[w]
            world._living = world._alive.nonzero()[0]


def _check_stackable(worlds: list[FungusWorld]) -> None:
    if not worlds:
        raise ValueError("a world stack needs at least one world")
    first = worlds[0]
    if len({id(world) for world in worlds}) != len(worlds):
        raise ValueError("a world appears twice in the stack")
    for world in worlds:
        if not isinstance(world, FungusWorld):
            raise TypeError(f"a world stack holds FungusWorld objects, not {type(world).__name__}")
        if world._stack is not None:
            raise ValueError("a world can be in one stack only")
        if world.config != first.config or world._cells.shape != first._cells.shape:
            raise ValueError("the worlds of a stack share one config")
        if world.cycle != first.cycle or world._recorder.cycles != first._recorder.cycles:
            raise ValueError("the worlds of a stack start at one cycle")


def _read_only(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array
