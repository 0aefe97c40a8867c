"""Running field minds over iterations: one mind per robot, learners kept across iterations.

An iteration is an episode of T slots on the seed's field: the world resets (fresh robot
positions, full batteries, untouched cells), every mind resets (its learners keep what
they learned and forget only their episode history), then T slots run.

Arms (:data:`FIELD_ARMS`, as in the link): ``madqrl``, ``qlearning``,
``qlearning-compact`` (learning layers), ``random`` (the same learning agents choosing
uniformly at the same moments), ``full-power`` (no learning layer: the world's full
power, no link moves) and ``oracle`` (the minds of full power, with the power levels and
repositioning steps of :class:`~fungus_world.field.oracle.FieldOracle`, which knows the
slot's true channel and the shadowing map: the headroom, not a learner). A move counts
as a link move when the dominating agent of the robot's cycle was its mobility learner
and the robot moved (the task-cell moves of the minds before the stream mode).

Seeds one at a time. There is no ``run_field_seeds`` (the link's ``run_link_seeds``
steps many seeds as one batch): a field seed's CPU time is split between the world and
the minds' Python, per robot and slot (every arm pays it), and MADQRL's single-experience
SGD steps (about 140k a seed: 4 a slot for each of the 11 or so learners that act), each
some 50 numpy calls on a 70k-parameter network, so numpy's per-call cost, not the
arithmetic, sets their price. Sharing those calls across seeds (or across a seed's own
learners, which are independent networks) needs the stacked networks of
:mod:`smca.learning.stacked`, and a place to gather the steps: today a learner is
reached only inside its robot's ``Mind.decide``, where
:meth:`~smca.learning.agent.LearningAgent.propose` first closes the previous transition
(``observe``: the replay write and the C SGD steps) and then picks the next action
(``act``: a forward pass on the weights those steps left), and the mind's arbitration
goes on with that action. A batch needs that cycle split at the learner: every robot
of every seed runs its mind up to the learning layer and hands over its pending
observe and act, one stacked update and one stacked forward pass serve them all, and
each mind then finishes its cycle on its own action; with S field worlds stepped in a
loop (the world's share is Python per robot, which a batch does not shrink).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fungus_world.field.config import FieldConfig
from fungus_world.field.metrics import FieldMetrics
from fungus_world.field.minds import MIND_LEVELS, field_mind
from fungus_world.field.oracle import FieldOracle
from fungus_world.field.world import FieldWorld
from fungus_world.link.presets import LEARNER_KINDS
from fungus_world.radio import move_energy_j
from fungus_world.radio.report import HEADLINE_KEYS, headline_first
from fungus_world.radio_learning import ARMS as RADIO_ARMS
from smca.core import Move
from smca.learning.agent import LearningAgent

FIELD_ARMS = RADIO_ARMS  # the field runs every arm of the radio scenarios, as the link


def field_arm(arm: str, deliberative: bool = True) -> tuple[str, str]:
    """(mind level, learning-layer chooser) of an arm."""
    if arm in LEARNER_KINDS:
        return "learning", arm
    if arm == "random":
        return "learning", "uniform"
    if arm in ("full-power", "oracle"):
        return ("deliberative" if deliberative else "reactive"), "madqrl"
    raise ValueError(f"unknown arm {arm!r}; use one of {', '.join(FIELD_ARMS)}")


@dataclass
class FieldResult:
    """What :func:`run_field` measured.

    Attributes:
        iterations: one :class:`FieldMetrics` per iteration.
        memory_bytes: (iterations,) memory of the learners that had acted by each
            iteration's end (learners that never acted are left out).
        learners: per learner at the end: ``robot``, ``task``, ``agent``, ``decisions``
            (its act() calls), ``acted`` (decisions > 0), ``memory_bytes`` and
            ``memory_breakdown`` (by part, replay filled beside allocated).
        decisions: (iterations, learners) decisions each learner made per iteration.
        extra: ``mean_utility`` (the learners' mean reward per choice) and
            ``learner_choices``.
    """

    learner_kind: str
    mind_level: str
    seed: int
    iterations: list[FieldMetrics]
    memory_bytes: np.ndarray
    wall_time_s: float = 0.0
    arm: str = ""
    learners: list[dict[str, Any]] = field(default_factory=list)
    decisions: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), dtype=np.int64))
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
            "arm": self.arm,
            "learner": None if self.learner_kind in ("none", "uniform") else self.learner_kind,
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
        out["learners_never_acting"] = sum(1 for x in self.learners if not x["acted"])
        out["wall_time_s"] = float(self.wall_time_s)
        out.update(self.extra)
        return out


def learner_record(agent: LearningAgent, robot: int, task: str) -> dict[str, Any]:
    """What an experiment reports of one learner: who, how often it chose, its memory."""
    learner = agent.learner
    breakdown = dict(learner.memory_breakdown())
    replay = getattr(learner, "replay", None)
    extra: dict[str, Any] = {}
    if replay is not None:
        breakdown["replay_filled"] = int(replay.filled_bytes)
        # what memory at another capacity of E would hold (the summary's memory_vs_capacity)
        extra = {
            "transition_bytes": int(replay.transition_bytes),
            "replay_capacity": replay.capacity,
        }
    return {
        "robot": robot,
        "task": task,
        "agent": agent.name,
        "decisions": int(learner.steps),
        "acted": learner.steps > 0,
        "memory_bytes": int(learner.memory_bytes()),
        "memory_breakdown": breakdown,
        "finite": bool(getattr(learner, "finite", lambda: True)()),
        **extra,
    }


def run_field(
    config: FieldConfig | None = None,
    arm: str = "madqrl",
    mind_level: str | None = None,
    seed: int = 0,
    iterations: int = 1,
    slots: int | None = None,
    **mind_options: Any,
) -> FieldResult:
    """Run ``iterations`` episodes of ``slots`` slots (default ``config.slots``) of one
    arm (:data:`FIELD_ARMS`), one :func:`~fungus_world.field.minds.field_mind` per robot,
    with the settings of ``config.minds``. ``mind_level`` ("reactive", "deliberative")
    runs minds without learners instead; ``mind_options`` go to ``field_mind``."""
    cfg = config if config is not None else FieldConfig()
    level, chooser = field_arm(arm, cfg.minds.deliberative)
    if mind_level is not None:
        if mind_level not in MIND_LEVELS:
            raise ValueError(
                f"unknown field mind level {mind_level!r}; use one of {', '.join(MIND_LEVELS)}"
            )
        level = mind_level
    if iterations < 1:
        raise ValueError(f"iterations must be >= 1, got {iterations}")
    slots = cfg.slots if slots is None else slots
    started = time.perf_counter()
    world_seq, minds_seq = np.random.SeedSequence(seed).spawn(2)
    world = FieldWorld(cfg, seed=int(world_seq.generate_state(1)[0]))
    cell = float(move_energy_j(cfg.radio, min(cfg.cell_size_m)))
    options: dict[str, Any] = {
        "minds": cfg.resolved_minds,
        "power_levels": cfg.power_levels,
        "sinr_floor_db": cfg.sinr_floor_db,
        "move_energy_per_cell_j": cell,
        "link_rate_mbps": cfg.radio.bit_rate_bps / 1e6,
    }
    options.update(mind_options)
    minds = [field_mind(level, chooser, s, **options) for s in minds_seq.spawn(world.n_robots)]
    oracle = FieldOracle(cfg, slots) if arm == "oracle" and mind_level is None else None
    owners = [
        (agent, i)
        for i, m in enumerate(minds)
        for agent in m.agents()
        if isinstance(agent, LearningAgent)
    ]
    learners = [agent for agent, _ in owners]
    movers = [
        {a.name for a in m.agents() if isinstance(a, LearningAgent) and "mobility" in a.name}
        for m in minds
    ]
    results: list[FieldMetrics] = []
    memory: list[int] = []
    decisions: list[list[int]] = []
    rewards, choices = 0.0, 0
    for _ in range(iterations):
        steps_before = [a.learner.steps for a in learners]
        percepts = world.reset()
        for mind in minds:
            mind.reset()
        link_moves, link_energy = 0, 0.0
        for _ in range(slots):
            actions = [mind.decide(p) for mind, p in zip(minds, percepts, strict=True)]
            step = world.step(actions, policy=oracle)
            for i, mind in enumerate(minds):
                if not step.moved[i] or not movers[i]:
                    continue
                trace = mind.last_trace
                dominant = trace.dominant if trace is not None else None
                if (
                    dominant is not None
                    and dominant.agent in movers[i]
                    and (actions[i].move != Move.STAY)
                ):
                    link_moves += 1
                    link_energy += float(step.motion_energy_j[i])
            percepts = step.percepts
        for mind in minds:
            mind.end(died=False)
        rewards += sum(a.total_reward for a in learners)
        now = [a.learner.steps for a in learners]
        decisions.append([b - a for a, b in zip(steps_before, now, strict=True)])
        choices += sum(decisions[-1])
        metrics = world.metrics
        metrics.link_moves = link_moves
        metrics.link_motion_energy_j = link_energy
        results.append(metrics)
        memory.append(sum(a.memory_bytes() for a in learners if a.learner.steps > 0))
    task_of = [world.task_names[int(k)] for k in world.kinds]
    return FieldResult(
        learner_kind=chooser if level == "learning" else "none",
        mind_level=level,
        seed=seed,
        iterations=results,
        memory_bytes=np.array(memory, dtype=np.int64),
        wall_time_s=time.perf_counter() - started,
        arm=arm if mind_level is None else level,
        learners=[learner_record(a, i, task_of[i]) for a, i in owners],
        decisions=np.array(decisions, dtype=np.int64).reshape(iterations, len(learners)),
        extra={
            "mean_utility": rewards / choices if choices else 0.0,
            "learner_choices": choices,
        },
    )


SUMMARY_KEYS = HEADLINE_KEYS


def field_summary(
    config: FieldConfig | None = None,
    arm: str = "madqrl",
    mind_level: str | None = None,
    seed: int = 0,
    iterations: int = 1,
    slots: int | None = None,
) -> dict[str, Any]:
    """Run the field and return its :meth:`FieldResult.summary` (plain numbers;
    :data:`SUMMARY_KEYS` first)."""
    summary = run_field(config, arm, mind_level, seed, iterations, slots).summary()
    return headline_first(summary)
