"""Tabular Q-learning: the learner of the original SMCA, and MADQRL's baseline.

One table row per quantised state, one column per action, and the one-step update

    Q(s, a) += alpha * (r + gamma * max_a' Q(s', a') - Q(s, a))      (no bootstrap if done)

with epsilon-greedy exploration and random tie-breaking. The defaults follow Xiao's
group's tabular baseline (IIT-Lab ``anti_jamming_Q.m``: alpha = 0.5, discount 0.5, see
``reference/radio_dqn_notes.md`` 1.7); epsilon decays 0.5 -> 0.05 over 1000 steps, the
notes' recommended variant of that code's constant 0.5.

The table is ``dense`` (a preallocated ``(n_states, n_actions)`` array) or ``sparse``
(rows allocated on first update, kept in one growing 2-D array with a dict from state to
row, so its footprint is still the real ``nbytes`` of an array).

With ``window = W > 0`` the state is not the quantised observation but the quantised
state sequence of MADQRL, mu(l) = {s(l-W), y(l-W), ..., s(l-1), y(l-1), s(l)} with s the
quantised observation and y the action taken: the tabular Q-learning the paper argues
against ("the MDP has many variables"). Such a table can only be sparse; it grows by a
row for every sequence visited, and the key of each row is kept as its 2W + 1 small
integers.
"""

from __future__ import annotations

import itertools
import json
import os
import sys
from typing import Annotated, Literal

import numpy as np
from pydantic import ConfigDict, Field, Strict, model_validator

from smca.core.tunable import Probability, Seed, Tunable
from smca.files import InputFileError
from smca.finite import FiniteModel
from smca.learning.checkpoint import (
    FORMAT_VERSION,
    CheckpointError,
    atomic_write,
    check_finite,
    check_header,
    check_learner_bytes,
    check_members,
    check_runtime,
    npz_member_names,
    read_arrays,
    read_json_text,
    saved_count,
    unreadable,
)
from smca.learning.protocol import action_error
from smca.learning.quantise import StateQuantiser
from smca.learning.schedule import EpsilonSchedule

CHECKPOINT_FORMAT = "smca.learning.tabular"
_FIRST_SPARSE_ROWS = 64
_RUNTIME = ("steps", "learning_rate", "epsilon", "rng")
_ARRAYS = ("format", "format_version", "config", "runtime", "q", "states", "history")
"""Every array a save may write."""

LearningRate = Annotated[float, Strict(), Field(gt=0.0, le=1.0, allow_inf_nan=False)]
"""alpha: a finite step size in (0, 1]."""
QValue = Annotated[float, Field(allow_inf_nan=False)]


# --- config ------------------------------------------------------------------------------


class TabularQConfig(FiniteModel):
    """Everything that defines a :class:`TabularQLearner`."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    kind: Literal["qlearning"] = Field("qlearning", description="Selects this learner.")
    n_actions: int = Field(ge=1, description="Number of discrete actions.")
    quantiser: StateQuantiser = Field(description="Maps an observation to a table row.")
    alpha: LearningRate = Field(0.5, description="Learning rate (IIT-Lab: 0.5).")
    gamma: float = Field(0.5, ge=0.0, le=1.0, description="Discount factor (IIT-Lab: 0.5).")
    epsilon: EpsilonSchedule = Field(
        EpsilonSchedule(start=0.5, end=0.05, decay_steps=1000),
        description="Exploration schedule over the learner's own step count.",
    )
    table: Literal["dense", "sparse"] = Field(
        "dense", description="dense: all rows preallocated; sparse: rows grown on first update."
    )
    dtype: Literal["float32", "float64"] = Field(
        "float32", description="Q-value precision; float32 halves the table (4 bytes/entry)."
    )
    initial_q: QValue | list[QValue] = Field(
        0.0,
        description="Q-value of every unvisited (state, action); a list gives one prior per "
        "action (a preferred default action starts ahead).",
    )
    window: int = Field(
        0,
        ge=0,
        le=64,
        description="W: the state is the quantised sequence of the last W (observation, "
        "action) pairs and the current observation, as MADQRL's mu (0: the current "
        "observation alone). Needs a sparse table.",
    )
    seed: Seed = Field(0, description="Seed of the learner's own numpy Generator.")

    @property
    def n_states(self) -> int:
        """Distinct states: quantiser cells, or sequences of them and actions (a Python
        int, astronomically large for the paper's W = 11)."""
        cells = self.quantiser.n_states
        if not self.window:
            return cells
        return (cells + 1) ** (self.window + 1) * (self.n_actions + 1) ** self.window

    @model_validator(mode="after")
    def _priors_fit(self) -> TabularQConfig:
        if isinstance(self.initial_q, list) and len(self.initial_q) != self.n_actions:
            raise ValueError(
                f"initial_q has {len(self.initial_q)} priors for {self.n_actions} actions"
            )
        if self.window and self.table != "sparse":
            raise ValueError("a state sequence (window > 0) needs table = 'sparse'")
        if self.table == "dense":
            entries = self.quantiser.n_states * self.n_actions
            check_learner_bytes(
                f"table: a dense table of {self.quantiser.n_states} states x {self.n_actions} "
                "actions (use table = 'sparse' to grow it with the states visited)",
                entries * np.dtype(self.dtype).itemsize,
            )
        return self


# --- learner -----------------------------------------------------------------------------


class TabularQLearner:
    """Epsilon-greedy tabular Q-learning over a :class:`StateQuantiser`.

    Run-time knobs a metacognition layer may set: ``learning_rate`` (alpha) and
    ``epsilon`` (a fixed epsilon, or None to follow the schedule), checked as the
    config checks alpha.
    """

    CHECKPOINT_MEMBERS = staticmethod(npz_member_names(_ARRAYS))
    """Which members a checkpoint may hold (refused before they are copied)."""

    learning_rate = Tunable(LearningRate)
    epsilon = Tunable(Probability | None)

    def __init__(self, config: TabularQConfig) -> None:
        self.config = config
        self.n_actions = config.n_actions
        self.learning_rate = config.alpha
        self.epsilon = None
        self.steps = 0
        self._rng = np.random.default_rng(config.seed)
        self._quantise = config.quantiser.index
        self._schedule = config.epsilon.value
        self._settled_step, self._settled_epsilon = config.epsilon.settled()
        self._window = config.window
        # the last two observations binned, and their states (see _row)
        self._newer_key: list | None = None
        self._newer_state = 0
        self._older_key: list | None = None
        self._older_state = 0
        self._gamma = config.gamma
        dtype = np.dtype(config.dtype)
        self._row_of: dict[int | bytes, int] | None
        if config.table == "dense":
            self._q = np.full((config.quantiser.n_states, self.n_actions), config.initial_q, dtype)
            self._row_of = None
        else:
            # Row 0 stands for every unvisited state and is never updated.
            rows = min(_FIRST_SPARSE_ROWS, config.n_states + 1)
            self._q = np.full((rows, self.n_actions), config.initial_q, dtype)
            self._row_of = {}
        # The (s, y) window of a sequence state, -1 before the episode's first slots; keys
        # are its bytes with the current s appended.
        self._key_dtype = np.dtype(np.int16 if config.quantiser.n_states < 2**15 else np.int64)
        self._history = np.full(2 * config.window, -1, self._key_dtype)
        # A dense table over the current observation: the row is the quantiser cell.
        self._cell_rows = self._row_of is None and not config.window

    # --- acting --------------------------------------------------------------------------

    @property
    def current_epsilon(self) -> float:
        """The epsilon the next :meth:`act` uses: the override, else the schedule's."""
        return self._schedule(self.steps) if self.epsilon is None else self.epsilon

    def act(self, observation: np.ndarray) -> int:
        """Epsilon-greedy action for ``observation``; advances the step count."""
        steps = self.steps
        epsilon = self.epsilon
        if epsilon is None:
            if steps >= self._settled_step:
                epsilon = self._settled_epsilon
            else:
                epsilon = self._schedule(steps)
        self.steps = steps + 1
        rng = self._rng
        if rng.random() < epsilon:
            return int(rng.integers(self.n_actions))
        if self._cell_rows:  # the row is the cell: _state_of's usual hit, inlined (act(o')
            try:  # after observe(o, a, r, o') finds o' binned already)
                key = observation.tolist()
            except AttributeError:
                key = list(observation)
            row = self._newer_state if key == self._newer_key else self._state_of(observation)
        else:
            row = self._row(observation)
        values = self._q[row].tolist()  # _best, inlined: this is the learner's hot path
        top = max(values)
        if values.count(top) == 1:
            return values.index(top)
        ties = [a for a, v in enumerate(values) if v == top]
        return ties[int(rng.integers(len(ties)))]

    def greedy(self, observation: np.ndarray) -> int:
        """Best action for ``observation`` (ties broken at random), no exploration."""
        return self._best(self._row(observation))

    def q_values(self, observation: np.ndarray) -> np.ndarray:
        """A copy of the Q-values of ``observation``'s state, shape ``(n_actions,)``."""
        return self._q[self._row(observation)].copy()

    def _best(self, row: int) -> int:
        values = self._q[row].tolist()
        top = max(values)
        if values.count(top) == 1:
            return values.index(top)
        ties = [a for a, v in enumerate(values) if v == top]
        return ties[int(self._rng.integers(len(ties)))]

    # --- learning (the algorithm) --------------------------------------------------------

    def observe(
        self,
        observation: np.ndarray,
        action: int,
        reward: float,
        next_observation: np.ndarray,
        done: bool = False,
    ) -> float:
        """One Q-learning update from a transition; returns the TD error before it."""
        if not 0 <= action < self.n_actions:
            raise action_error(action, self.n_actions)
        if self._cell_rows:  # o was binned by act(o) just before: _state_of's hit, inlined
            try:
                key = observation.tolist()
            except AttributeError:
                key = list(observation)
            row = self._newer_state if key == self._newer_key else self._state_of(observation)
            next_row = self._state_of(next_observation)
        else:
            row = self._row(observation, True)  # allocate: may grow (replace) the table
            if self._window:
                self._push_window(self._state_of(observation), action)
            next_row = self._row(next_observation)
        q = self._q
        bootstrap = 0.0 if done else self._gamma * max(q[next_row].tolist())
        td_error = reward + bootstrap - q.item(row, action)
        q[row, action] += self.learning_rate * td_error
        return td_error

    def begin_episode(self) -> None:
        """Forget the (s, y) window of a sequence state (a new episode has no past); a
        table over the current observation keeps no per-episode history."""
        self._history[:] = -1

    def _push_window(self, state: int, action: int) -> None:
        """Drop the oldest (s, y) pair of the window and append (s(l), y(l))."""
        h = self._history
        h[:-2] = h[2:]
        h[-2] = state
        h[-1] = action

    # --- table rows: dense row = state; sparse rows are allocated on first update ------

    def _state_of(self, observation: np.ndarray) -> int:
        """The quantiser cell of ``observation``. The cells of the last two observations
        are remembered, so that in the usual act(o), observe(o, a, r, o'), act(o')
        sequence each observation is binned once."""
        try:
            key = observation.tolist()
        except AttributeError:
            key = list(observation)
        if key == self._newer_key:
            return self._newer_state
        if key == self._older_key:
            return self._older_state
        state = self._quantise(key)
        self._older_key, self._older_state = self._newer_key, self._newer_state
        self._newer_key, self._newer_state = key, state
        return state

    def _row(self, observation: np.ndarray, allocate: bool = False) -> int:
        """The table row of ``observation``'s state (after the current window, for a
        sequence state). Sparse tables answer row 0 (the initial values) for an unvisited
        state, unless ``allocate`` gives it a row."""
        state: int | bytes = self._state_of(observation)
        if self._window:
            cell = np.array([state], self._key_dtype)
            state = self._history.tobytes() + cell.tobytes()
        if self._row_of is None:
            return state  # type: ignore[return-value]
        row = self._row_of.get(state)
        if row is not None:
            return row
        if not allocate:
            return 0
        row = len(self._row_of) + 1
        if row == len(self._q):
            self._grow()
        self._row_of[state] = row
        return row

    def _grow(self) -> None:
        old = self._q
        rows = min(2 * len(old), self.config.n_states + 1)
        self._q = np.full((rows, self.n_actions), self.config.initial_q, old.dtype)
        self._q[: len(old)] = old

    @property
    def visited_states(self) -> int:
        """States with a row of their own: all of them for a dense table."""
        return self.config.quantiser.n_states if self._row_of is None else len(self._row_of)

    # --- memory --------------------------------------------------------------------------

    def finite(self) -> bool:
        """Whether every Q-value is finite."""
        return bool(np.isfinite(self._q).all())

    @property
    def filled_bytes(self) -> int:
        """Bytes of the table rows in use (allocated rows beyond them are spare)."""
        rows = len(self._q) if self._row_of is None else len(self._row_of) + 1
        return int(rows * self._q.shape[1] * self._q.itemsize)

    def memory_breakdown(self) -> dict[str, int]:
        """Bytes by part: the table's ``nbytes`` (allocated rows), and for a sparse table
        CPython's own size of the state -> row dict plus its keys (ints, or the bytes of
        a state sequence) and values."""
        parts = {"q_table": int(self._q.nbytes)}
        if self._row_of is not None:
            parts["state_index"] = sys.getsizeof(self._row_of) + self._entry_bytes()
        return parts

    def _entry_bytes(self) -> int:
        """CPython's size of the state index's keys and values, summed. Entries are only
        ever added (a state keeps its row), in insertion order, so the sum is carried
        over and only new entries are sized, while the index is the same dict object."""
        index = self._row_of
        assert index is not None
        cached = getattr(self, "_sized", None)
        if cached is None or cached[0] is not index or cached[1] > len(index):
            cached = (index, 0, 0)
        _, counted, total = cached
        if counted < len(index):
            new = itertools.islice(index.items(), counted, None)
            total += sum(sys.getsizeof(s) + sys.getsizeof(r) for s, r in new)
        self._sized = (index, len(index), total)
        return total

    def memory_bytes(self) -> int:
        return sum(self.memory_breakdown().values())

    # --- checkpoints: numpy arrays + JSON, never pickle ----------------------------------

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the table, config and run-time state to one ``.npz`` file, atomically."""
        runtime = {
            "steps": saved_count(self.steps),
            "learning_rate": self.learning_rate,
            "epsilon": self.epsilon,
            "rng": self._rng.bit_generator.state,
        }
        arrays = {
            "format": np.array(CHECKPOINT_FORMAT),
            "format_version": np.array(FORMAT_VERSION),
            "config": np.array(self.config.model_dump_json()),
            "runtime": np.array(json.dumps(runtime)),
        }
        if self._row_of is None:
            arrays["q"] = self._q
        else:  # rows were allocated in insertion order: state i of the dict owns row i + 1
            if self.config.window:
                keys = b"".join(self._row_of)  # type: ignore[arg-type]
                width = 2 * self.config.window + 1
                states = np.frombuffer(keys, self._key_dtype).reshape(-1, width)
                arrays["states"] = states.astype(np.int64)
                arrays["history"] = self._history.astype(np.int64)
            else:
                arrays["states"] = np.fromiter(
                    self._row_of, dtype=np.int64, count=len(self._row_of)
                )
            arrays["q"] = self._q[1 : len(self._row_of) + 1]
        atomic_write(path, lambda handle: np.savez(handle, **arrays))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> TabularQLearner:
        """Read a checkpoint written by :meth:`save`; raise :class:`CheckpointError` for
        any file that is not one (pickled objects are refused, never loaded)."""
        try:
            with read_arrays(path) as archive:
                check_members(archive, _ARRAYS)
                check_header(
                    archive.text("format"), archive.integer("format_version"), CHECKPOINT_FORMAT
                )
                text = archive.text("config")
                read_json_text(text, "its config")
                config = TabularQConfig.model_validate_json(text)
                runtime = read_json_text(archive.text("runtime"), "runtime")
                check_runtime(runtime, _RUNTIME)
                q, states = cls._read_table(archive, config)
                history = None
                if config.window:
                    history = archive.array("history", np.int64, (2 * config.window,))
            learner = cls(config)
            learner._restore(q, states, runtime, history)
        except (CheckpointError, InputFileError) as exc:
            raise unreadable("tabular Q", path, exc) from None
        except Exception as exc:
            raise unreadable("tabular Q", path, exc) from exc
        return learner

    @staticmethod
    def _read_table(archive, config: TabularQConfig) -> tuple[np.ndarray, np.ndarray | None]:
        """The Q rows (and a sparse table's states), their shapes checked against the
        config before they are read."""
        n_states, n_actions = config.quantiser.n_states, config.n_actions
        if config.table == "dense":
            return archive.array("q", config.dtype, (n_states, n_actions)), None
        _, shape = archive.header("states")
        if config.window:
            width = 2 * config.window + 1
            if len(shape) != 2 or shape[1] != width:
                raise CheckpointError(
                    f"sparse checkpoint: {shape} state sequences, not (n, {width})"
                )
            states = archive.array("states", np.int64, shape)
            return archive.array("q", config.dtype, (shape[0], n_actions)), states
        if len(shape) != 1 or shape[0] > n_states:
            raise CheckpointError(f"sparse checkpoint: {shape} states for {n_states} states")
        states = archive.array("states", np.int64, shape)
        return archive.array("q", config.dtype, (shape[0], n_actions)), states

    def _restore(
        self,
        q: np.ndarray,
        states: np.ndarray | None,
        runtime: dict,
        history: np.ndarray | None = None,
    ) -> None:
        check_finite("the Q-table", q)
        dtype = np.dtype(self.config.dtype)
        if q.dtype != dtype or q.ndim != 2 or q.shape[1] != self.n_actions:
            raise CheckpointError(f"Q-table of {q.dtype} {q.shape} does not match the config")
        if states is None:
            if q.shape != self._q.shape:
                raise CheckpointError(f"dense Q-table {q.shape}, config says {self._q.shape}")
            self._q[...] = q
        elif self.config.window:
            keys = self._sequence_keys(states, len(q), history)
            rows = max(len(q) + 1, _FIRST_SPARSE_ROWS)
            self._q = np.full((rows, self.n_actions), self.config.initial_q, dtype)
            self._q[1 : len(q) + 1] = q
            self._row_of = {key: row for row, key in enumerate(keys, start=1)}
            self._history[:] = history
        else:
            n_states = self.config.quantiser.n_states
            if states.dtype != np.int64 or states.shape != (len(q),):
                raise CheckpointError("sparse checkpoint: states and Q rows do not match")
            if len(np.unique(states)) != len(states) or (
                len(states) and (states.min() < 0 or states.max() >= n_states)
            ):
                raise CheckpointError("sparse checkpoint: state indices repeat or are out of range")
            rows = max(len(q) + 1, min(_FIRST_SPARSE_ROWS, n_states + 1))
            self._q = np.full((rows, self.n_actions), self.config.initial_q, dtype)
            self._q[1 : len(q) + 1] = q
            self._row_of = {int(s): row for row, s in enumerate(states.tolist(), start=1)}
        self.steps = runtime["steps"]
        self.learning_rate = runtime["learning_rate"]
        self.epsilon = runtime["epsilon"]
        self._rng.bit_generator.state = runtime["rng"]

    def _sequence_keys(
        self, states: np.ndarray, rows: int, history: np.ndarray | None
    ) -> list[bytes]:
        """The row keys of a sequence-state checkpoint, checked against the config."""
        window = self.config.window
        width = 2 * window + 1
        if states.dtype != np.int64 or states.shape != (rows, width):
            raise CheckpointError("sparse checkpoint: state sequences and Q rows do not match")
        if history is None or history.dtype != np.int64 or history.shape != (2 * window,):
            raise CheckpointError("sparse checkpoint: the (state, action) window is missing")
        cells = np.concatenate([states[:, 0::2].ravel(), history[0::2]])
        actions = np.concatenate([states[:, 1::2].ravel(), history[1::2]])
        if len(cells) and (
            cells.min() < -1
            or cells.max() >= self.config.quantiser.n_states
            or actions.min() < -1
            or actions.max() >= self.n_actions
        ):
            raise CheckpointError("sparse checkpoint: state sequences out of range")
        keys = [row.tobytes() for row in states.astype(self._key_dtype)]
        if len(set(keys)) != len(keys):
            raise CheckpointError("sparse checkpoint: state sequences repeat")
        return keys
