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

Many seeds as one batch: :func:`run_field_seeds`. A field seed's CPU time is split
between the world and the minds' Python, per robot and slot (every arm pays it), and
MADQRL's single-experience SGD steps (about 140k a seed: 4 a slot for each of the 11 or
so learners that act). A learner is reached only inside its robot's ``Mind.decide``,
where :meth:`~smca.learning.agent.LearningAgent.propose` first closes the previous
transition (``observe``) and then picks the next action (``act``), and the arbitration
goes on with it; so the batch runs every robot's cycle of every seed as a greenlet of a
:class:`~smca.learning.stacked.hub.LearnerHub`, whose stand-in learners hand their
observes and greedy passes to the hub: one stacked update (the single learner's own
batch-1 step with a network axis) and one stacked forward pass serve the waiting robots
of all seeds, and each mind then finishes its cycle on its own action. The S worlds step
in a loop (the world's share is Python per robot, which a batch does not shrink), and a
stack holds one robot's learner of one role over the S seeds (those wait together).
What it saves is bounded by the step itself: at a batch of one the step's arithmetic
(the 65k-weight hidden layer's four element-wise passes, exact as the pinned bits
require) already costs more than its calls, so stacking S networks takes off the calls'
share only (``python -m benchmarks.field_arms --seed-batches 1,5,10``, EXPERIMENTS.md).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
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
from smca.core import AgentError, Move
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


class _FieldRun:
    """One seed's world, minds and tallies, stepped iteration by iteration and slot by
    slot: what :func:`run_field` runs, and :func:`run_field_seeds` runs S of side by
    side."""

    def __init__(
        self,
        cfg: FieldConfig,
        arm: str,
        mind_level: str | None,
        seed: int,
        slots: int,
        mind_options: dict[str, Any],
    ) -> None:
        level, chooser = field_arm(arm, cfg.minds.deliberative)
        if mind_level is not None:
            if mind_level not in MIND_LEVELS:
                raise ValueError(
                    f"unknown field mind level {mind_level!r}; use one of {', '.join(MIND_LEVELS)}"
                )
            level = mind_level
        self.arm, self.mind_level, self.level, self.chooser = arm, mind_level, level, chooser
        self.seed, self.slots = seed, slots
        world_seq, minds_seq = np.random.SeedSequence(seed).spawn(2)
        self.world = world = FieldWorld(cfg, seed=int(world_seq.generate_state(1)[0]))
        cell = float(move_energy_j(cfg.radio, min(cfg.cell_size_m)))
        options: dict[str, Any] = {
            "minds": cfg.resolved_minds,
            "power_levels": cfg.power_levels,
            "sinr_floor_db": cfg.sinr_floor_db,
            "move_energy_per_cell_j": cell,
            "link_rate_mbps": cfg.radio.bit_rate_bps / 1e6,
        }
        options.update(mind_options)
        self.minds = minds = [
            field_mind(level, chooser, s, **options) for s in minds_seq.spawn(world.n_robots)
        ]
        self.oracle = FieldOracle(cfg, slots) if arm == "oracle" and mind_level is None else None
        self.owners = [
            (agent, i)
            for i, m in enumerate(minds)
            for agent in m.agents()
            if isinstance(agent, LearningAgent)
        ]
        self.learners = [agent for agent, _ in self.owners]
        self.movers = [
            {a.name for a in m.agents() if isinstance(a, LearningAgent) and "mobility" in a.name}
            for m in minds
        ]
        self.results: list[FieldMetrics] = []
        self.memory: list[int] = []
        self.decisions: list[list[int]] = []
        self.rewards, self.choices = 0.0, 0
        self.percepts: list[Any] = []

    def begin(self) -> None:
        """A new iteration: the world and every mind reset."""
        self._steps_before = [a.learner.steps for a in self.learners]
        self.percepts = self.world.reset()
        for mind in self.minds:
            mind.reset()
        self._link_moves, self._link_energy = 0, 0.0

    def step(self, actions: list[Any]) -> None:
        """One slot of the robots' ``actions`` (their minds' decisions on
        :attr:`percepts`), the link moves counted."""
        step = self.world.step(actions, policy=self.oracle)
        movers, minds = self.movers, self.minds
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
                self._link_moves += 1
                self._link_energy += float(step.motion_energy_j[i])
        self.percepts = step.percepts

    def end(self) -> None:
        """The iteration's end: minds told, its metrics, decisions and memory kept."""
        learners = self.learners
        for mind in self.minds:
            mind.end(died=False)
        self.rewards += sum(a.total_reward for a in learners)
        now = [a.learner.steps for a in learners]
        self.decisions.append([b - a for a, b in zip(self._steps_before, now, strict=True)])
        self.choices += sum(self.decisions[-1])
        metrics = self.world.metrics
        metrics.link_moves = self._link_moves
        metrics.link_motion_energy_j = self._link_energy
        self.results.append(metrics)
        self.memory.append(sum(a.memory_bytes() for a in learners if a.learner.steps > 0))

    def result(self, wall_time_s: float) -> FieldResult:
        world, learners, iterations = self.world, self.learners, len(self.results)
        task_of = [world.task_names[int(k)] for k in world.kinds]
        return FieldResult(
            learner_kind=self.chooser if self.level == "learning" else "none",
            mind_level=self.level,
            seed=self.seed,
            iterations=self.results,
            memory_bytes=np.array(self.memory, dtype=np.int64),
            wall_time_s=wall_time_s,
            arm=self.arm if self.mind_level is None else self.level,
            learners=[learner_record(a, i, task_of[i]) for a, i in self.owners],
            decisions=np.array(self.decisions, dtype=np.int64).reshape(iterations, len(learners)),
            extra={
                "mean_utility": self.rewards / self.choices if self.choices else 0.0,
                "learner_choices": self.choices,
            },
        )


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
    if iterations < 1:
        raise ValueError(f"iterations must be >= 1, got {iterations}")
    slots = cfg.slots if slots is None else slots
    started = time.perf_counter()
    run = _FieldRun(cfg, arm, mind_level, seed, slots, mind_options)
    return _run_alone(run, iterations, started)


def _run_alone(run: _FieldRun, iterations: int, started: float) -> FieldResult:
    """Every iteration of one seed, its robots deciding one after the other."""
    minds = run.minds
    for _ in range(iterations):
        run.begin()
        for _ in range(run.slots):
            run.step([mind.decide(p) for mind, p in zip(minds, run.percepts, strict=True)])
        run.end()
    return run.result(time.perf_counter() - started)


def run_field_seeds(
    config: FieldConfig | None,
    arm: str,
    seeds: Sequence[int],
    iterations: int = 1,
    slots: int | None = None,
    mind_level: str | None = None,
    **mind_options: Any,
) -> list[FieldResult]:
    """:func:`run_field` for each of ``seeds``, the MADQRL learners of every robot of
    every seed stepped as stacked computations (:class:`~smca.learning.stacked.hub.
    LearnerHub`): each seed's result is the one :func:`run_field` gives it, but for
    ``wall_time_s`` (its share of the batch's). Arms without stackable learners (the
    tables, random, full power, the oracle) and a batch of one seed run their seeds one
    after the other, as :func:`run_field` does.

    A stack holds one robot's learner of one role over the seeds (its rows wait
    together: a robot of one seed decides at the moments it decides in another, mostly),
    so a batch of S seeds steps stacks of S networks; an agent's error stops the batch
    as :func:`run_field` stops (an :class:`~smca.core.AgentError` naming the agent, the
    cycle and the robot, with a note naming the seed)."""
    from smca.learning.stacked.hub import LearnerHub, stackable  # torch, on first use

    cfg = config if config is not None else FieldConfig()
    if iterations < 1:
        raise ValueError(f"iterations must be >= 1, got {iterations}")
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("run_field_seeds needs at least one seed")
    slots = cfg.slots if slots is None else slots
    started = time.perf_counter()
    runs = [_FieldRun(cfg, arm, mind_level, s, slots, mind_options) for s in seeds]
    agents = [agent for run in runs for agent in run.learners]
    if len(runs) == 1 or not any(stackable(agent.learner) for agent in agents):
        # nothing to stack, or a stack of one (slower than the learner alone)
        return [_run_alone(run, iterations, time.perf_counter()) for run in runs]
    # a stack per robot and agent across the seeds: the rows that wait together
    groups = [(i, agent.name) for run in runs for agent, i in run.owners]
    hub = LearnerHub([agent.learner for agent in agents], groups)
    for agent, stand_in in zip(agents, hub.stand_ins, strict=True):
        agent.learner = stand_in
    for _ in range(iterations):
        for run in runs:
            run.begin()
        for _ in range(slots):
            calls = [
                _decide(mind, percept, run.seed)
                for run in runs
                for mind, percept in zip(run.minds, run.percepts, strict=True)
            ]
            actions = hub.run(calls)
            start = 0
            for run in runs:
                end = start + len(run.minds)
                run.step(actions[start:end])
                start = end
        for run in runs:
            run.end()
    for agent, learner in zip(agents, hub.read_out(), strict=True):
        agent.learner = learner
    share = (time.perf_counter() - started) / len(runs)
    return [run.result(share) for run in runs]


def _decide(mind: Any, percept: Any, seed: int) -> Any:
    """``mind.decide(percept)`` as a call for the hub; an agent's error names its seed."""

    def decide() -> Any:
        try:
            return mind.decide(percept)
        except AgentError as error:
            error.add_note(f"in field seed {seed}")
            raise

    return decide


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
