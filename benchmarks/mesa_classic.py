"""The classic Fungus World written as idiomatic Mesa 3: the baseline of ``vs_mesa``.

The rules are the classic world's, read from the same :class:`WorldConfig` (so the same
densities, energies, scores and respawn rates): blocks, fungus kinds with energy, bad
fungus that makes a robot ill, medicine that cures it, ores that score, metabolism
(base + move + disease), death at zero energy, Poisson respawn of fungus and medicine,
and never two robots in one cell. Each robot is a reactive ``CellAgent``: it avoids bad
fungus, seeks medicine when diseased, fungus when hungry, then golden ore, crystal and
ore, each by breadth-first search to the nearest visible target in its radius-3
window, and otherwise wanders, keeping its heading with 10% random turns.

It is written the way Mesa's own examples are (Sugarscape, wolf-sheep): a ``mesa.Model``
seeded through ``seed``, an ``OrthogonalMooreGrid`` whose cells hold one robot at most,
a property layer for what lies on each cell (read through ``cell.kind``), Mesa's cached
``cell.get_neighborhood(radius=...)`` for the window and ``cell.connections`` for steps,
and ``self.agents.shuffle_do("step")``. Mesa activates robots one after the other, so a
robot sees the moves of those activated before it; that is Mesa's model of time, and
the benchmark only compares throughput.

Mesa is a benchmark-only dependency (``pip install smca[bench]``); ``smca`` never
imports this module.
"""

from __future__ import annotations

import mesa
import numpy as np
from mesa.discrete_space import CellAgent, OrthogonalMooreGrid

from fungus_world.classic.cells import CellTable
from fungus_world.classic.config import WorldConfig

HEADINGS: tuple[tuple[int, int], ...] = (
    (-1, 0),
    (-1, 1),
    (0, 1),
    (1, 1),
    (1, 0),
    (1, -1),
    (0, -1),
    (-1, -1),
)
"""The eight compass steps clockwise from north; a heading is an index into this."""
TURNS = (-2, -1, 1, 2)
PRIORITY = ("golden_ore", "crystal", "ore")
"""What a robot that is neither ill nor hungry collects, most valuable first."""


def turn_distance(a: int, b: int) -> int:
    diff = abs(a - b) % 8
    return min(diff, 8 - diff)


class Robot(CellAgent):
    """A reactive forager: cure, eat when hungry, collect by value, else wander."""

    def __init__(self, model: FungusModel, cell, heading: int) -> None:
        super().__init__(model)
        self.cell = cell
        self.heading = heading
        self.energy = model.config.energy_start
        self.diseased = False
        self.score = 0.0
        # the per-robot record the classic world keeps too
        self.age = 0
        self.moves = 0
        self.cycles_diseased = 0
        self.consumed = dict.fromkeys(model.table.names, 0)

    # -- sensing and deciding -------------------------------------------------------

    def wanted(self) -> list[tuple[str, ...]]:
        """Target kinds in priority order for this cycle."""
        wants: list[tuple[str, ...]] = []
        if self.diseased:
            wants.append(("medicine",))
        if self.energy <= self.model.hungry_below:
            wants += [("standard_fungus",), ("small_fungus",)]
        return wants + [(kind,) for kind in PRIORITY]

    def passable(self, cell, kind: int) -> bool:
        return cell.is_empty and not self.model.blocks[kind] and kind != self.model.harmful

    def paths(self, kinds: dict) -> dict:
        """Breadth-first search inside the window (the cells of ``kinds``): each reachable
        cell -> the first step (a heading) of a shortest path to it, nearest cells first."""
        first = {}
        frontier = []
        for heading, step in enumerate(HEADINGS):
            cell = self.cell.connections.get(step)
            if cell is not None and self.passable(cell, kinds[cell]):
                first[cell] = heading
                frontier.append(cell)
        while frontier:
            reached = []
            for cell in frontier:
                for other in cell.connections.values():
                    if other not in first and other in kinds and self.passable(other, kinds[other]):
                        first[other] = first[cell]
                        reached.append(other)
            frontier = reached
        return first

    def seek(self) -> int | None:
        """The first step toward the nearest reachable target of the most urgent kind."""
        model = self.model
        window = self.cell.get_neighborhood(radius=model.config.radius)
        kinds = {cell: cell.kind for cell in window}
        visible = {}
        for cell, kind in kinds.items():
            if model.targets[kind]:
                visible.setdefault(model.table.names[kind], []).append(cell)
        if not visible:
            return None
        first = None
        for group in self.wanted():
            cells = {cell for kind in group for cell in visible.get(kind, ())}
            if not cells:
                continue
            if first is None:
                first = self.paths(kinds)
            for cell, heading in first.items():
                if cell in cells:
                    return heading
        return None

    def wander(self) -> int:
        """Keep the heading, turn now and then; at the edge turn toward the middle."""
        if len(self.cell.connections) < 8:
            rows, cols = self.model.grid.dimensions
            r, c = self.cell.coordinate
            dr = 1 if r == 0 else -1 if r == rows - 1 else 0
            dc = 1 if c == 0 else -1 if c == cols - 1 else 0
            return HEADINGS.index((dr, dc))
        if self.random.random() < self.model.turn_probability:
            return (self.heading + self.random.choice(TURNS)) % 8
        return self.heading

    def legal(self, heading: int):
        cell = self.cell.connections.get(HEADINGS[heading])
        if cell is not None and self.passable(cell, cell.kind):
            return cell
        return None

    # -- acting ---------------------------------------------------------------------

    def step(self) -> None:
        config = self.model.config
        heading = self.seek()
        if heading is None:
            heading = self.wander()
        target = self.legal(heading)
        if target is None:
            options = [h for h in range(8) if self.legal(h) is not None]
            if options:
                best = min(turn_distance(heading, h) for h in options)
                heading = self.random.choice(
                    [h for h in options if turn_distance(heading, h) == best]
                )
                target = self.legal(heading)
        if target is not None:
            self.heading = heading
            self.cell = target
            self.moves += 1
            self.consume(target)
        burn = config.base_cost + config.disease_cost * self.diseased
        if target is not None:
            burn += config.move_cost
        self.energy -= burn
        self.age += 1
        self.cycles_diseased += self.diseased
        if self.energy <= 0:
            self.remove()

    def consume(self, cell) -> None:
        table, kind = self.model.table, cell.kind
        if not table.consumable[kind]:
            return
        self.energy = min(self.energy + table.energy_delta[kind], self.model.config.energy_cap)
        self.score += table.score[kind]
        self.diseased = (self.diseased or bool(table.diseases[kind])) and not table.cures[kind]
        self.consumed[table.names[kind]] += 1
        cell.kind = 0


class FungusModel(mesa.Model):
    """The classic Fungus World of ``config`` with reactive robots, in Mesa 3."""

    def __init__(
        self,
        config: WorldConfig | None = None,
        *,
        hungry_below: float = 60.0,
        turn_probability: float = 0.1,
        seed: int | None = None,
    ) -> None:
        super().__init__(seed=seed)
        self.config = config if config is not None else WorldConfig()
        self.table = CellTable.from_config(self.config)
        self.hungry_below = hungry_below
        self.turn_probability = turn_probability
        self.blocks = self.table.blocks.tolist()
        self.harmful = self.table.legend.get("bad_fungus", -1)
        wanted = {"medicine", "standard_fungus", "small_fungus", *PRIORITY}
        self.targets = [name in wanted for name in self.table.names]
        self.grid = OrthogonalMooreGrid(
            self.config.shape, torus=False, capacity=1, random=self.random
        )
        self.grid.create_property_layer("kind", default_value=0, dtype=int)
        self.spawning = np.flatnonzero(self.table.respawn_rate > 0)
        self.robot_cycles = 0
        self._populate()

    def _populate(self) -> None:
        counts = self.table.counts
        rows, cols = self.config.shape
        n_items = int(counts.sum())
        chosen = self.rng.choice(rows * cols, size=n_items + self.config.robots, replace=False)
        self.grid.kind.data.flat[chosen[:n_items]] = np.repeat(np.arange(counts.size), counts)
        for flat in chosen[n_items:].tolist():
            Robot(self, self.grid[divmod(flat, cols)], heading=int(self.rng.integers(8)))

    def step(self) -> None:
        self.robot_cycles += len(self.agents)
        self.agents.shuffle_do("step")
        self.respawn()

    def respawn(self) -> None:
        """New fungus and medicine: a Poisson count per kind, each tried at a few cells."""
        cells = self.grid.all_cells.cells
        for code in self.spawning:
            for _ in range(int(self.rng.poisson(self.table.respawn_rate[code]))):
                for _ in range(self.config.respawn_attempts):
                    cell = self.random.choice(cells)
                    if cell.kind == 0 and cell.is_empty:
                        cell.kind = int(code)
                        break

    @property
    def living(self) -> int:
        return len(self.agents)
