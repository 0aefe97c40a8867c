"""The classic Fungus World: many robots, one grid, one cycle at a time.

A cycle follows the design's order: the robots' chosen actions, movement resolved for
all robots at once, cell effects on entry, metabolism, death, respawn, metrics. Every
step is array work over robots; nothing in a step scans the grid, so its cost grows
with the number of robots, not the number of cells.

The world speaks to minds only through :class:`smca.core.percept.Percept` and
:class:`smca.core.action.Action`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from fungus_world.classic import movement, placement
from fungus_world.classic.cells import CellTable
from fungus_world.classic.config import WorldConfig
from fungus_world.classic.layout import Layout, layout_config, parse_layout
from fungus_world.classic.metrics import MetricsRecorder, WorldMetrics
from fungus_world.classic.perception import WorldPerception
from fungus_world.classic.placement import WorldPlacement
from fungus_world.classic.steps import RobotSteps
from smca.core.action import MOVES, Action
from smca.core.percept import Percept


@dataclass(frozen=True, eq=False)
class StepResult:
    """What one cycle did; arrays are indexed by robot.

    ``percepts`` are the next percepts of the living robots (``None`` when the step
    was asked not to observe). ``entered`` is the code of the item a robot took this
    cycle (0 for none).
    """

    cycle: int
    percepts: list[Percept] | None
    moved: np.ndarray
    failed: np.ndarray
    entered: np.ndarray
    energy_change: np.ndarray
    score_gained: np.ndarray
    died: np.ndarray
    done: bool


class FungusWorld(WorldPlacement, WorldPerception, RobotSteps):
    """A grid of cells shared by ``config.robots`` robots.

    Where items and robots go (at reset, on respawn, when the world shifts) is
    :class:`~fungus_world.classic.placement.WorldPlacement`'s; what robots see is
    :class:`~fungus_world.classic.perception.WorldPerception`'s.

    All randomness comes from one generator seeded by ``SeedSequence(seed)``: the same
    config and seed give the same placements, moves, respawns and metrics. ``reset(seed)``
    reseeds; ``reset()`` continues the current generator (a new, still determined, episode).
    """

    def __init__(self, config: WorldConfig | None = None, seed: int | None = None) -> None:
        self._setup(config if config is not None else WorldConfig(), seed, None)

    @classmethod
    def from_layout(
        cls, layout: Layout, config: WorldConfig | None = None, seed: int | None = None
    ) -> FungusWorld:
        """A world drawn in text (see :mod:`fungus_world.classic.layout`); ``config`` gives
        everything else, and its shape, robot count and item counts are set from the
        layout. ``reset`` restores the layout."""
        base = config if config is not None else WorldConfig()
        cells, positions = parse_layout(layout, CellTable.from_config(base))
        world = cls.__new__(cls)
        world._setup(layout_config(base, cells, len(positions)), seed, (cells, positions))
        return world

    def _setup(
        self, config: WorldConfig, seed: int | None, layout: tuple[np.ndarray, np.ndarray] | None
    ) -> None:
        self.config = config
        self.table = CellTable.from_config(config)
        self.seed_sequence = np.random.SeedSequence(seed)
        self._rng = np.random.default_rng(self.seed_sequence)
        self._pad = max(config.max_radius, 1)
        # Kinds that may respawn: a positive rate in the kind table (a shift may scale
        # a rate from or to 0, and a Poisson draw at rate 0 takes nothing from the stream).
        specs = list(config.kinds.values())
        base = np.array([0.0, *(spec.respawn_rate for spec in specs), 0.0])
        self._spawning = np.flatnonzero(base > 0)
        self._patched = np.zeros(len(self.table.names), dtype=bool)
        for name in config.clustered():
            self._patched[self.table.legend[name]] = True
        self._layout = layout
        self._stack: object | None = None
        """The :class:`~fungus_world.classic.stack.WorldStack` that steps this world, if any."""
        self._populate()

    # -- life cycle -------------------------------------------------------------------

    def reset(self, seed: int | None = None) -> list[Percept]:
        """A fresh world; the percepts of its robots."""
        self._check_alone("reset")
        if seed is not None:
            self.seed_sequence = np.random.SeedSequence(seed)
            self._rng = np.random.default_rng(self.seed_sequence)
        self._populate()
        return self.percepts()

    def _populate(self) -> None:
        cfg, table, rng, pad = self.config, self.table, self._rng, self._pad
        rows, cols = cfg.shape
        k = cfg.robots
        self._cells = np.full((rows + 2 * pad, cols + 2 * pad), table.border, dtype=np.int8)
        self._occupancy = np.full(self._cells.shape, placement.NO_ROBOT, dtype=np.int32)
        self._cells_in = self._cells[pad : pad + rows, pad : pad + cols]
        self._occupancy_in = self._occupancy[pad : pad + rows, pad : pad + cols]
        self._spawn_rates = self.table.respawn_rate[self._spawning].tolist()
        self._next_shift = 0
        self._patch_centres = np.empty((0, 2), dtype=np.int64)
        self._patch = np.empty(0, dtype=np.int64)
        if self._layout is None and cfg.clusters:
            self._cells_in[...] = placement.EMPTY_CODE
            self._pos = self._place_clustered(np.repeat(np.arange(table.counts.size), table.counts))
        elif self._layout is None:
            self._cells_in[...] = placement.EMPTY_CODE
            free = placement.free_cells(self._cells_in, self._occupancy_in)
            n_items = int(table.counts.sum())
            chosen = rng.choice(free, size=n_items + k, replace=False)
            item_r, item_c = np.divmod(chosen[:n_items], cols)
            self._cells_in[item_r, item_c] = np.repeat(np.arange(table.counts.size), table.counts)
            self._pos = np.stack(np.divmod(chosen[n_items:], cols), axis=1).astype(np.int64)
        else:
            self._cells_in[...] = self._layout[0]
            self._pos = self._layout[1].copy()
        self._occupancy_in[self._pos[:, 0], self._pos[:, 1]] = np.arange(k)
        if self._layout is not None and cfg.clusters:
            self._draw_patches()  # a layout fixes the items; later respawns use patches
        # Flat views of the padded grids: a robot's cell is one index, a step one addition.
        self._width = cols + 2 * pad
        self._cells_flat = self._cells.reshape(-1)
        self._occupancy_flat = self._occupancy.reshape(-1)
        self._step_flat = movement.OFFSETS @ np.array([self._width, 1])
        self._flat = self._flat_of(self._pos)
        self._living = np.arange(k)
        self._window_views: dict[int, tuple[np.ndarray, np.ndarray]] = {}

        self._heading = rng.integers(1, len(MOVES), size=k)
        self._energy = np.full(k, cfg.energy_start, dtype=np.float64)
        self._diseased = np.zeros(k, dtype=bool)
        self._alive = np.ones(k, dtype=bool)
        self._radius = np.full(k, cfg.radius, dtype=np.int64)
        self._failed = np.zeros(k, dtype=bool)
        self._no_cost = np.zeros(k)
        self._no_cost.setflags(write=False)
        self._energy_cap = np.full(k, cfg.energy_cap)
        self._energy_cap.setflags(write=False)
        self.cycle = 0
        self._recorder = MetricsRecorder(
            table, self._energy, cfg.record_energy_trace, table.counts * table.consumable
        )

    # -- one cycle --------------------------------------------------------------------

    def step(self, actions: Sequence[Action | None], *, observe: bool = True) -> StepResult:
        """Advance one cycle with ``actions[i]`` for robot ``i`` (dead robots' are ignored;
        ``None`` means stay). A requested perception radius applies from the next percept."""
        k = self.n_robots
        if len(actions) != k:
            raise ValueError(f"step needs one action per robot ({k}), got {len(actions)}")
        if self.done:
            raise RuntimeError("the run is over (all robots dead or max_cycles reached)")
        moves = np.zeros(k, dtype=np.int64)
        cost = np.zeros(k)
        for i, action in enumerate(actions):
            if action is None or not self._alive[i]:
                continue
            moves[i] = action.move
            cost[i] = action.decision_cost
            if action.perception_radius is not None:
                self.set_radius(i, action.perception_radius)
        return self.step_batch(moves, cost, observe=observe)

    def step_batch(
        self,
        moves: np.ndarray,
        decision_cost: np.ndarray | None = None,
        *,
        observe: bool = True,
    ) -> StepResult:
        """:meth:`step` for minds that decide for all robots at once: ``moves`` (k,) move
        codes, ``decision_cost`` (k,) energy spent thinking (default 0)."""
        self._check_alone("step")
        if self.done:
            raise RuntimeError("the run is over (all robots dead or max_cycles reached)")
        k = self.n_robots
        moves, cost = self._step_inputs(moves, decision_cost, self._no_cost)

        cfg = self.config
        living = self._living
        everyone = living.size == k
        was_alive = self._alive.copy()
        energy_before = self._energy.copy()
        score_before = self._recorder.score.copy()
        if not everyone:
            moves = np.where(was_alive, moves, 0)
        tried = moves != 0

        moved_local, new = self._move(living, moves if everyone else moves[living])
        movers = living[moved_local]
        entered = self._consume(movers, new)

        died = self._burn(tried, cost, living, everyone, was_alive)
        if np.count_nonzero(died):
            self._kill(died)
        self._respawn_items()
        if cfg.respawn_dead and self._living.size < k:
            self._revive()

        moved = np.zeros(k, dtype=bool)
        moved[movers] = True
        self._failed = tried & ~moved
        self.cycle += 1
        if self._next_shift < len(cfg.shifts):
            self._apply_shifts()
        self._recorder.cycle(
            energy=self._energy,
            alive=self._alive,
            was_alive=was_alive,
            diseased=self._diseased,
            moved=moved,
            failed=self._failed,
            decision_cost=cost,
            died=died,
        )
        return StepResult(
            cycle=self.cycle,
            percepts=self.percepts() if observe else None,
            moved=moved,
            failed=self._failed.copy(),
            entered=entered,
            energy_change=self._energy - energy_before,
            score_gained=self._recorder.score - score_before,
            died=died,
            done=self.done,
        )

    def _check_alone(self, what: str) -> None:
        if self._stack is not None:
            raise RuntimeError(
                f"this world shares its arrays with a WorldStack: {what} the stack, not the world"
            )

    def _flat_of(self, pos: np.ndarray) -> np.ndarray:
        """Flat indices into the padded grids of unpadded (row, column) cells."""
        return (pos[:, 0] + self._pad) * self._width + pos[:, 1] + self._pad

    def _move(self, living: np.ndarray, moves: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Resolve the living robots' moves; returns (moved mask over ``living``, the movers'
        new flat cells), with positions, headings and occupancy updated."""
        everyone = living.size == self.n_robots
        start = self._flat if everyone else self._flat[living]
        target = start + self._step_flat[moves]
        target = np.where(self.table.blocks[self._cells_flat[target]], start, target)
        priority = self._rng.permutation(self.n_robots)
        # A robot only ever stands on its own cell, so a target held in the occupancy grid
        # (other than the mover's own) is another robot's.
        onto_robot = bool(np.count_nonzero((self._occupancy_flat[target] >= 0) & (target != start)))
        final = movement.resolve(
            start, target, priority if everyone else priority[living], onto_robot
        )
        moved = final != start
        ids, new = living[moved], final[moved]
        if ids.size:
            # Clear every old cell before filling the new ones, so a chain of followers works.
            self._occupancy_flat[start[moved]] = placement.NO_ROBOT
            self._occupancy_flat[new] = ids
        self._settle(ids, new, moves, living, everyone)
        return moved, new

    def _kill(self, died: np.ndarray) -> None:
        dead = died.nonzero()[0]
        self._energy[dead] = 0.0
        self._alive[dead] = False
        self._occupancy_flat[self._flat[dead]] = placement.NO_ROBOT
        self._living = self._alive.nonzero()[0]

    # -- state ------------------------------------------------------------------------

    @property
    def n_robots(self) -> int:
        return self.config.robots

    @property
    def shape(self) -> tuple[int, int]:
        return self.config.shape

    @property
    def legend(self) -> Mapping[str, int]:
        return self.table.legend

    @property
    def grid(self) -> np.ndarray:
        """Cell codes (rows, cols), a read-only view of the live grid."""
        view = self._cells_in.view()
        view.setflags(write=False)
        return view

    @property
    def occupancy(self) -> np.ndarray:
        """Robot index standing on each cell, -1 for none; a read-only view."""
        view = self._occupancy_in.view()
        view.setflags(write=False)
        return view

    @property
    def positions(self) -> np.ndarray:
        """(k, 2) row, column of each robot (a dead robot's last cell)."""
        return self._pos.copy()

    @property
    def heading(self) -> np.ndarray:
        """(k,) move code of each robot's last attempted move (never STAY)."""
        return self._heading.copy()

    @property
    def energy(self) -> np.ndarray:
        return self._energy.copy()

    @property
    def diseased(self) -> np.ndarray:
        return self._diseased.copy()

    @property
    def alive(self) -> np.ndarray:
        return self._alive.copy()

    @property
    def radius(self) -> np.ndarray:
        return self._radius.copy()

    @property
    def score(self) -> np.ndarray:
        return self._recorder.score.copy()

    @property
    def done(self) -> bool:
        return self.cycle >= self.config.max_cycles or self._living.size == 0

    @property
    def metrics(self) -> WorldMetrics:
        """A snapshot of the run's metrics so far."""
        return self._recorder.snapshot()
