"""The agriculture field: task robots on a plantation, coordinating over the radio.

One slot, in this order:

1. **Move.** Each robot's move is resolved for all robots at once, as in the classic
   world (no rocks, trees, border or two robots in one cell); a robot with an empty
   battery cannot move. Driving costs the radio's motion energy for the distance.
2. **Radio.** Every robot with a queued message (and battery, and power level > 0)
   sends the head of its queue to the nearest powered robot of the message's kind: with
   ``transmission="slot"`` (default, the link scenario's model) it streams for the whole
   slot at the link rate (the message and the slot's sensor data; delivered bits are the
   stream's expected goodput, the message's fate is its first packet's), with
   ``"packet"`` it sends one packet. All senders of the slot interfere with each other (a robot that
   sends cannot hear: its own signal swamps its receiver). A delivered message tells
   the receiving robot's crew (all robots of its kind pool what they are told) that a
   task is done on a cell; a failed one stays queued and is retried next slot, paying
   its transmit energy again. Messages made in a slot go out from the next slot.
3. **Work.** A robot that stays on a cell it knows is ready for its task works it one
   slot; when the cell's duration is reached the task is done there and the robot queues
   one message per successor task kind (a message per kind, to the nearest robot of
   that kind). Root tasks (no predecessors) are ready on every workable cell; a
   successor's cell is ready, for its crew, once messages that every predecessor is done
   there were delivered to it.
4. **Charge.** A robot on a charger cell recharges.

There is no medium access control beyond this: with many messages queued, several robots
send every slot, collide and retry, and the queue grows (slotted ALOHA without backoff).
A transmit-power learner that stays silent (level 0) in such slots is backing off.

Percepts use the kinds of :data:`~fungus_world.field.terrain.KIND_NAMES`: ``task`` and
``done`` from the robot's point of view (cells its crew knows are ready for its task;
cells where its task is done), ``charger``, ``rock`` and ``tree`` (both blocking),
``empty`` and ``border``.

The field (terrain, moisture, rocks, trees, chargers, the radio's shadowing map) is drawn
once from the construction seed; each :meth:`FieldWorld.reset` starts an episode with
fresh robot positions, full batteries and untouched cells.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import NamedTuple, Protocol

import numpy as np

from fungus_world.classic import movement
from fungus_world.field.config import FieldConfig
from fungus_world.field.links import co_channel, reachable_offsets, reposition_steps
from fungus_world.field.metrics import FieldMetrics
from fungus_world.field.terrain import (
    BLOCKING,
    BORDER_CODE,
    CHARGER,
    DONE,
    EMPTY,
    KIND_NAMES,
    TASK,
    TREE,
    build_map,
)
from fungus_world.radio import (
    RadioChannel,
    SlotChannel,
    move_energy_j,
    slot_transmit_energy_j,
    transmit_energy_j,
)
from smca.core import MOVES, Action, Move, Percept, RadioReading

LEGEND = MappingProxyType({name: code for code, name in enumerate(KIND_NAMES)})
_FOLIAGE_SAMPLES = ((np.arange(16) + 0.5) / 16)[:, None]
"""Where along a path its canopy depth is sampled (fractions of the path; (16, 1))."""


class SlotPolicy(Protocol):
    """What may act inside a slot with the world's own knowledge (the oracle arm)."""

    def repositions(self, world: FieldWorld) -> np.ndarray:
        """(robots,) the Move of each robot's repositioning step (0: none), chosen after
        the slot's task moves."""

    def levels(self, world: FieldWorld, slot: SlotChannel, mask: np.ndarray) -> np.ndarray:
        """(links,) the power level of each of the slot's transmissions, chosen from the
        slot's drawn channel; ``mask[i, j]``: transmission j interferes at receiver i."""


class _LiveLinks(NamedTuple):
    """The stream's links whose two robots have battery, and what follows from them."""

    senders: np.ndarray
    receivers: np.ndarray
    mask: np.ndarray
    """(links, links) co-channel interference among them."""
    ids: list[tuple[int, int]]
    """(sender, receiver) of each: the channel's fading ids."""
    incoming: np.ndarray
    """(robots,) live links into each robot."""
    sends: np.ndarray
    """(robots,) whether each robot sends on a live link."""


@dataclass
class Message:
    """ "Task ``task`` is done on ``cell``", for the crew of task kind ``to_kind``."""

    to_kind: int
    task: int
    cell: tuple[int, int]
    attempts: int = 0


@dataclass(frozen=True, eq=False)
class FieldStep:
    """What one slot did; arrays are indexed by robot."""

    cycle: int
    percepts: list[Percept] | None
    moved: np.ndarray
    transmitted: np.ndarray
    delivered: np.ndarray
    worked: np.ndarray
    motion_energy_j: np.ndarray
    """Energy each robot's task move cost this slot (J)."""
    repositioned: np.ndarray
    """Robots that made a repositioning step this slot."""
    reposition_energy_j: np.ndarray
    """Energy each robot's repositioning step cost this slot (J)."""
    finished: list[tuple[int, str, tuple[int, int]]]
    """(robot, task, cell) of each task finished this slot."""
    done: bool


class FieldWorld:
    """A plantation worked by ``config.n_robots`` robots of the configured task kinds.

    Robot ``i``'s task kind is ``kind_names[kinds[i]]``: robots are numbered task by task
    in config order.
    """

    def __init__(self, config: FieldConfig | None = None, seed: int | None = None) -> None:
        self.config = cfg = config if config is not None else FieldConfig()
        map_seq, channel_seq, episode_seq = np.random.SeedSequence(seed).spawn(3)
        self.map = build_map(cfg, np.random.default_rng(map_seq))
        self.task_names = cfg.task_names
        index = {name: i for i, name in enumerate(self.task_names)}
        graph = cfg.pipeline()
        self.predecessors = [
            tuple(index[p] for p in graph.predecessors(name)) for name in self.task_names
        ]
        self.successors = [
            tuple(index[s] for s in graph.successors(name)) for name in self.task_names
        ]
        self.kinds = np.repeat(np.arange(len(cfg.tasks)), [t.robots for t in cfg.tasks])
        self._kind_of: list[int] = self.kinds.tolist()
        self._crews = [np.flatnonzero(self.kinds == kind) for kind in range(len(cfg.tasks))]
        self._cell_h, self._cell_w = cfg.cell_size_m
        self._tree = self.map.cells == TREE
        self._tree_flat = self._tree.reshape(-1).astype(float)
        self._blocked_ring = np.ones((cfg.rows + 2, cfg.cols + 2), dtype=bool)
        self._blocked_ring[1:-1, 1:-1] = BLOCKING[self.map.cells]
        # the motion energy of a task move by each (row, col) step in -1..1, row-major
        steps = np.indices((3, 3)).reshape(2, -1).T - 1
        self._step_move_energy = move_energy_j(
            cfg.radio, np.hypot(steps[:, 0] * self._cell_h, steps[:, 1] * self._cell_w)
        )
        self.channel = RadioChannel(
            cfg.radio,
            cfg.size_m,
            cfg.size_m,
            np.random.default_rng(channel_seq),
            terrain=self.map.height_m,
            foliage_depth=self._foliage_depth if cfg.radio.foliage_enabled else None,
        )
        self._rng = np.random.default_rng(episode_seq)
        pad = cfg.radius
        self._pad = pad
        span = pad + np.arange(-cfg.radius, cfg.radius + 1)  # a window's padded rows
        self._window_rows, self._window_cols = span[None, :, None], span[None, None, :]
        self._static = np.full((cfg.rows + 2 * pad, cfg.cols + 2 * pad), BORDER_CODE, dtype=np.int8)
        self._static[pad:-pad, pad:-pad] = self.map.cells
        self._chargers = self.map.chargers
        self._work_energy = np.array([t.work_energy_j for t in cfg.tasks])
        self.links = cfg.links()
        self._n = k = cfg.n_robots  # the config's property sums its crews at each call
        self.link_sender = np.array([link.sender for link in self.links], dtype=np.int64)
        self.link_receiver = np.array([link.receiver for link in self.links], dtype=np.int64)
        self.co_channel = co_channel(self.links)
        self._link_ids = [(link.sender, link.receiver) for link in self.links]
        self._first_out = np.full(k, -1, dtype=np.int64)
        self._first_in = np.full(k, -1, dtype=np.int64)
        for i in reversed(range(len(self.links))):
            self._first_out[self.link_sender[i]] = i
            self._first_in[self.link_receiver[i]] = i
        # each power level's transmit power and slot energy (a slot looks its levels up)
        self._level_power = cfg.radio.tx_power_dbm(np.arange(cfg.power_levels + 1))
        # the config's derived numbers a slot reads (its properties compute them per call)
        self._slot_s, self._bits_per_slot = cfg.slot_s, cfg.bits_per_slot
        self._reach = cfg.reach_m + 1e-9
        self._max_level, self._default_level = cfg.power_levels, cfg.power_level
        self._rate_mbps = cfg.radio.bit_rate_bps / 1e6
        self._level_energy = self._slot_energy_j(self._level_power)
        self._steps = reposition_steps(cfg.reposition_m)
        self._step_energy = move_energy_j(cfg.radio, np.hypot(*self._steps.T))
        # every spot an antenna can stand on: the channel reads the maps there once
        cells = np.indices((cfg.rows, cfg.cols)).reshape(2, -1).T
        offsets = reachable_offsets(cfg.reposition_m, cfg.reach_m)
        self.channel.remember_points((self.metres(cells)[:, None, :] + offsets).reshape(-1, 2))
        self._live_links: dict[bytes, _LiveLinks] = {}
        self._nearest_charger: dict[tuple[int, int], tuple[int, int] | None] = {}
        self._readings: dict[tuple[float, float, bool], RadioReading] = {}
        self.reset()

    # --- geometry ---------------------------------------------------------------------------
    def metres(self, cells: np.ndarray) -> np.ndarray:
        """(..., 2) [row, col] cells -> (..., 2) [x, y] metres of the cell centres."""
        cells = np.asarray(cells, dtype=float)
        return np.stack(
            [(cells[..., 1] + 0.5) * self._cell_w, (cells[..., 0] + 0.5) * self._cell_h], -1
        )

    def antenna_xy(self, robots: np.ndarray | None = None) -> np.ndarray:
        """(n, 2) [x, y] metres of the robots' antennas: cell centre plus offset."""
        idx = np.arange(self._n) if robots is None else np.asarray(robots)
        return self.metres(self._pos[idx]) + self._offset[idx]

    def _foliage_depth(self, tx: np.ndarray, rx: np.ndarray) -> np.ndarray:
        """Canopy depth along each path: tree cells crossed (sampled at 16 points) times
        ``tree_canopy_m``."""
        cfg = self.config
        path = rx - tx
        # (samples, paths): each sample point's column and row, clipped to the field
        x = tx[:, 0] + _FOLIAGE_SAMPLES * path[:, 0]
        y = tx[:, 1] + _FOLIAGE_SAMPLES * path[:, 1]
        col = np.minimum(np.maximum((x / self._cell_w).astype(int), 0), cfg.cols - 1)
        row = np.minimum(np.maximum((y / self._cell_h).astype(int), 0), cfg.rows - 1)
        in_tree = self._tree_flat.take(row * cfg.cols + col)  # 1.0 on a tree cell
        share = np.add.reduce(in_tree, axis=0) / len(_FOLIAGE_SAMPLES)  # exact counts
        crossed = share * np.hypot(path[:, 0], path[:, 1]) / min(self._cell_h, self._cell_w)
        return crossed * cfg.tree_canopy_m

    # --- life cycle -------------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> list[Percept]:
        """A new episode: robots on random free cells, full batteries, untouched cells.
        ``seed`` reseeds the episode randomness (placement, fading, deliveries); the field
        itself stays that of the construction seed."""
        cfg = self.config
        if seed is not None:
            episode, channel = np.random.SeedSequence(seed).spawn(2)
            self._rng = np.random.default_rng(episode)
            self.channel.rng = np.random.default_rng(channel)
        self.channel.forget_links()
        k = cfg.n_robots
        n_tasks = len(cfg.tasks)
        free = np.flatnonzero(self.map.cells.reshape(-1) == EMPTY)
        chosen = self._rng.choice(free, size=k, replace=False)
        self._pos = np.stack(np.divmod(chosen, cfg.cols), axis=1).astype(np.int64)
        self._heading = self._rng.integers(1, len(MOVES), size=k)
        self._battery = np.full(k, cfg.battery_start * cfg.battery_capacity_j)
        self._progress = np.zeros((n_tasks, cfg.rows, cfg.cols), dtype=np.int64)
        self._done = np.zeros((n_tasks, cfg.rows, cfg.cols), dtype=bool)
        # _told[kind, task]: the crew of ``kind`` was told ``task`` is done on a cell.
        self._told = np.zeros((n_tasks, n_tasks, cfg.rows, cfg.cols), dtype=bool)
        self._queues: list[deque[Message]] = [deque() for _ in range(k)]
        noise = cfg.radio.noise_floor_dbm
        self._rssi = np.full(k, noise)
        self._sinr = np.full(k, cfg.sinr_floor_db)
        self._delivered = np.zeros(k, dtype=bool)
        self._fraction = np.zeros(k)
        self._transmitted = np.zeros(k, dtype=bool)
        self._last_failed = np.zeros(k, dtype=bool)
        self._move_failed = np.zeros(k, dtype=bool)
        # what each robot heard of the latest transmission addressed to it
        self._rx_rssi = np.full(k, noise)
        self._rx_sinr = np.full(k, cfg.sinr_floor_db)
        self._rx_delivered = np.zeros(k, dtype=bool)
        self._heard = np.zeros(k, dtype=bool)  # a transmission to it arrived last slot
        self._motion = np.zeros(k)
        self._offset = np.zeros((k, 2))
        self._moved = np.zeros(k, dtype=bool)
        self._last_level = np.zeros(k, dtype=np.int64)
        self._repositioned = np.zeros(k, dtype=bool)
        self._reposition_failed = np.zeros(k, dtype=bool)
        self._reposition_energy = np.zeros(k)
        self._completed_by = np.zeros(k, dtype=np.int64)
        self._knowledge_changed()
        self.cycle = 0
        self._metrics = FieldMetrics(robots=k, workable_cells=int(self.map.workable.sum()))
        self._battery_sum = 0.0
        self._battery_min = float(self._battery.min())
        return self.percepts()

    def place_robots(self, cells: Sequence[tuple[int, int]]) -> list[Percept]:
        """Put robot ``i`` on ``cells[i]`` (for scripted scenarios and tests); the cells
        must be distinct, inside the field and not rocks or trees."""
        cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        cfg = self.config
        if cells.shape[0] != cfg.n_robots:
            raise ValueError(f"need one cell per robot ({cfg.n_robots}), got {cells.shape[0]}")
        inside = (cells >= 0).all(axis=1) & (cells[:, 0] < cfg.rows) & (cells[:, 1] < cfg.cols)
        if not inside.all():
            raise ValueError("every robot's cell must lie inside the field")
        if BLOCKING[self.map.cells[cells[:, 0], cells[:, 1]]].any():
            raise ValueError("robots cannot stand on rocks or trees")
        if len({tuple(c) for c in cells.tolist()}) != len(cells):
            raise ValueError("two robots cannot share a cell")
        self._pos = cells.copy()
        self._offset[:] = 0.0
        return self.percepts()

    # --- knowledge --------------------------------------------------------------------------
    def ready_known(self, kind: int) -> np.ndarray:
        """(rows, cols) cells the crew of ``kind`` knows are ready for its task."""
        return self._ready(kind).copy()

    def knows_ready(self, kind: int, row: int, col: int) -> bool:
        """Whether the crew of ``kind`` knows cell (row, col) is ready for its task."""
        return bool(self._ready(kind)[row, col])

    def _ready(self, kind: int) -> np.ndarray:
        """:meth:`ready_known`, kept (read-only) until a task is done or a crew told."""
        ready = self._ready_of[kind]
        if ready is None:
            ready = self.map.workable & ~self._done[kind]
            for task in self.predecessors[kind]:
                ready &= self._told[kind, task]
            ready.setflags(write=False)
            self._ready_of[kind] = ready
        return ready

    def _knowledge_changed(self, kind: int | None = None) -> None:
        """Drop what was derived from the crew of ``kind``'s ``_done`` and ``_told``
        rows (they just changed; None: every crew's). A crew's ready cells, view and
        known work read its own rows only."""
        n_tasks = len(self.task_names)
        if kind is None:
            self._ready_of: list[np.ndarray | None] = [None] * n_tasks
            self._view_of: list[np.ndarray | None] = [None] * n_tasks
            self._known_of: list[dict[tuple[int, int], tuple]] = [{} for _ in range(n_tasks)]
        else:
            self._ready_of[kind] = self._view_of[kind] = None
            self._known_of[kind] = {}
        self._views_of: np.ndarray | None = None
        self._all_done: bool | None = None

    def ready_true(self, kind: int) -> np.ndarray:
        """(rows, cols) cells where every predecessor of ``kind`` is really done."""
        ready = self.map.workable & ~self._done[kind]
        for task in self.predecessors[kind]:
            ready &= self._done[task]
        return ready

    # --- one slot ---------------------------------------------------------------------------
    def step(
        self,
        actions: Sequence[Action | None],
        *,
        observe: bool = True,
        policy: SlotPolicy | None = None,
    ) -> FieldStep:
        """Advance one slot with ``actions[i]`` for robot ``i`` (``None``: stay, default
        power). Power levels must lie in 0..L. ``policy`` (the oracle) replaces the
        actions' repositioning steps, once the task moves are made, and the links' power
        levels, once the slot's channel is drawn."""
        cfg = self.config
        k = self._n
        if len(actions) != k:
            raise ValueError(f"step needs one action per robot ({k}), got {len(actions)}")
        moves = np.zeros(k, dtype=np.int64)
        repositions = np.zeros(k, dtype=np.int64)
        levels = np.full(k, self._default_level, dtype=np.int64)
        for i, action in enumerate(actions):
            if action is None:
                continue
            moves[i] = int(action.move)
            if action.reposition is not None:
                repositions[i] = int(Move(action.reposition))
            if action.power_level is not None:
                level = int(action.power_level)
                if not 0 <= level <= self._max_level:
                    raise ValueError(
                        f"robot {i}: power level {level} outside 0..{cfg.power_levels}"
                    )
                levels[i] = level
        powered = self._battery > 0
        moves[~powered] = 0
        moved = self._move(moves)
        if policy is not None:
            repositions = np.asarray(policy.repositions(self), dtype=np.int64)
        self._reposition(repositions, moved)
        self._heard[:] = False
        transmitted, delivered = self._radio(levels, policy)
        worked, finished = self._work(moves == 0)
        self._charge()
        self.cycle += 1
        m = self._metrics
        m.slots = self.cycle
        # np.mean's and np.min's reductions, without their wrappers
        self._battery_sum += float(np.add.reduce(self._battery) / k)
        self._battery_min = min(self._battery_min, float(np.minimum.reduce(self._battery)))
        m.stranded_robot_slots += int(np.count_nonzero(self._battery <= 0))
        return FieldStep(
            cycle=self.cycle,
            percepts=self.percepts() if observe else None,
            moved=moved,
            transmitted=transmitted,
            delivered=delivered,
            worked=worked,
            motion_energy_j=self._motion.copy(),
            repositioned=self._repositioned.copy(),
            reposition_energy_j=self._reposition_energy.copy(),
            finished=finished,
            done=self.done,
        )

    def _reposition(self, steps: np.ndarray, moved: np.ndarray) -> None:
        """Each robot that did not make a task move and has battery makes its
        repositioning step if it stays within reach of its cell's centre (links.py)."""
        reach = self._reach
        want = (steps != 0) & ~moved & (self._battery > 0)
        if not want.any():  # no step asked: nothing moves, nothing is charged
            k = self._n
            self._repositioned = np.zeros(k, dtype=bool)
            self._reposition_failed = np.zeros(k, dtype=bool)
            self._reposition_energy = np.zeros(k)
            self._metrics.reposition_energy_j += 0.0
            return
        target = self._offset + self._steps[steps]
        inside = np.logical_and.reduce(np.abs(target) <= reach, axis=1)
        done = want & inside
        energy = np.where(done, self._step_energy[steps], 0.0)
        self._battery = np.maximum(self._battery - energy, 0.0)
        self._offset[done] = target[done]
        self._repositioned = done
        self._reposition_failed = want & ~inside
        self._reposition_energy = energy
        self._metrics.reposition_energy_j += float(energy.sum())
        self._metrics.repositions += int(done.sum())

    def _move(self, moves: np.ndarray) -> np.ndarray:
        cfg, k = self.config, self._n
        tried = moves != 0
        if not tried.any():  # everyone stays: what the resolution would give, same draw
            self._rng.permutation(k)
            self._motion = np.zeros(k)
            self._moved = np.zeros(k, dtype=bool)
            self._move_failed = np.zeros(k, dtype=bool)
            self._metrics.motion_energy_j += 0.0
            return self._moved
        target = self._pos + movement.OFFSETS[moves]
        # outside the field or onto a rock or tree: the ring of blocked cells around it
        legal = ~self._blocked_ring[target[:, 0] + 1, target[:, 1] + 1]
        target[~legal] = self._pos[~legal]
        start = self._pos[:, 0] * cfg.cols + self._pos[:, 1]
        want = target[:, 0] * cfg.cols + target[:, 1]
        final = movement.resolve(start, want, self._rng.permutation(k))
        moved = final != start
        arrived = np.stack(np.divmod(final, cfg.cols), axis=1)
        step = arrived - self._pos
        energy = self._step_move_energy.take((step[:, 0] + 1) * 3 + step[:, 1] + 1)
        self._motion = energy
        self._battery = np.maximum(self._battery - energy, 0.0)
        self._pos = arrived
        self._offset[moved] = 0.0  # a task move arrives at the cell's centre
        self._moved = moved
        self._heading[tried] = moves[tried]
        self._move_failed = tried & ~moved
        self._metrics.motion_energy_j += float(energy.sum())
        self._metrics.moves += int(moved.sum())
        return moved

    def _slot_energy_j(self, power_dbm: np.ndarray) -> np.ndarray:
        """What a slot's transmission at ``power_dbm`` costs its sender."""
        cfg = self.config
        if cfg.transmission == "packet":
            return slot_transmit_energy_j(cfg.radio, power_dbm)
        radio = cfg.radio  # the sender streams for the whole slot (the link's model)
        return transmit_energy_j(
            power_dbm, cfg.slot_s, radio.pa_efficiency, radio.circuit_power_w, cfg.slot_s
        )

    def _receiver(self, sender: int, kind: int) -> int | None:
        """The nearest powered robot of ``kind`` other than ``sender`` (lowest index on ties)."""
        crew = np.flatnonzero((self.kinds == kind) & (self._battery > 0))
        crew = crew[crew != sender]
        if crew.size == 0:
            return None
        d = np.hypot(*(self._pos[crew] - self._pos[sender]).T)
        return int(crew[np.argmin(d)])

    def _slot_links(self, levels: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(senders, receivers, interference mask) of the slot's transmissions. Stream:
        every link of the pipeline whose two robots have battery (silent ones too, so a
        slot draws the same channel numbers whatever the levels); otherwise every robot
        with a queued message, battery and a level above 0, to the nearest robot of the
        message's kind, all interfering."""
        battery = self._battery
        if self.config.transmission == "stream":
            live = self._live()
            return live.senders, live.receivers, live.mask
        senders, receivers = [], []
        for i in range(self._n):
            if self._queues[i] and battery[i] > 0 and levels[i] > 0:
                receiver = self._receiver(i, self._queues[i][0].to_kind)
                if receiver is not None:
                    senders.append(i)
                    receivers.append(receiver)
        s = np.array(senders, dtype=np.int64)
        return s, np.array(receivers, dtype=np.int64), ~np.eye(len(s), dtype=bool)

    def _live(self) -> _LiveLinks:
        """The stream's live links (both robots with battery), kept per set of live links."""
        alive = (self._battery[self.link_sender] > 0) & (self._battery[self.link_receiver] > 0)
        key = alive.tobytes()
        live = self._live_links.get(key)
        if live is None:
            senders, receivers = self.link_sender[alive], self.link_receiver[alive]
            incoming = np.zeros(self._n, dtype=np.int64)
            np.add.at(incoming, receivers, 1)
            sends = np.zeros(self._n, dtype=bool)
            sends[senders] = True
            live = _LiveLinks(
                senders,
                receivers,
                self.co_channel[np.ix_(alive, alive)],
                [(int(a), int(b)) for a, b in zip(senders, receivers, strict=True)],
                incoming,
                sends,
            )
            for array in (senders, receivers, live.mask, incoming, sends):
                array.setflags(write=False)
            if len(self._live_links) >= 4096:  # many robots dying and recharging: bounded
                self._live_links.clear()
            self._live_links[key] = live
        return live

    def _message(self, sender: int, receiver: int) -> Message | None:
        """The message a transmission from ``sender`` to ``receiver`` carries: the first
        queued for the receiver's kind (stream), or the head of the queue."""
        queue = self._queues[sender]
        if self.config.transmission != "stream":
            return queue[0]
        kind = int(self.kinds[receiver])
        return next((message for message in queue if message.to_kind == kind), None)

    def _radio(
        self, levels: np.ndarray, policy: SlotPolicy | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        cfg, k = self.config, self._n
        transmitted = np.zeros(k, dtype=bool)
        delivered = np.zeros(k, dtype=bool)
        self._transmitted[:] = False
        self._last_level[:] = 0
        self._fraction[:] = 0.0
        if cfg.transmission == "stream":
            live = self._live()
            s, r, mask, ids = live.senders, live.receivers, live.mask, live.ids
        else:
            s, r, mask = self._slot_links(levels)
            ids = [(int(a), int(b)) for a, b in zip(s, r, strict=True)]
        if not len(s):
            return transmitted, delivered
        antennas = self.antenna_xy()
        tx_xy = antennas[s]
        slot = self.channel.draw_slot(
            tx_xy, antennas[r], tx_xy, link_ids=ids, interference_mask=mask, dt_s=self._slot_s
        )
        level = levels[s] if policy is None else np.asarray(policy.levels(self, slot, mask))
        sending = level > 0
        integral = level.dtype.kind in "iu" and level.shape == s.shape
        if integral and 0 <= level.min() <= level.max() <= self._max_level:
            power, energy = self._level_power[level], self._level_energy[level]
        else:  # what the radio makes of other levels (and its refusal of those out of range)
            power = cfg.radio.tx_power_dbm(level)
            energy = self._slot_energy_j(power)
        result = slot.measure(power, power)
        self._last_level[s] = level
        energy = np.where(sending, energy, 0.0)
        np.subtract.at(self._battery, s, energy)
        np.maximum(self._battery, 0.0, out=self._battery)
        m = self._metrics
        sends, oks = sending.tolist(), result.delivered.tolist()
        m.transmit_energy_j += float(energy.sum())
        m.transmissions_attempted += sum(sends)
        m.power_level_sum += sum(v for v, on in zip(level.tolist(), sends, strict=True) if on)
        m.transmissions_succeeded += sum(ok and on for ok, on in zip(oks, sends, strict=True))
        if cfg.transmission == "packet":
            m.delivered_bits += float(result.delivered_bits[sending].sum())
        else:  # expected goodput of the slot's stream
            m.delivered_bits += self._bits_per_slot * float(
                result.success_probability[sending].sum()
            )
        rssis, sinrs = result.rssi_dbm.tolist(), result.sinr_db.tolist()
        fractions = result.success_probability.tolist()
        floor = cfg.sinr_floor_db
        for j in reversed(range(len(ids))):  # the first link of a robot sets its readings
            if not sends[j]:
                continue
            i, rx = ids[j]
            ok = oks[j]
            message = self._message(i, rx)
            if message is not None:
                if message.attempts > 0:
                    m.retries += 1
                message.attempts += 1
                if ok:
                    self._queues[i].remove(message)
                    self._told[message.to_kind, message.task][message.cell] = True
                    self._knowledge_changed(message.to_kind)
                    m.messages_delivered += 1
            rssi, sinr = rssis[j], max(sinrs[j], floor)
            transmitted[i] = True
            delivered[i] = ok
            self._rssi[i] = rssi
            self._sinr[i] = sinr
            self._delivered[i] = ok
            self._fraction[i] = fractions[j]
            self._last_failed[i] = not ok
            self._heard[rx] = True
            self._rx_rssi[rx] = rssi
            self._rx_sinr[rx] = sinr
            self._rx_delivered[rx] = ok
        self._transmitted[:] = transmitted
        return transmitted, delivered

    def _work(self, staying: np.ndarray) -> tuple[np.ndarray, list]:
        cfg = self.config
        worked = np.zeros(self._n, dtype=bool)
        finished = []
        for i in np.flatnonzero(staying & (self._battery > 0)).tolist():
            kind = self._kind_of[i]
            r, c = self._pos[i].tolist()
            if not self._ready(kind)[r, c]:
                continue
            worked[i] = True
            energy = min(float(self._work_energy[kind]), float(self._battery[i]))
            self._battery[i] -= energy
            self._metrics.work_energy_j += energy
            self._progress[kind, r, c] += 1
            if self._progress[kind, r, c] >= self.map.durations[kind, r, c]:
                self._done[kind, r, c] = True
                self._knowledge_changed(kind)
                self._completed_by[i] += 1
                finished.append((i, self.task_names[kind], (r, c)))
                for succ in self.successors[kind]:
                    if cfg.tasks[succ].robots > 0:
                        self._queues[i].append(Message(succ, kind, (r, c)))
                        self._metrics.messages_created += 1
        return worked, finished

    def _charge(self) -> None:
        cfg = self.config
        on = self.map.cells[self._pos[:, 0], self._pos[:, 1]] == CHARGER
        if not on.any():
            return
        before = self._battery[on]
        after = np.minimum(before + cfg.charge_power_w * cfg.slot_s, cfg.battery_capacity_j)
        self._battery[on] = after
        self._metrics.charged_energy_j += float((after - before).sum())

    # --- perception -------------------------------------------------------------------------
    def _views(self) -> np.ndarray:
        """(kinds, rows + 2 pad, cols + 2 pad) padded cell-kind grid of each task kind's
        point of view (read-only, kept until the knowledge changes)."""
        if self._views_of is not None:
            return self._views_of
        pad = self._pad
        for kind, view in enumerate(self._view_of):
            if view is None:
                view = self._static.copy()
                inner = view[pad:-pad, pad:-pad]
                inner[self._ready(kind)] = TASK
                inner[self._done[kind] & self.map.workable] = DONE
                self._view_of[kind] = view
        self._views_of = np.stack(self._view_of)
        self._views_of.setflags(write=False)
        return self._views_of

    def _known_work(self, kind: int, robots: list[int]) -> list[tuple]:
        """(nearest offset, every offset) of the cells the crew of ``kind`` knows are
        ready, from each of ``robots``' cells (None, () without any), kept per cell until
        the knowledge changes."""
        keys = [tuple(self._pos[i].tolist()) for i in robots]
        known = self._known_of[kind]
        missing = [j for j, key in enumerate(keys) if key not in known]
        if missing:
            cells = np.argwhere(self._ready(kind))
            if not len(cells):
                for j in missing:
                    known[keys[j]] = (None, ())
            else:
                at = self._pos[[robots[j] for j in missing]]
                delta = cells[None, :, :] - at[:, None, :]  # (robots, cells, 2)
                best = _nearest_rows(delta)
                for row, j in enumerate(missing):
                    known[keys[j]] = (best[row], tuple(map(tuple, delta[row].tolist())))
        return [known[key] for key in keys]

    def _charger_offsets(self) -> list[tuple[int, int] | None]:
        """Each robot's offset to its nearest charger (None without chargers), kept per cell."""
        if not len(self._chargers):
            return [None] * self._n
        positions = self._pos.tolist()
        kept = self._nearest_charger
        missing = [i for i, cell in enumerate(positions) if tuple(cell) not in kept]
        if missing:
            delta = self._chargers[None, :, :] - self._pos[missing][:, None, :]
            for i, best in zip(missing, _nearest_rows(delta), strict=True):
                kept[tuple(positions[i])] = best
        return [kept[tuple(cell)] for cell in positions]

    def percepts(self) -> list[Percept]:
        """One percept per robot, in robot order. ``extras``: ``robot`` (index), ``task``
        (its kind's name), ``pending_messages``, ``transmitted`` (it sent last slot),
        ``last_tx_failed`` (its latest transmission failed), ``move_failed``,
        ``on_charger``, ``nearest_task`` and ``nearest_charger`` ((dr, dc) offsets of the
        nearest cell it knows is ready for its task, and of the nearest charger, or None),
        ``known_tasks`` (offsets of every cell its crew knows is ready for its task),
        ``delivered_rate_mbps`` (stream: the rate its last slot's stream delivered, as the
        receiver's acknowledgement on the feedback channel reports it: the link rate times
        the slot's packet success probability; None otherwise), ``incoming``
        (transmissions waiting for it now: its live links as a receiver in the stream
        mode, else queued messages whose receiver it is), ``sends`` (it
        transmits this slot at a level above 0), ``repositioned`` and
        ``reposition_failed`` (its repositioning step of last slot was made, or refused
        at the edge of its reach), ``heard`` (a transmission addressed to it arrived
        last slot) and ``reception`` (its reading of the latest such transmission: RSSI,
        SINR, delivered)."""
        cfg, pad, r = self.config, self._pad, self.config.radius
        k = self._n
        views = self._views()
        occupancy = np.full(self._static.shape, -1, dtype=np.int64)
        occupancy[self._pos[:, 0] + pad, self._pos[:, 1] + pad] = np.arange(k)
        # every robot's windows in one fancy index each (rows of the batch, read-only)
        rows = self._pos[:, 0, None, None] + self._window_rows
        cols = self._pos[:, 1, None, None] + self._window_cols
        windows = views[self.kinds[:, None, None], rows, cols]
        robots = occupancy[rows, cols] >= 0
        robots[:, r, r] = False
        blocked = BLOCKING[windows]
        for array in (windows, robots, blocked):
            array.setflags(write=False)
        nearest_task: list[tuple[int, int] | None] = [None] * k
        known: list[tuple[tuple[int, int], ...]] = [()] * k
        for kind, crew in enumerate(self._crews):
            if not len(crew):
                continue
            members = crew.tolist()
            for i, (nearest, offsets) in zip(members, self._known_work(kind, members), strict=True):
                nearest_task[i] = nearest
                known[i] = offsets
        nearest_charger = self._charger_offsets()
        if cfg.transmission == "stream":
            live = self._live()
            incoming, sends = live.incoming.tolist(), live.sends.tolist()
        else:
            incoming, sends = self.incoming().tolist(), self.sends().tolist()
        on_charger = (self.map.cells[self._pos[:, 0], self._pos[:, 1]] == CHARGER).tolist()
        stream = cfg.transmission == "stream"
        rate = self._rate_mbps
        kinds = self.kinds.tolist()
        positions = self._pos.tolist()
        heading = self._heading.tolist()
        battery = self._battery.tolist()
        completed = self._completed_by.tolist()
        queued = [len(q) for q in self._queues]
        transmitted = self._transmitted.tolist()
        fraction = self._fraction.tolist()
        last_failed = self._last_failed.tolist()
        move_failed = self._move_failed.tolist()
        repositioned = self._repositioned.tolist()
        reposition_failed = self._reposition_failed.tolist()
        heard = self._heard.tolist()
        rx_rssi, rx_sinr = self._rx_rssi.tolist(), self._rx_sinr.tolist()
        rx_delivered = self._rx_delivered.tolist()
        rssi, sinr, delivered = self._rssi.tolist(), self._sinr.tolist(), self._delivered.tolist()
        out = []
        for i in range(k):
            kind = kinds[i]
            row, col = positions[i]
            extras = {
                "robot": i,
                "task": self.task_names[kind],
                "pending_messages": queued[i],
                "transmitted": transmitted[i],
                "delivered_rate_mbps": rate * fraction[i] if stream else None,
                "last_tx_failed": last_failed[i],
                "move_failed": move_failed[i],
                "on_charger": on_charger[i],
                "nearest_task": nearest_task[i],
                "nearest_charger": nearest_charger[i],
                "known_tasks": known[i],
                "incoming": incoming[i],
                "sends": sends[i],
                "repositioned": repositioned[i],
                "reposition_failed": reposition_failed[i],
                "heard": heard[i],
                "reception": self._reading(rx_rssi[i], rx_sinr[i], rx_delivered[i]),
            }
            out.append(
                Percept(
                    cycle=self.cycle,
                    position=(row, col),
                    heading=MOVES[heading[i]],
                    energy=battery[i],
                    energy_cap=cfg.battery_capacity_j,
                    diseased=False,
                    window=windows[i],
                    blocked=blocked[i],
                    robots=robots[i],
                    legend=LEGEND,
                    radius=r,
                    score=float(completed[i]),
                    radio=self._reading(rssi[i], sinr[i], delivered[i]),
                    extras=MappingProxyType(extras),
                )
            )
        return out

    def _reading(self, rssi_dbm: float, sinr_db: float, delivered: bool) -> RadioReading:
        """A RadioReading of these values, one object per values seen (a reading is an
        immutable value, and most robots report last slot's unchanged)."""
        if not (rssi_dbm and sinr_db):  # a zero: 0.0 and -0.0 would share a key
            return RadioReading(rssi_dbm, sinr_db, delivered)
        key = (rssi_dbm, sinr_db, delivered)
        reading = self._readings.get(key)
        if reading is None:
            reading = RadioReading(rssi_dbm, sinr_db, delivered)
            if len(self._readings) > 4096:
                self._readings.clear()
            self._readings[key] = reading
        return reading

    def incoming(self) -> np.ndarray:
        """(robots,) transmissions waiting for each robot now: the links to it whose two
        robots have battery (stream), or queued messages at the head of a queue whose
        receiver it is."""
        if self.config.transmission == "stream":
            return self._live().incoming.copy()
        count = np.zeros(self._n, dtype=np.int64)
        for i, queue in enumerate(self._queues):
            if queue and self._battery[i] > 0:
                receiver = self._receiver(i, queue[0].to_kind)
                if receiver is not None:
                    count[receiver] += 1
        return count

    def sends(self) -> np.ndarray:
        """(robots,) whether each robot transmits this slot if its level is above 0: it
        has a live link to stream on (stream), or a queued message and battery."""
        if self.config.transmission == "stream":
            return self._live().sends.copy()
        return np.array([bool(q) for q in self._queues]) & (self._battery > 0)

    @property
    def moved_last(self) -> np.ndarray:
        """(robots,) whether each robot made a task move in the latest slot."""
        return self._moved.copy()

    @property
    def last_levels(self) -> np.ndarray:
        """(robots,) the power level of each robot's latest transmission (0: none)."""
        return self._last_level.copy()

    @property
    def offsets(self) -> np.ndarray:
        """(robots, 2) each antenna's [x, y] offset from its cell's centre (m)."""
        return self._offset.copy()

    # --- state ------------------------------------------------------------------------------
    @property
    def n_robots(self) -> int:
        return self._n

    @property
    def positions(self) -> np.ndarray:
        return self._pos.copy()

    @property
    def battery(self) -> np.ndarray:
        return self._battery.copy()

    @property
    def task_done(self) -> np.ndarray:
        """(n_tasks, rows, cols) True where a task is done (read-only copy)."""
        return self._done.copy()

    @property
    def progress(self) -> np.ndarray:
        """(n_tasks, rows, cols) slots of work each cell has had for each task."""
        return self._progress.copy()

    def told(self, kind: int, task: int) -> np.ndarray:
        """(rows, cols) cells the crew of ``kind`` was told ``task`` is done on."""
        return self._told[kind, task].copy()

    def pending(self, robot: int) -> list[Message]:
        """Robot ``robot``'s queued messages, head first."""
        return list(self._queues[robot])

    @property
    def done(self) -> bool:
        """Every task is done on every workable cell."""
        if self._all_done is None:
            self._all_done = bool(self._done[:, self.map.workable].all())
        return self._all_done

    @property
    def metrics(self) -> FieldMetrics:
        """A snapshot of the episode's metrics so far."""
        m = self._metrics
        snapshot = FieldMetrics(**{**m.__dict__})
        snapshot.cells_completed = {
            name: int(self._done[i].sum()) for i, name in enumerate(self.task_names)
        }
        snapshot.cells_finished = int(self._done.all(axis=0).sum())
        snapshot.messages_pending = sum(len(q) for q in self._queues)
        snapshot.battery_mean_j = (
            self._battery_sum / self.cycle if self.cycle else float(self._battery.mean())
        )
        snapshot.battery_min_j = self._battery_min
        return snapshot


def _nearest_rows(delta: np.ndarray) -> list[tuple[int, int]]:
    """The nearest of each row of ``delta`` (robots, cells, 2) offsets by moves
    (Chebyshev), then straight distance; the first on ties."""
    moves = np.abs(delta).max(axis=2)
    score = moves * 1e6 + (delta**2).sum(axis=2)
    best = delta[np.arange(len(delta)), np.argmin(score, axis=1)]
    return list(map(tuple, best.tolist()))
