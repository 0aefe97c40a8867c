"""Invariants of the classic world over random small configs and random action sequences."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fungus_world import FungusWorld, WorldConfig
from fungus_world.classic import movement
from smca.core.action import Action, Move

SETTINGS = settings(max_examples=60, deadline=None)


@st.composite
def scenarios(draw):
    """(config, seed, per-cycle move codes, per-cycle radius requests)."""
    rows, cols = draw(st.integers(2, 8)), draw(st.integers(2, 8))
    robots = draw(st.integers(1, max(1, rows * cols // 3)))
    block_fraction = draw(st.sampled_from([0.0, 0.1, 0.3]))
    room = rows * cols - robots - round(block_fraction * rows * cols)
    kinds = {}
    for name, spec in WorldConfig().kinds.items():
        if spec.blocks:
            continue
        count = min(draw(st.integers(0, 3)), room)
        room -= count
        kinds[name] = {"count": count, "respawn_rate": draw(st.sampled_from([0.0, 0.3, 2.0]))}
    items = [name for name in kinds]
    shifts = [
        {
            "cycle": cycle,
            "food_regrowth": draw(st.one_of(st.none(), st.sampled_from([0.0, 0.5, 3.0]))),
            "relocate": draw(st.lists(st.sampled_from(items), unique=True, max_size=3)),
        }
        for cycle in sorted(draw(st.sets(st.integers(1, 30), max_size=2)))
    ]
    config = WorldConfig(
        size=cols,
        height=rows,
        robots=robots,
        block_fraction=block_fraction,
        kinds=kinds,
        energy_start=draw(st.sampled_from([3.0, 20.0, 50.0])),
        respawn_dead=draw(st.booleans()),
        max_cycles=40,
        food_abundance=draw(st.sampled_from([1.0, 0.5, 0.0])),
        food_regrowth=draw(st.sampled_from([1.0, 0.0, 2.0])),
        hazard_density=draw(st.sampled_from([1.0, 0.0, 0.5])),
        clusters=draw(st.integers(0, 3)),
        cluster_radius=draw(st.integers(0, 2)),
        shifts=shifts,
    )
    cycles = draw(st.integers(1, 25))
    moves = draw(
        st.lists(
            st.lists(st.integers(0, 8), min_size=robots, max_size=robots),
            min_size=cycles,
            max_size=cycles,
        )
    )
    radii = draw(
        st.lists(
            st.lists(st.one_of(st.none(), st.integers(-1, 7)), min_size=robots, max_size=robots),
            min_size=cycles,
            max_size=cycles,
        )
    )
    return config, draw(st.integers(0, 2**32 - 1)), moves, radii


def actions(moves, radii):
    return [Action(Move(m), perception_radius=r) for m, r in zip(moves, radii, strict=True)]


def check_cycle(world, grid0, pos0, alive0, moves, result, patch0=None):
    """Everything one cycle may and may not do."""
    cfg, table = world.config, world.table
    shifted = [shift for shift in cfg.shifts if shift.cycle == world.cycle]
    relocated = {table.legend[name] for shift in shifted for name in shift.relocate}
    patched = {table.legend[name] for name in cfg.clustered()}
    rows, cols = world.shape
    grid, pos, alive = world.grid, world.positions, world.alive

    # Bodies: inside, never on a block, never two in a cell; occupancy matches.
    living = pos[alive]
    assert ((living >= 0) & (living < (rows, cols))).all()
    assert not table.blocks[grid[living[:, 0], living[:, 1]]].any()
    assert len({tuple(p) for p in living.tolist()}) == len(living)
    occupancy = np.full((rows, cols), -1)
    occupancy[living[:, 0], living[:, 1]] = np.flatnonzero(alive)
    assert np.array_equal(world.occupancy, occupancy)

    energy = world.energy
    assert ((energy >= 0) & (energy <= cfg.energy_cap)).all()
    assert (energy[~alive] == 0).all()

    # Moves: one step in the asked direction or none; a refused legal step means its
    # target is taken after movement, or the two robots tried to swap.
    step = movement.OFFSETS[np.asarray(moves)]
    moved_to = np.where(result.moved[:, None], pos0 + step, pos0)  # before deaths and revivals
    for i in np.flatnonzero(alive0 & ~result.died):
        target = pos0[i] + step[i]
        if result.moved[i]:
            assert tuple(pos[i]) == tuple(target)
            continue
        assert tuple(pos[i]) == tuple(pos0[i])
        inside = 0 <= target[0] < rows and 0 <= target[1] < cols
        if moves[i] == 0 or not inside or table.blocks[grid0[target[0], target[1]]]:
            continue
        # Robots dying in this cycle's metabolism still stood in the way when it moved.
        dead_here = [j for j in np.flatnonzero(result.died) if tuple(moved_to[j]) == tuple(target)]
        taken = occupancy[target[0], target[1]] >= 0 or bool(dead_here)
        partner = [j for j in np.flatnonzero(alive0) if tuple(pos0[j]) == tuple(target)]
        swap = bool(partner) and tuple(pos0[partner[0]] + step[partner[0]]) == tuple(pos0[i])
        assert taken or swap

    # Cells change only by consumption (a robot entered), respawn (empty, unoccupied,
    # inside the patches for a clustered kind) or a shift moving a kind (unoccupied).
    entered = {tuple(moved_to[i]) for i in np.flatnonzero(result.moved)}
    patch = {tuple(cell) for cell in np.argwhere(world_patch(world)).tolist()}
    for r, c in np.argwhere(grid != grid0).tolist():
        before, after = grid0[r, c], grid[r, c]
        assert not table.blocks[before] and not table.blocks[after]
        if before in relocated or after in relocated:
            assert occupancy[r, c] == -1 or after == 0
            continue
        if before == 0 and after in patched and not shifted:
            assert (r, c) in patch
        if before != 0:
            assert (r, c) in entered
            # Refilled in the same cycle only when the robot died there and left the cell.
            assert after == 0 or occupancy[r, c] == -1
        else:
            assert occupancy[r, c] == -1


def world_patch(world) -> np.ndarray:
    """Cells within ``cluster_radius`` of a patch centre (all cells when uniform)."""
    rows, cols = world.shape
    if not world.config.clusters:
        return np.ones((rows, cols), dtype=bool)
    r, c = np.indices((rows, cols))
    near = np.zeros((rows, cols), dtype=bool)
    for cr, cc in world.patch_centres.tolist():
        near |= np.maximum(abs(r - cr), abs(c - cc)) <= world.config.cluster_radius
    return near


@SETTINGS
@given(scenarios())
def test_invariants_hold_every_cycle(scenario):
    config, seed, move_lists, radius_lists = scenario
    world = FungusWorld(config, seed=seed)
    for moves, radii in zip(move_lists, radius_lists, strict=True):
        if world.done:
            break
        grid0, pos0, alive0 = world.grid.copy(), world.positions, world.alive
        result = world.step(actions(moves, radii))
        check_cycle(world, grid0, pos0, alive0, moves, result)
        assert len(result.percepts) == world.alive.sum()
        for p in result.percepts:
            assert config.min_radius <= p.radius <= config.max_radius
    metrics = world.metrics
    assert 0.0 <= metrics.efficiency <= 1.0
    assert all(0 <= m.life_expectancy <= world.cycle for m in metrics.robots)


def run(config, seed, move_lists, radius_lists):
    world = FungusWorld(config, seed=seed)
    history = []
    for moves, radii in zip(move_lists, radius_lists, strict=True):
        if world.done:
            break
        world.step(actions(moves, radii))
        history.append((world.positions, world.grid.copy(), world.energy))
    return world, history


@SETTINGS
@given(scenarios())
def test_one_seed_one_trajectory(scenario):
    a, history_a = run(*scenario)
    b, history_b = run(*scenario)
    for (pa, ga, ea), (pb, gb, eb) in zip(history_a, history_b, strict=True):
        assert np.array_equal(pa, pb) and np.array_equal(ga, gb) and np.array_equal(ea, eb)
    assert a.metrics.summary() == b.metrics.summary()
    assert np.array_equal(a.metrics.energy_trace, b.metrics.energy_trace)


def test_reset_with_a_seed_replays_the_world():
    config = WorldConfig(robots=5)
    world = FungusWorld(config, seed=11)
    grid, pos = world.grid.copy(), world.positions
    world.step([Action(Move.E)] * 5)
    world.reset(seed=11)
    assert np.array_equal(world.grid, grid) and np.array_equal(world.positions, pos)
    assert world.cycle == 0 and world.metrics.cycles == 0
    world.reset()
    assert not np.array_equal(world.grid, grid), "reset() continues the generator"
