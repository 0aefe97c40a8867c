"""Tabular Q-learning for S seeds at once: S Q-tables as one array with a seed axis.

Each seed is the :class:`~smca.learning.tabular.TabularQLearner` of its config: the
same epsilon-greedy draws and tie-breaks from its own Generator, the same rows (a dense
table over the quantised observation, or a sparse one over the quantised state
sequence mu, rows allocated on first update in the same order and grown by the same
doublings), and the same update, rounded as the single learner rounds it
(``tests/learning/test_stacked_tabular.py`` checks every table bit for bit). What is
shared is the work of a slot: one quantisation, one exploration pass, one greedy
lookup and one update for all seeds; the per-seed Python left is the draws of each
seed's Generator and, for a sparse table, its dictionary of rows.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import numpy as np

from smca.core.tunable import Probability, Tunable
from smca.learning.stacked.seed_axis import active_seeds, explore, taken_actions
from smca.learning.tabular import LearningRate, TabularQConfig, TabularQLearner

_FIRST_SPARSE_ROWS = 64  # as TabularQLearner


def _same_but_seed(configs: Sequence[TabularQConfig]) -> TabularQConfig:
    first = configs[0].model_dump(exclude={"seed"})
    for i, config in enumerate(configs[1:], start=1):
        if config.model_dump(exclude={"seed"}) != first:
            raise ValueError(f"config {i} differs from config 0 in more than its seed")
    return configs[0]


def _best_of(values: list[float], rng: np.random.Generator) -> int:
    """``TabularQLearner._best`` on one row's values (ties broken with ``rng``)."""
    top = max(values)
    if values.count(top) == 1:
        return values.index(top)
    ties = [a for a, v in enumerate(values) if v == top]
    return ties[int(rng.integers(len(ties)))]


class StackedTabularQ:
    """S tabular Q-learners of one config (seeds apart), stepped together.

    Per slot: ``act(observations) -> actions`` and ``observe(observations, actions,
    rewards, next_observations)`` with the seed along axis 0; ``active`` (a boolean
    mask) restricts a call to the seeds that decide. :meth:`learner` reads seed i out as
    an ordinary :class:`TabularQLearner`; :meth:`from_learners` stacks existing ones.
    Run-time knobs, shared by the seeds: ``learning_rate`` (alpha) and ``epsilon``.
    """

    learning_rate = Tunable(LearningRate)
    epsilon = Tunable(Probability | None)

    def __init__(
        self,
        config: TabularQConfig | Sequence[TabularQConfig],
        seeds: Sequence[int] | None = None,
    ) -> None:
        if isinstance(config, TabularQConfig):
            if seeds is None:
                raise ValueError("give the seeds, or one config per seed")
            configs = [
                TabularQConfig.model_validate(config.model_dump() | {"seed": int(s)}) for s in seeds
            ]
        else:
            configs = list(config)
            if seeds is not None:
                raise ValueError("seeds come from the configs; give one or the other")
        if not configs:
            raise ValueError("a stack needs at least one seed")
        c = _same_but_seed(configs)
        self.configs, self.config = configs, c
        self.seeds = [cfg.seed for cfg in configs]
        self.n_seeds = s = len(configs)
        self.n_actions = c.n_actions
        self.learning_rate = c.alpha
        self.epsilon = None
        self.steps = np.zeros(s, np.int64)
        self.rngs = [np.random.default_rng(cfg.seed) for cfg in configs]
        self._gamma = c.gamma
        self._dtype = np.dtype(c.dtype)
        self._sparse = c.table == "sparse"
        if self._sparse:
            rows = min(_FIRST_SPARSE_ROWS, c.n_states + 1)
            self.capacity = np.full(s, rows, np.int64)  # each seed's own table length
            self.row_of: list[dict] | None = [{} for _ in range(s)]
        else:
            rows = c.quantiser.n_states
            self.capacity = np.full(s, rows, np.int64)
            self.row_of = None
        self.q = np.full((s, rows, self.n_actions), c.initial_q, self._dtype)
        n_cells = c.quantiser.n_states
        self._key_dtype = np.dtype(np.int16 if n_cells < 2**15 else np.int64)
        self.history = np.full((s, 2 * c.window), -1, self._key_dtype)
        self._all = np.arange(s)
        plan = list(zip(*c.quantiser._plan, strict=True))  # low, high, per unit, bins, stride
        self._low, self._high, self._per_unit = (np.asarray(v, np.float64) for v in plan[:3])
        self._bins = np.asarray(plan[3], np.int64)
        self._strides = np.asarray(plan[4], np.int64)
        self._epsilon_at: dict[int, float] = {}  # the schedule's value by step count

    @classmethod
    def from_learners(cls, learners: Sequence[TabularQLearner]) -> StackedTabularQ:
        """Stack existing learners (same config but for the seed), taking their state."""
        stack = cls([learner.config for learner in learners])
        rates = {learner.learning_rate for learner in learners}
        epsilons = {learner.epsilon for learner in learners}
        if len(rates) > 1 or len(epsilons) > 1:
            raise ValueError("the learners' learning rates or epsilons differ; a stack shares one")
        stack.learning_rate = learners[0].learning_rate
        stack.epsilon = learners[0].epsilon
        rows = max(len(learner._q) for learner in learners)
        if rows > stack.q.shape[1]:
            stack._resize(rows)
        for i, learner in enumerate(learners):
            stack.q[i, : len(learner._q)] = learner._q
            stack.capacity[i] = len(learner._q)
            if stack.row_of is not None:
                stack.row_of[i] = dict(learner._row_of)
            stack.history[i] = learner._history
            stack.steps[i] = learner.steps
            stack.rngs[i].bit_generator.state = learner._rng.bit_generator.state
        return stack

    def learner(self, seed_index: int) -> TabularQLearner:
        """Seed ``seed_index`` as an ordinary :class:`TabularQLearner` (a copy)."""
        i = seed_index
        learner = TabularQLearner(self.configs[i])
        learner._q = self.q[i, : self.capacity[i]].copy()
        if self.row_of is not None:
            learner._row_of = dict(self.row_of[i])
        learner._history[:] = self.history[i]
        learner.steps = int(self.steps[i])
        learner.learning_rate = self.learning_rate
        learner.epsilon = self.epsilon
        learner._rng.bit_generator.state = self.rngs[i].bit_generator.state
        return learner

    # --- rows ------------------------------------------------------------------------------

    def _seeds(self, active) -> np.ndarray:
        return active_seeds(active, self._all)

    def _cells(self, observations, seeds: np.ndarray) -> np.ndarray:
        """Each seed's quantiser cell: ``StateQuantiser.indices`` with its arrays kept."""
        obs = np.asarray(observations, dtype=np.float64)
        n_dims = len(self._bins)
        if obs.shape != (self.n_seeds, n_dims):
            raise ValueError(
                f"observations of shape {obs.shape}, expected ({self.n_seeds}, {n_dims})"
            )
        obs = obs[seeds]
        if np.isnan(obs).any():
            raise ValueError("observations contain NaN")
        scaled = (np.clip(obs, self._low, self._high) - self._low) * self._per_unit
        cells = np.minimum(np.floor(scaled).astype(np.int64), self._bins - 1)
        return cells @ self._strides

    def _rows(self, seeds: np.ndarray, cells: np.ndarray, allocate: bool = False) -> np.ndarray:
        """Each seed's table row of its state (after its window); as ``_row``."""
        if self.row_of is None:
            return cells
        rows = np.empty(len(seeds), np.int64)
        keys = cells.astype(self._key_dtype)
        window = self.config.window
        for j, i in enumerate(seeds):
            key = self.history[i].tobytes() + keys[j : j + 1].tobytes() if window else int(cells[j])
            table = self.row_of[i]
            row = table.get(key)
            if row is None:
                if not allocate:
                    rows[j] = 0
                    continue
                row = len(table) + 1
                if row == self.capacity[i]:
                    self._grow(i)
                table[key] = row
            rows[j] = row
        return rows

    def _grow(self, i: int) -> None:
        """Seed i's table doubles, as its own learner's (capped at n_states + 1 rows)."""
        self.capacity[i] = min(2 * int(self.capacity[i]), self.config.n_states + 1)
        if self.capacity[i] > self.q.shape[1]:
            self._resize(int(self.capacity[i]))

    def _resize(self, rows: int) -> None:
        old = self.q
        self.q = np.full((self.n_seeds, rows, self.n_actions), self.config.initial_q, old.dtype)
        self.q[:, : old.shape[1]] = old

    def _push_window(self, seeds: np.ndarray, cells: np.ndarray, actions: np.ndarray) -> None:
        h = self.history[seeds]
        h[:, :-2] = h[:, 2:].copy()
        h[:, -2] = cells
        h[:, -1] = actions
        self.history[seeds] = h

    def begin_episode(self, active=None) -> None:
        """Forget the (s, y) windows of a sequence state."""
        self.history[self._seeds(active)] = -1

    # --- acting ------------------------------------------------------------------------

    def current_epsilon(self, seed_index: int) -> float:
        if self.epsilon is not None:
            return self.epsilon
        return self._scheduled(int(self.steps[seed_index]))

    def _scheduled(self, steps: int) -> float:
        """The schedule's epsilon at ``steps``, computed once per step count (seeds that
        act together share their counts)."""
        epsilon = self._epsilon_at.get(steps)
        if epsilon is None:
            if len(self._epsilon_at) > 4096:
                self._epsilon_at.clear()
            epsilon = self._epsilon_at[steps] = self.config.epsilon.value(steps)
        return epsilon

    def act(self, observations, active=None) -> np.ndarray:
        """Each seed's epsilon-greedy action; advances the step counts (-1: inactive)."""
        seeds = self._seeds(active)
        cells = self._cells(observations, seeds)
        actions = np.full(self.n_seeds, -1, np.int64)
        fixed = self.epsilon
        steps = self.steps[seeds].tolist()
        self.steps[seeds] += 1
        epsilons = [self._scheduled(s) for s in steps] if fixed is None else [fixed] * len(steps)
        picked = explore(self.rngs, seeds.tolist(), epsilons, self.n_actions, actions)
        if len(picked):
            chosen = seeds[picked]
            actions[chosen] = self._best(chosen, self._rows(chosen, cells[picked]))
        return actions

    def greedy(self, observations, active=None) -> np.ndarray:
        """Each seed's best action (ties broken with its Generator), no exploration."""
        seeds = self._seeds(active)
        actions = np.full(self.n_seeds, -1, np.int64)
        actions[seeds] = self._best(seeds, self._rows(seeds, self._cells(observations, seeds)))
        return actions

    def q_values(self, observations, active=None) -> np.ndarray:
        """(S, n_actions) Q-values of each seed's state (NaN rows for inactive seeds)."""
        seeds = self._seeds(active)
        out = np.full((self.n_seeds, self.n_actions), np.nan, self._dtype)
        out[seeds] = self.q[seeds, self._rows(seeds, self._cells(observations, seeds))]
        return out

    def _best(self, seeds: np.ndarray, rows: np.ndarray) -> np.ndarray:
        values = self.q[seeds, rows]
        top = values.max(axis=1)
        ties = values == top[:, None]
        count = ties.sum(axis=1)
        best = ties.argmax(axis=1)
        finite = np.isfinite(values).all(axis=1)
        for j in np.flatnonzero((count != 1) | ~finite).tolist():
            rng = self.rngs[seeds[j]]
            if finite[j]:  # the k-th of the tied actions, k drawn as the single learner draws it
                best[j] = np.flatnonzero(ties[j])[int(rng.integers(count[j]))]
            else:
                best[j] = _best_of(values[j].tolist(), rng)
        return best

    # --- learning ------------------------------------------------------------------------

    def observe(
        self, observations, actions, rewards, next_observations, dones=None, active=None
    ) -> np.ndarray:
        """One Q-learning update per seed; returns the TD errors (NaN: inactive)."""
        seeds = self._seeds(active)
        taken = taken_actions(actions, seeds, self.n_seeds, self.n_actions)
        cells = self._cells(observations, seeds)
        rows = self._rows(seeds, cells, allocate=True)
        if self.config.window:
            self._push_window(seeds, cells, taken)
        next_rows = self._rows(seeds, self._cells(next_observations, seeds))
        reward = np.asarray(rewards)[seeds]
        done = np.zeros(len(seeds), bool) if dones is None else np.asarray(dones, bool)[seeds]
        q = self.q
        # float32 rewards follow numpy's scalar rules (Python floats are weak), as the
        # single learner's expression does with them; others are Python floats (double)
        wide = np.float32 if reward.dtype == np.float32 else np.float64
        best_next = q[seeds, next_rows].max(axis=1).astype(np.float64)
        bootstrap = np.where(done, 0.0, self._gamma * best_next).astype(wide)
        current = q[seeds, rows, taken].astype(np.float64).astype(wide)
        td_error = (reward.astype(wide) + bootstrap) - current
        if wide is np.float32:
            step = np.float32(self.learning_rate) * td_error
        else:
            step = self.learning_rate * td_error
        q[seeds, rows, taken] = q[seeds, rows, taken] + step.astype(self._dtype)
        out = np.full(self.n_seeds, np.nan)
        out[seeds] = td_error
        return out

    # --- memory ------------------------------------------------------------------------

    def finite(self) -> np.ndarray:
        return np.isfinite(self.q).all(axis=(1, 2))

    def visited_states(self, seed_index: int) -> int:
        if self.row_of is None:
            return self.config.quantiser.n_states
        return len(self.row_of[seed_index])

    def memory_breakdown(self, seed_index: int) -> dict[str, int]:
        """Seed ``seed_index``'s bytes by part, as its own learner reports them."""
        i = seed_index
        parts = {"q_table": int(self.capacity[i]) * self.n_actions * self._dtype.itemsize}
        if self.row_of is not None:
            table = self.row_of[i]
            index = sys.getsizeof(table)
            index += sum(sys.getsizeof(s) + sys.getsizeof(r) for s, r in table.items())
            parts["state_index"] = index
        return parts

    def memory_bytes(self, seed_index: int) -> int:
        return sum(self.memory_breakdown(seed_index).values())
