"""A learner of a user's own, as a researcher would write it: a bandit over the actions
that ignores the observation, saved as JSON."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from smca.learning import ControllerLearner, register_learner


class BanditConfig(BaseModel):
    model_config = ConfigDict(extra="forbid")

    n_actions: int = Field(ge=1)
    alpha: float = 0.1
    epsilon: float = 0.1
    seed: int = 0


@register_learner("full_bandit", config=BanditConfig)
class FullBandit:
    """One value per action, whatever is observed."""

    def __init__(self, config: BanditConfig) -> None:
        self.config = config
        self.n_actions = config.n_actions
        self.values = np.zeros(config.n_actions)
        self.steps = 0
        self.learning_rate = config.alpha
        self.epsilon: float | None = None
        self.rng = np.random.default_rng(config.seed)

    def act(self, observation: np.ndarray) -> int:
        self.steps += 1
        epsilon = self.config.epsilon if self.epsilon is None else self.epsilon
        if self.rng.random() < epsilon:
            return int(self.rng.integers(self.n_actions))
        return self.greedy(observation)

    def greedy(self, observation: np.ndarray) -> int:
        return int(np.argmax(self.values))

    def observe(self, observation, action, reward, next_observation, done=False) -> float:
        error = reward - self.values[action]
        self.values[action] += self.learning_rate * error
        return float(error)

    def begin_episode(self) -> None:
        pass

    def q_values(self, observation: np.ndarray) -> np.ndarray:
        return self.values.copy()

    def memory_bytes(self) -> int:
        return int(self.values.nbytes)

    def memory_breakdown(self) -> dict[str, int]:
        return {"values": int(self.values.nbytes)}

    def save(self, path: str | os.PathLike[str]) -> None:
        state = {"config": self.config.model_dump(), "values": self.values.tolist()}
        Path(path).write_text(json.dumps({**state, "steps": self.steps}))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> FullBandit:
        state = json.loads(Path(path).read_text())
        learner = cls(BanditConfig(**state["config"]))
        learner.values = np.array(state["values"], dtype=np.float64)
        learner.steps = int(state["steps"])
        return learner


class BanditController(ControllerLearner):
    """The standard controller, driven by the bandit (importing this module registers it)."""
