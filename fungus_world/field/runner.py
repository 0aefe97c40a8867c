"""Running field minds over iterations: one mind per robot, learners kept across iterations.

An iteration is an episode of T slots on the seed's field: the world resets (fresh robot
positions, full batteries, untouched cells), every mind resets (its learners keep what
they learned and forget only their episode history), then T slots run.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fungus_world.field.config import FieldConfig
from fungus_world.field.metrics import FieldMetrics
from fungus_world.field.minds import MIND_LEVELS, field_mind
from fungus_world.field.world import FieldWorld
from fungus_world.radio.report import HEADLINE_KEYS, headline_first
from smca.learning.agent import LearningAgent


@dataclass
class FieldResult:
    """What :func:`run_field` measured.

    Attributes:
        iterations: one :class:`FieldMetrics` per iteration.
        memory_bytes: (iterations,) learner memory of all robots at each iteration's end.
        extra: ``mean_utility`` (the radio learners' mean reward per choice, SINR - D_U
            level or SINR - D_S [moved]; 0 without learners) and ``learner_choices``.
    """

    learner_kind: str
    mind_level: str
    seed: int
    iterations: list[FieldMetrics]
    memory_bytes: np.ndarray
    wall_time_s: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def total(self) -> FieldMetrics:
        """All iterations summed."""
        return FieldMetrics.merged(self.iterations)

    def iteration_summaries(self) -> list[dict[str, Any]]:
        out = []
        for i, metrics in enumerate(self.iterations):
            row = metrics.summary()
            row["iteration"] = i + 1
            row["learner_memory_bytes"] = int(self.memory_bytes[i])
            out.append(row)
        return out

    def summary(self) -> dict[str, Any]:
        """The whole run in plain numbers (sums over iterations; pipeline completion and
        battery figures are per-iteration means)."""
        total = self.total
        out: dict[str, Any] = {
            "scenario": "field",
            "learner": self.learner_kind,
            "mind": self.mind_level,
            "seed": self.seed,
            "iterations": len(self.iterations),
            "slots_per_iteration": self.iterations[0].slots if self.iterations else 0,
        }
        out.update(total.summary())
        out["pipeline_completion"] = float(
            np.mean([m.pipeline_completion for m in self.iterations])
        )
        out["learner_memory_bytes"] = int(self.memory_bytes[-1]) if len(self.memory_bytes) else 0
        out["wall_time_s"] = float(self.wall_time_s)
        out.update(self.extra)
        return out


def run_field(
    config: FieldConfig | None = None,
    learner_kind: str = "madqrl",
    mind_level: str = "learning",
    seed: int = 0,
    iterations: int = 1,
    slots: int | None = None,
    **mind_options: Any,
) -> FieldResult:
    """Run ``iterations`` episodes of ``slots`` slots (default ``config.slots``) with one
    :func:`~fungus_world.field.minds.field_mind` per robot. ``mind_options`` go to
    ``field_mind`` (e.g. ``power_cost_db``, ``learner_overrides``)."""
    if mind_level not in MIND_LEVELS:
        raise ValueError(
            f"unknown field mind level {mind_level!r}; use one of {', '.join(MIND_LEVELS)}"
        )
    if iterations < 1:
        raise ValueError(f"iterations must be >= 1, got {iterations}")
    cfg = config if config is not None else FieldConfig()
    slots = cfg.slots if slots is None else slots
    started = time.perf_counter()
    world_seq, minds_seq = np.random.SeedSequence(seed).spawn(2)
    world = FieldWorld(cfg, seed=int(world_seq.generate_state(1)[0]))
    options = {"power_levels": cfg.power_levels, "sinr_floor_db": cfg.sinr_floor_db}
    options.update(mind_options)
    minds = [
        field_mind(mind_level, learner_kind, s, **options) for s in minds_seq.spawn(world.n_robots)
    ]
    learners = [a for m in minds for a in m.agents() if isinstance(a, LearningAgent)]
    results: list[FieldMetrics] = []
    memory: list[int] = []
    rewards, choices = 0.0, 0
    for _ in range(iterations):
        steps_before = sum(a.learner.steps for a in learners)
        percepts = world.reset()
        for mind in minds:
            mind.reset()
        for _ in range(slots):
            actions = [mind.decide(p) for mind, p in zip(minds, percepts, strict=True)]
            percepts = world.step(actions).percepts
        for mind in minds:
            mind.end(died=False)
        rewards += sum(a.total_reward for a in learners)
        choices += sum(a.learner.steps for a in learners) - steps_before
        results.append(world.metrics)
        memory.append(sum(a.memory_bytes() for a in learners))
    return FieldResult(
        learner_kind=learner_kind,
        mind_level=mind_level,
        seed=seed,
        iterations=results,
        memory_bytes=np.array(memory, dtype=np.int64),
        wall_time_s=time.perf_counter() - started,
        extra={
            "mean_utility": rewards / choices if choices else 0.0,
            "learner_choices": choices,
        },
    )


SUMMARY_KEYS = HEADLINE_KEYS


def field_summary(
    config: FieldConfig | None = None,
    learner_kind: str = "madqrl",
    mind_level: str = "learning",
    seed: int = 0,
    iterations: int = 1,
    slots: int | None = None,
) -> dict[str, Any]:
    """Run the field and return its :meth:`FieldResult.summary` (plain numbers;
    :data:`SUMMARY_KEYS` first)."""
    summary = run_field(config, learner_kind, mind_level, seed, iterations, slots).summary()
    return headline_first(summary)
