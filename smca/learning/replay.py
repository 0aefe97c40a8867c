"""Experience replay: a bounded ring buffer of transitions, sampled uniformly.

The columns are preallocated numpy arrays and, sharing their memory, torch tensors: a
transition is written with cheap numpy assignments, and a minibatch is one torch index
op per column. The buffer holds ``capacity`` transitions; once full, each new one
overwrites the oldest.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import torch


class ReplayBatch(NamedTuple):
    """A minibatch of transitions as torch tensors, the batch along dimension 0."""

    states: torch.Tensor
    actions: torch.Tensor
    rewards: torch.Tensor
    next_states: torch.Tensor
    dones: torch.Tensor


class ReplayMemory:
    """``capacity`` transitions (state, action, reward, next_state, done).

    States are float32 arrays of ``state_shape``; actions int64; rewards float32; dones
    float32 (1.0 = terminal), so that ``1 - dones`` masks the bootstrap directly.
    """

    _COLUMNS = ("states", "actions", "rewards", "next_states", "dones")

    def __init__(self, capacity: int, state_shape: Sequence[int]) -> None:
        if capacity < 1:
            raise ValueError(f"capacity must be >= 1, got {capacity}")
        self.capacity = int(capacity)
        self.state_shape = tuple(int(n) for n in state_shape)
        self._arrays = {
            "states": np.zeros((self.capacity, *self.state_shape), np.float32),
            "actions": np.zeros(self.capacity, np.int64),
            "rewards": np.zeros(self.capacity, np.float32),
            "next_states": np.zeros((self.capacity, *self.state_shape), np.float32),
            "dones": np.zeros(self.capacity, np.float32),
        }
        self._tensors = {name: torch.from_numpy(a) for name, a in self._arrays.items()}
        self._states = self._arrays["states"]
        self._actions = self._arrays["actions"]
        self._rewards = self._arrays["rewards"]
        self._next_states = self._arrays["next_states"]
        self._dones = self._arrays["dones"]
        self._next = 0  # slot the next transition goes to
        self._size = 0
        self.added = 0  # transitions ever added

    def __len__(self) -> int:
        return self._size

    def add(
        self,
        state: np.ndarray,
        action: int,
        reward: float,
        next_state: np.ndarray,
        done: bool = False,
    ) -> None:
        """Store one transition, overwriting the oldest when full."""
        i = self._next
        self._states[i] = state
        self._actions[i] = action
        self._rewards[i] = reward
        self._next_states[i] = next_state
        self._dones[i] = done
        self._next = (i + 1) % self.capacity
        self._size = min(self._size + 1, self.capacity)
        self.added += 1

    def sample(self, batch_size: int, rng: np.random.Generator) -> ReplayBatch:
        """``batch_size`` transitions drawn uniformly, with replacement, using ``rng``."""
        if self._size == 0:
            raise ValueError("cannot sample from an empty replay memory")
        index = torch.from_numpy(rng.integers(0, self._size, size=batch_size))
        t = self._tensors
        return ReplayBatch(  # index_select: the same rows as t[index], with less overhead
            torch.index_select(t["states"], 0, index),
            torch.index_select(t["actions"], 0, index),
            torch.index_select(t["rewards"], 0, index),
            torch.index_select(t["next_states"], 0, index),
            torch.index_select(t["dones"], 0, index),
        )

    def sample_arrays(
        self, batch_size: int, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`sample` as numpy arrays (the same draw from ``rng``, the same rows)."""
        if self._size == 0:
            raise ValueError("cannot sample from an empty replay memory")
        index = rng.integers(0, self._size, size=batch_size)
        return (
            self._states[index],
            self._actions[index],
            self._rewards[index],
            self._next_states[index],
            self._dones[index],
        )

    @property
    def nbytes(self) -> int:
        """Bytes of the preallocated columns (the torch tensors share this memory)."""
        return sum(int(a.nbytes) for a in self._arrays.values())

    @property
    def filled_bytes(self) -> int:
        """Bytes of the transitions stored so far (the rest is allocated, still empty)."""
        return self.nbytes * self._size // self.capacity

    # --- checkpoints ---------------------------------------------------------------------

    def state_dict(self) -> dict[str, torch.Tensor | int]:
        """The stored transitions in slot order and the write position, as plain tensors
        and ints (for ``torch.save``); restoring them resumes sampling exactly."""
        state: dict[str, torch.Tensor | int] = {
            name: torch.from_numpy(self._arrays[name][: self._size].copy())
            for name in self._COLUMNS
        }
        state["next"] = self._next
        state["added"] = self.added
        return state

    def load_state_dict(self, state: dict[str, torch.Tensor | int]) -> None:
        """Replace the contents with ``state`` from :meth:`state_dict` of a memory of the
        same capacity and state shape."""
        columns = [state[name] for name in self._COLUMNS]
        size, next_slot = len(columns[0]), int(state["next"])
        for name, column in zip(self._COLUMNS, columns, strict=True):
            expected = self._tensors[name]
            shape_ok = isinstance(column, torch.Tensor) and column.shape[1:] == expected.shape[1:]
            if not shape_ok or column.dtype != expected.dtype or len(column) != size:
                raise ValueError(f"replay column {name!r} has the wrong dtype or shape")
        full = size == self.capacity
        if size > self.capacity or not (
            0 <= next_slot < self.capacity if full else next_slot == size
        ):
            raise ValueError(
                f"replay of {size} transitions, next slot {next_slot}, "
                f"does not fit capacity {self.capacity}"
            )
        for name, column in zip(self._COLUMNS, columns, strict=True):
            self._arrays[name][:size] = column.numpy()
        self._size, self._next = size, next_slot
        self.added = int(state["added"])
