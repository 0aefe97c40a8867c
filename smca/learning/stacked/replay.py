"""S replay memories as one set of arrays with a seed axis.

Each seed's ring has the slots, write position and count its own
:class:`~smca.learning.replay.ReplayMemory` would have, so a seed's memory can be read
out into (or filled from) an ordinary one and sampling draws the same rows.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from smca.learning.replay import ReplayMemory

COLUMNS = ReplayMemory._COLUMNS


class StackedReplay:
    """``seeds`` rings of ``capacity`` transitions (state, action, reward, next state,
    done), the seed along axis 0 of every column."""

    def __init__(self, seeds: int, capacity: int, state_shape: Sequence[int]) -> None:
        if capacity < 1:
            raise ValueError(f"capacity must be >= 1, got {capacity}")
        self.seeds, self.capacity = int(seeds), int(capacity)
        self.state_shape = tuple(int(n) for n in state_shape)
        s, c = self.seeds, self.capacity
        self.states = np.zeros((s, c, *self.state_shape), np.float32)
        self.actions = np.zeros((s, c), np.int64)
        self.rewards = np.zeros((s, c), np.float32)
        self.next_states = np.zeros((s, c, *self.state_shape), np.float32)
        self.dones = np.zeros((s, c), np.float32)
        self.next = np.zeros(s, np.int64)  # slot the next transition of each seed goes to
        self.size = np.zeros(s, np.int64)
        self.added = np.zeros(s, np.int64)

    def columns(self) -> dict[str, np.ndarray]:
        return {
            "states": self.states,
            "actions": self.actions,
            "rewards": self.rewards,
            "next_states": self.next_states,
            "dones": self.dones,
        }

    def add(self, seeds: np.ndarray, states, actions, rewards, next_states, dones) -> None:
        """One transition for each seed of ``seeds`` (rows of the other arguments)."""
        slots = self.next[seeds]
        self.states[seeds, slots] = states
        self.actions[seeds, slots] = actions
        self.rewards[seeds, slots] = rewards
        self.next_states[seeds, slots] = next_states
        self.dones[seeds, slots] = dones
        self.next[seeds] = (slots + 1) % self.capacity
        self.size[seeds] = np.minimum(self.size[seeds] + 1, self.capacity)
        self.added[seeds] += 1

    def draw(self, seeds: Sequence[int], batch_size: int, rngs) -> np.ndarray:
        """Each seed's minibatch rows, drawn from its own generator as
        :meth:`ReplayMemory.sample` draws them: (len(seeds), batch_size)."""
        index = np.empty((len(seeds), batch_size), np.int64)
        for row, seed in enumerate(seeds):
            index[row] = rngs[seed].integers(0, self.size[seed], size=batch_size)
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

    @property
    def nbytes_per_seed(self) -> int:
        """Bytes of one seed's columns: what its own :class:`ReplayMemory` allocates."""
        return sum(int(a[0].nbytes) for a in self.columns().values())

    # --- exchange with ordinary memories -----------------------------------------------

    def export(self, seed: int, memory: ReplayMemory) -> None:
        """Make ``memory`` hold seed ``seed``'s transitions, write position and count."""
        import torch

        size = int(self.size[seed])
        state = {
            name: torch.from_numpy(column[seed, :size].copy())
            for name, column in self.columns().items()
        }
        state["next"] = int(self.next[seed])
        state["added"] = int(self.added[seed])
        memory.load_state_dict(state)

    def load(self, seed: int, memory: ReplayMemory) -> None:
        """Take seed ``seed``'s ring from an ordinary memory of the same capacity."""
        if memory.capacity != self.capacity or memory.state_shape != self.state_shape:
            raise ValueError("the replay memory's capacity or state shape differ")
        size = len(memory)
        for name, column in self.columns().items():
            column[seed, :size] = memory._arrays[name][:size]
            column[seed, size:] = 0
        self.size[seed], self.next[seed] = size, memory._next
        self.added[seed] = memory.added
