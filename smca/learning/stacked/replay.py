"""S replay memories as one set of arrays with a seed axis.

Each seed's memory has the slots, write position and count its own
:class:`~smca.learning.replay.ReplayMemory` would have, so a seed's memory can be read
out into (or filled from) an ordinary one and sampling draws the same rows. A ring
(``capacity``) is allocated whole; an unbounded memory (``capacity=None``, the paper's
E) keeps every transition and grows each seed's rows as its own memory would (1024
first, then doubling, refused past ``max_learner_bytes`` with the same message), the
shared arrays holding the longest seed's rows.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from smca.learning.replay import FIRST_ALLOCATION, ReplayMemory
from smca.limits import current_limits, over_limit

COLUMNS = ReplayMemory._COLUMNS


class StackedReplay:
    """``seeds`` memories of ``capacity`` transitions each (None: unbounded) of (state,
    action, reward, next state, done), the seed along axis 0 of every column."""

    def __init__(self, seeds: int, capacity: int | None, state_shape: Sequence[int]) -> None:
        if capacity is not None and capacity < 1:
            raise ValueError(f"capacity must be >= 1 (or None: unbounded), got {capacity}")
        self.seeds = int(seeds)
        self.capacity = None if capacity is None else int(capacity)
        self.state_shape = tuple(int(n) for n in state_shape)
        first = FIRST_ALLOCATION if self.capacity is None else self.capacity
        self.rows = np.full(self.seeds, first, np.int64)  # each seed's own allocation
        self.next = np.zeros(self.seeds, np.int64)  # slot the next transition goes to
        self.size = np.zeros(self.seeds, np.int64)
        self.added = np.zeros(self.seeds, np.int64)
        self._allocate(first)

    @property
    def bounded(self) -> bool:
        return self.capacity is not None

    @property
    def transition_bytes(self) -> int:
        """Bytes of one stored transition over all columns (as :class:`ReplayMemory`)."""
        return sum(int(a.itemsize * np.prod(a.shape[2:])) for a in self.columns().values())

    def _allocate(self, rows: int) -> None:
        """Columns of ``rows`` transitions per seed, the stored ones copied over."""
        s, shape = self.seeds, self.state_shape
        columns = {
            "states": np.zeros((s, rows, *shape), np.float32),
            "actions": np.zeros((s, rows), np.int64),
            "rewards": np.zeros((s, rows), np.float32),
            "next_states": np.zeros((s, rows, *shape), np.float32),
            "dones": np.zeros((s, rows), np.float32),
        }
        old = getattr(self, "states", None)
        if old is not None:
            kept = min(old.shape[1], rows)
            for name, column in self.columns().items():
                columns[name][:, :kept] = column[:, :kept]
        self.states, self.actions = columns["states"], columns["actions"]
        self.rewards, self.next_states = columns["rewards"], columns["next_states"]
        self.dones = columns["dones"]

    def columns(self) -> dict[str, np.ndarray]:
        return {
            "states": self.states,
            "actions": self.actions,
            "rewards": self.rewards,
            "next_states": self.next_states,
            "dones": self.dones,
        }

    def _grow(self, seeds: np.ndarray) -> None:
        """Double the rows of the unbounded memories of ``seeds`` (all full), within
        ``max_learner_bytes``, as :meth:`ReplayMemory._grow` does for one."""
        limit = current_limits().max_learner_bytes
        size = self.transition_bytes
        for i in seeds.tolist():
            held = int(self.rows[i])
            rows = 2 * held
            if rows * size > limit:
                rows = limit // size
                if rows <= held:
                    raise MemoryError(
                        over_limit(
                            f"an unbounded replay memory E of {held + 1} transitions",
                            (held + 1) * size,
                            "max_learner_bytes",
                        )
                    )
            self.rows[i] = rows
        longest = int(self.rows.max())
        if longest > self.states.shape[1]:
            self._allocate(longest)

    def add(self, seeds: np.ndarray, states, actions, rewards, next_states, dones) -> None:
        """One transition for each seed of ``seeds`` (rows of the other arguments)."""
        slots = self.next[seeds]
        if self.capacity is None:
            full = slots == self.rows[seeds]
            if full.any():
                self._grow(seeds[full])
        self.states[seeds, slots] = states
        self.actions[seeds, slots] = actions
        self.rewards[seeds, slots] = rewards
        self.next_states[seeds, slots] = next_states
        self.dones[seeds, slots] = dones
        if self.capacity is None:
            self.next[seeds] = self.size[seeds] = slots + 1
        else:
            self.next[seeds] = (slots + 1) % self.capacity
            self.size[seeds] = np.minimum(self.size[seeds] + 1, self.capacity)
        self.added[seeds] += 1

    def draw(self, seeds: Sequence[int], batch_size: int, rngs) -> np.ndarray:
        """Each seed's minibatch rows, drawn from its own generator as
        :meth:`ReplayMemory.sample` draws them: (len(seeds), batch_size)."""
        index = np.empty((len(seeds), batch_size), np.int64)
        sizes = self.size
        for row, seed in enumerate(seeds):
            index[row] = rngs[seed].integers(0, sizes[seed], size=batch_size)
        return index

    def gather(self, seeds: np.ndarray, index: np.ndarray) -> tuple[np.ndarray, ...]:
        """The columns of the rows ``index`` (one row of ``index`` per seed)."""
        rows = seeds[:, None]
        return (
            self.states[rows, index],
            self.actions[rows, index],
            self.rewards[rows, index],
            self.next_states[rows, index],
            self.dones[rows, index],
        )

    def nbytes(self, seed: int) -> int:
        """Bytes of seed ``seed``'s memory as its own :class:`ReplayMemory` reports them:
        a ring's whole columns, the transitions an unbounded memory holds."""
        if self.capacity is None:
            return int(self.size[seed]) * self.transition_bytes
        return self.capacity * self.transition_bytes

    def filled_bytes(self, seed: int) -> int:
        return int(self.size[seed]) * self.transition_bytes

    # --- exchange with ordinary memories -----------------------------------------------

    def export(self, seed: int, memory: ReplayMemory) -> None:
        """Make ``memory`` hold seed ``seed``'s transitions, write position and count (an
        unbounded one with the rows the seed's own memory would have allocated)."""
        import torch

        size = int(self.size[seed])
        state = {
            name: torch.from_numpy(column[seed, :size].copy())
            for name, column in self.columns().items()
        }
        state["next"] = int(self.next[seed])
        state["added"] = int(self.added[seed])
        memory.load_state_dict(state)
        if self.capacity is None and memory._rows != int(self.rows[seed]):
            memory._allocate(int(self.rows[seed]))

    def load(self, seed: int, memory: ReplayMemory) -> None:
        """Take seed ``seed``'s memory from an ordinary one of the same capacity."""
        if memory.capacity != self.capacity or memory.state_shape != self.state_shape:
            raise ValueError("the replay memory's capacity or state shape differ")
        size = len(memory)
        if self.capacity is None:
            self.rows[seed] = memory._rows
            if memory._rows > self.states.shape[1]:
                self._allocate(memory._rows)
        for name, column in self.columns().items():
            column[seed, :size] = memory._arrays[name][:size]
            column[seed, size:] = 0
        self.size[seed], self.next[seed] = size, memory._next
        self.added[seed] = memory.added
