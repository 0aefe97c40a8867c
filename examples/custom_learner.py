"""A learner of your own in the learning layer: tabular Q-learning with softmax exploration.

Run it:  python examples/custom_learner.py
Or name it from a mind config (custom_learner.toml beside this file):

    cd examples && smca run classic --mind-config custom_learner.toml --cycles 300

A learner is any class with the methods of :class:`smca.learning.Learner` (act, greedy,
observe, begin_episode, q_values, memory_bytes, memory_breakdown, save, load) and the
attributes ``n_actions``, ``steps``, ``learning_rate`` and ``epsilon``. Decorated with
``@register_learner("softmax")``, learner configs name it ``kind = "softmax"`` once this
module is imported, and mind configs ``kind = "custom_learner:softmax"``, which imports it
(from the working directory or an installed package, as ``"module:Class"`` agent types
are). Checkpoints (``smca run classic --save``) save and reload it.
"""

from __future__ import annotations

import json
import os

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from smca.files import atomic_write_text, parse_json, read_bounded
from smca.learning import ControllerLearner, register_learner


class SoftmaxConfig(BaseModel):
    """Everything the learner is built from; a mind config's ``learner`` table fills it."""

    model_config = ConfigDict(extra="forbid")

    kind: str = "softmax"
    n_actions: int = Field(ge=1, le=64)
    """How many choices it has (the controller's options)."""
    alpha: float = Field(0.2, gt=0.0, le=1.0)
    """Step size of the updates."""
    gamma: float = Field(0.9, ge=0.0, le=1.0)
    """Discount of the next state's value."""
    temperature: float = Field(0.5, gt=0.0)
    """Softmax temperature: higher explores more evenly."""
    initial: float | list[float] = 0.0
    """The first value of every action, or one per action (a prior)."""
    max_states: int = Field(4096, ge=1)
    """Most states it keeps (bounds its memory)."""
    seed: int = 0


@register_learner("softmax", config=SoftmaxConfig)
class SoftmaxQLearner:
    """Q-learning over the observation rounded to whole numbers, choosing each action with
    probability proportional to ``exp(Q / temperature)``."""

    def __init__(self, config: SoftmaxConfig) -> None:
        self.config = config
        self.n_actions = config.n_actions
        self.learning_rate = config.alpha
        self.epsilon: float | None = None
        """None: every choice is drawn from the softmax; a number e: only a share e of
        them (the rest greedy), so a layer that sets ``epsilon = 0`` makes it greedy."""
        self.steps = 0
        self.table: dict[tuple[int, ...], np.ndarray] = {}
        self.rng = np.random.default_rng(config.seed)
        initial = np.broadcast_to(np.asarray(config.initial, dtype=np.float64), (self.n_actions,))
        self.initial = initial.copy()

    def _values(self, observation: np.ndarray) -> np.ndarray:
        key = tuple(int(round(v)) for v in np.asarray(observation).ravel())
        values = self.table.get(key)
        if values is None:
            if len(self.table) >= self.config.max_states:
                return self.initial.copy()  # a full table learns nothing new
            values = self.table[key] = self.initial.copy()
        return values

    def act(self, observation: np.ndarray) -> int:
        self.steps += 1
        if self.epsilon is not None and self.rng.random() >= self.epsilon:
            return self.greedy(observation)
        values = self._values(observation) / self.config.temperature
        weights = np.exp(values - values.max())
        return int(self.rng.choice(self.n_actions, p=weights / weights.sum()))

    def greedy(self, observation: np.ndarray) -> int:
        return int(np.argmax(self._values(observation)))

    def observe(self, observation, action, reward, next_observation, done=False) -> float:
        values = self._values(observation)
        target = (
            reward if done else reward + self.config.gamma * self._values(next_observation).max()
        )
        error = float(target - values[action])
        values[action] += self.learning_rate * error
        return error

    def begin_episode(self) -> None:
        pass  # it keeps no per-episode history

    def q_values(self, observation: np.ndarray) -> np.ndarray:
        return self._values(observation).copy()

    def memory_bytes(self) -> int:
        return sum(self.memory_breakdown().values())

    def memory_breakdown(self) -> dict[str, int]:
        return {"table": int(sum(v.nbytes for v in self.table.values()))}

    def save(self, path: str | os.PathLike[str]) -> None:
        rows = [[list(key), values.tolist()] for key, values in self.table.items()]
        state = {"config": self.config.model_dump(), "steps": self.steps, "table": rows}
        atomic_write_text(path, json.dumps(state))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> SoftmaxQLearner:
        data = read_bounded(path, "max_config_bytes", "softmax learner")  # within smca's limits
        state = parse_json(data, str(path))
        learner = cls(SoftmaxConfig.model_validate(state["config"]))
        for key, values in state["table"][: learner.config.max_states]:
            row = np.asarray(values, dtype=np.float64)
            if row.shape != (learner.n_actions,) or not np.isfinite(row).all():
                raise ValueError(f"{path}: a table row is not {learner.n_actions} finite values")
            learner.table[tuple(int(k) for k in key)] = row
        learner.steps = int(state["steps"])
        return learner


def main(cycles: int = 300, seeds: int = 3) -> None:
    from fungus_world import FungusWorld, WorldConfig
    from fungus_world.hosting import run_minds
    from smca.core import Layer, Mind
    from smca.learning import ValueLearner
    from smca.minds import build_mind, standard_layer

    options = 7  # the controller's six BDI agents and "defer" (let the BDI layer decide)
    prior = [-5.0] * (options - 1) + [1.0]  # trust the BDI layer until it learns better

    def softmax_mind(seed: int) -> Mind:
        """The standard learning mind, its controller driven by the softmax learner."""
        learner = {"kind": "softmax", "n_actions": options, "initial": prior, "seed": seed}
        lower = [standard_layer(level) for level in ("reflexive", "reactive", "deliberative")]
        learning = Layer("learning", [ControllerLearner(learner=learner), ValueLearner()])
        return Mind([*lower, learning], name="softmax_learning", seed=seed)

    for name in ("softmax", "qlearning"):
        lives = []
        for seed in range(seeds):
            mind = softmax_mind(seed) if name == "softmax" else build_mind("learning", seed=seed)
            world = FungusWorld(WorldConfig(robots=1), seed=seed)
            world.reset()
            metrics = run_minds(world, [mind], cycles)
            lives.append(metrics.robots[0].life_expectancy)
        agent = mind.agent("q_learner")
        print(
            f"{name:<9} learner {type(agent.learner).__name__:<16} life expectancy "
            f"{np.mean(lives):.1f} cycles (seeds 0-{seeds - 1}: {lives}), "
            f"{agent.learner.memory_bytes()} bytes learned"
        )


if __name__ == "__main__":
    main()
