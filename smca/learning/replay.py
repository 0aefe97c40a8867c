"""Experience replay: the transitions a deep learner samples uniformly, in a bounded ring
or, as the paper's Algorithm 1 (E <- {...} U E), unbounded.

The columns are numpy arrays and, sharing their memory, torch tensors: a transition is
written with cheap numpy assignments, and a minibatch is one torch index op per column.
A ring holds ``capacity`` transitions, preallocated; once full, each new one overwrites
the oldest. An unbounded memory (``capacity=None``) keeps every transition, doubling its
arrays as it fills, and refuses to grow past ``smca.limits``' ``max_learner_bytes``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import torch

from smca.limits import current_limits, over_limit

FIRST_ALLOCATION = 1024
"""Transitions an unbounded memory allocates first (then doubles)."""


class ReplayBatch(NamedTuple):
    """A minibatch of transitions as torch tensors, the batch along dimension 0."""

    states: torch.Tensor
    actions: torch.Tensor
    rewards: torch.Tensor
    next_states: torch.Tensor
    dones: torch.Tensor


class ReplayMemory:
    """``capacity`` transitions (state, action, reward, next_state, done), or every one
    added when ``capacity`` is None.

    States are float32 arrays of ``state_shape``; actions int64; rewards float32; dones
    float32 (1.0 = terminal), so that ``1 - dones`` masks the bootstrap directly.
    """

    COLUMNS = ("states", "actions", "rewards", "next_states", "dones")
    _COLUMNS = COLUMNS

    def __init__(self, capacity: int | None, state_shape: Sequence[int]) -> None:
        if capacity is not None and capacity < 1:
            raise ValueError(f"capacity must be >= 1 (or None: unbounded), got {capacity}")
        self.capacity = None if capacity is None else int(capacity)
        self.state_shape = tuple(int(n) for n in state_shape)
        self._next = 0  # slot the next transition goes to
        self._size = 0
        self.added = 0  # transitions ever added
        self._allocate(FIRST_ALLOCATION if capacity is None else self.capacity)

    @property
    def bounded(self) -> bool:
        return self.capacity is not None

    @property
    def transition_bytes(self) -> int:
        """Bytes of one stored transition over all columns."""
        return sum(int(a.itemsize * np.prod(a.shape[1:])) for a in self._arrays.values())

    def _allocate(self, rows: int) -> None:
        """Columns of ``rows`` transitions, the stored ones copied over."""
        shape = self.state_shape
        arrays = {
            "states": np.zeros((rows, *shape), np.float32),
            "actions": np.zeros(rows, np.int64),
            "rewards": np.zeros(rows, np.float32),
            "next_states": np.zeros((rows, *shape), np.float32),
            "dones": np.zeros(rows, np.float32),
        }
        if self._size:
            for name, old in self._arrays.items():
                arrays[name][: self._size] = old[: self._size]
        self._arrays = arrays
        self._rows = rows
        self.tensors = self._tensors = {name: torch.from_numpy(a) for name, a in arrays.items()}
        self._states = arrays["states"]
        self._actions = arrays["actions"]
        self._rewards = arrays["rewards"]
        self._next_states = arrays["next_states"]
        self._dones = arrays["dones"]

    def _grow(self) -> None:
        """Double an unbounded memory's arrays, within ``max_learner_bytes``."""
        rows = 2 * self._rows
        limit = current_limits().max_learner_bytes
        if rows * self.transition_bytes > limit:
            rows = limit // self.transition_bytes
            if rows <= self._rows:
                raise MemoryError(
                    over_limit(
                        f"an unbounded replay memory E of {self._rows + 1} transitions",
                        (self._rows + 1) * self.transition_bytes,
                        "max_learner_bytes",
                    )
                )
        self._allocate(rows)

    def __len__(self) -> int:
        return self._size

    @property
    def arrays(self) -> dict[str, np.ndarray]:
        """The columns as numpy arrays, by :attr:`COLUMNS` name (the torch
        :attr:`tensors` share their memory); valid until an unbounded memory grows."""
        return self._arrays

    def add(
        self,
        state: np.ndarray,
        action: int,
        reward: float,
        next_state: np.ndarray,
        done: bool = False,
    ) -> None:
        """Store one transition, overwriting the oldest when a full ring."""
        i = self._next
        if i == self._rows and self.capacity is None:
            self._grow()
        self._states[i] = state
        self._actions[i] = action
        self._rewards[i] = reward
        self._next_states[i] = next_state
        self._dones[i] = done
        if self.capacity is None:
            self._next = self._size = i + 1
        else:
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

    def sample_index(self, batch_size: int, rng: np.random.Generator) -> np.ndarray:
        """The rows :meth:`sample_arrays` reads: ``batch_size`` drawn uniformly, with
        replacement, using ``rng``."""
        if self._size == 0:
            raise ValueError("cannot sample from an empty replay memory")
        return rng.integers(0, self._size, size=batch_size)

    def transition(
        self, row: int
    ) -> tuple[np.ndarray, np.int64, np.float32, np.ndarray, np.float32]:
        """Stored transition ``row`` (state and next state as views, valid until the
        memory grows)."""
        return (
            self._states[row],
            self._actions[row],
            self._rewards[row],
            self._next_states[row],
            self._dones[row],
        )

    def sample_arrays(
        self, batch_size: int, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`sample` as numpy arrays (the same draw from ``rng``, the same rows)."""
        index = self.sample_index(batch_size, rng)
        return (
            self._states[index],
            self._actions[index],
            self._rewards[index],
            self._next_states[index],
            self._dones[index],
        )

    @property
    def nbytes(self) -> int:
        """Bytes of E: a ring's preallocated columns (the torch tensors share this memory),
        or the transitions an unbounded memory holds (its spare room is
        :attr:`reserve_bytes`)."""
        if self.capacity is None:
            return self.filled_bytes
        return sum(int(a.nbytes) for a in self._arrays.values())

    @property
    def filled_bytes(self) -> int:
        """Bytes of the transitions stored so far (the rest is allocated, still empty)."""
        return self._size * self.transition_bytes

    @property
    def reserve_bytes(self) -> int:
        """Bytes allocated beyond the stored transitions (an unbounded memory's room to
        grow; for a ring, the part not yet filled)."""
        return (self._rows - self._size) * self.transition_bytes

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
        if self.capacity is None:
            self._load_unbounded(columns, size, next_slot, int(state["added"]))
            return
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

    def _load_unbounded(self, columns: list, size: int, next_slot: int, added: int) -> None:
        for name, column in zip(self._COLUMNS, columns, strict=True):
            expected = self._tensors[name]
            shape_ok = isinstance(column, torch.Tensor) and column.shape[1:] == expected.shape[1:]
            if not shape_ok or column.dtype != expected.dtype or len(column) != size:
                raise ValueError(f"replay column {name!r} has the wrong dtype or shape")
        if next_slot != size or added != size:
            raise ValueError(
                f"an unbounded replay of {size} transitions holds every one added "
                f"({added}) and writes next at {size}, not {next_slot}"
            )
        if size * self.transition_bytes > current_limits().max_learner_bytes:
            raise ValueError(
                over_limit(
                    f"a replay memory of {size} transitions",
                    size * self.transition_bytes,
                    "max_learner_bytes",
                )
            )
        self._size = self._next = 0
        self._allocate(max(FIRST_ALLOCATION, size))
        for name, column in zip(self._COLUMNS, columns, strict=True):
            self._arrays[name][:size] = column.numpy()
        self._size = self._next = size
        self.added = added
