"""A learner that does not learn: uniform random choices, the no-learning control arm.

Wrapped in the same learning agents as a real learner, it decides at exactly the same
moments (the slots a robot sends, the slots a message waits for it), so an experiment
comparing it with a learner compares what was learned, not when choices were made.
"""

from __future__ import annotations

import json
import os

import numpy as np

from smca.files import InputFileError
from smca.learning.checkpoint import (
    FORMAT_VERSION,
    CheckpointError,
    atomic_write,
    check_header,
    check_members,
    check_runtime,
    npz_member_names,
    read_arrays,
    read_json_text,
    saved_count,
    unreadable,
)

CHECKPOINT_FORMAT = "smca.learning.uniform"
_ARRAYS = ("format", "format_version", "runtime")
"""Every array a save writes."""


class UniformChoice:
    """Uniformly random actions from its own seeded generator; observes nothing.

    Satisfies :class:`~smca.learning.protocol.Learner` (zero memory, Q-values all zero).
    """

    CHECKPOINT_MEMBERS = staticmethod(npz_member_names(_ARRAYS))
    """Which members a checkpoint may hold (refused before they are copied)."""

    def __init__(
        self, n_actions: int, seed: int = 0, *, rng: np.random.Generator | None = None
    ) -> None:
        """``rng``: draw from this generator instead of one seeded with ``seed`` (two
        robots of one arm sharing it draw one interleaved stream)."""
        if n_actions < 1:
            raise ValueError(f"n_actions must be >= 1, got {n_actions}")
        self.n_actions = int(n_actions)
        self.seed = int(seed)
        self.steps = 0
        self.learning_rate = 0.0
        self.epsilon: float | None = 1.0
        self._rng = np.random.default_rng(seed) if rng is None else rng

    @property
    def current_epsilon(self) -> float:
        return 1.0

    def act(self, observation: np.ndarray) -> int:
        self.steps += 1
        return int(self._rng.integers(self.n_actions))

    def greedy(self, observation: np.ndarray) -> int:
        return int(self._rng.integers(self.n_actions))

    def observe(self, observation, action, reward, next_observation, done=False) -> None:
        """Nothing to learn."""
        return None

    def begin_episode(self) -> None:
        """No history to forget."""

    def q_values(self, observation: np.ndarray) -> np.ndarray:
        return np.zeros(self.n_actions)

    def memory_bytes(self) -> int:
        return 0

    def memory_breakdown(self) -> dict[str, int]:
        return {}

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the action count, seed, step count and generator state (``.npz``)."""
        runtime = {"n_actions": self.n_actions, "seed": self.seed, "steps": saved_count(self.steps)}
        runtime["rng"] = self._rng.bit_generator.state
        arrays = {
            "format": np.array(CHECKPOINT_FORMAT),
            "format_version": np.array(FORMAT_VERSION),
            "runtime": np.array(json.dumps(runtime)),
        }
        atomic_write(path, lambda handle: np.savez(handle, **arrays))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> UniformChoice:
        """Read a checkpoint written by :meth:`save` (pickles refused, every array read
        within the limits)."""
        try:
            with read_arrays(path) as archive:
                check_members(archive, _ARRAYS)
                check_header(
                    archive.text("format"), archive.integer("format_version"), CHECKPOINT_FORMAT
                )
                runtime = read_json_text(archive.text("runtime"), "runtime")
            check_runtime(runtime, ("n_actions", "seed", "steps", "rng"))
            n_actions, seed = check_runtime_ints(runtime)
            learner = cls(n_actions, seed)
            learner.steps = runtime["steps"]
            learner._rng.bit_generator.state = runtime["rng"]
        except (CheckpointError, InputFileError) as exc:
            raise unreadable("uniform-choice", path, exc) from None
        except Exception as exc:
            raise unreadable("uniform-choice", path, exc) from exc
        return learner


def check_runtime_ints(runtime: dict) -> tuple[int, int]:
    """The action count and seed of a uniform-choice checkpoint, as a run writes them."""
    n_actions, seed = runtime["n_actions"], runtime["seed"]
    if type(n_actions) is not int or not 1 <= n_actions <= 2**31:
        raise CheckpointError(f"n_actions = {n_actions!r} is not a count of actions")
    if type(seed) is not int or not 0 <= seed < 2**64:
        raise CheckpointError(f"seed = {seed!r} is not a seed")
    return n_actions, seed
