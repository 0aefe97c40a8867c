"""Hosting SMCA minds in the classic world: one mind per robot, one cycle at a time.

The world and the minds meet only here, through percepts and actions. A
:class:`Simulation` holds a world and its minds and advances them cycle by cycle, as a
Mesa ``Model`` does (``step()``, ``run(cycles)``, a record per cycle); :func:`run_minds`
runs one to the end. A misbehaving agent stops the run with its
:class:`~smca.core.AgentError`, which carries the metrics measured up to that cycle, so
nothing already measured is lost.

Many robots whose minds share a structure are decided together (:mod:`smca.batch`):
the world hands over one :class:`~smca.batch.PerceptBatch` per radius and takes the
moves as arrays. The moves, and so the metrics, are the same as deciding robot by
robot; only the decision traces are not kept.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from contextlib import AbstractContextManager, nullcontext
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from fungus_world.classic.footprint import check_minds_fit
from fungus_world.classic.metrics import WorldMetrics
from fungus_world.classic.world import FungusWorld, StepResult
from fungus_world.classic.worlds import AUTO_BATCH_MIN, batch_plan, cycle_record, mind_seeds
from fungus_world.robot_records import RobotRecords, RobotReporter
from smca.batch import BatchMinds, PerceptBatch
from smca.collector import collector_paused
from smca.core import Action, AgentError, Mind

if TYPE_CHECKING:
    import pandas

__all__ = ["AUTO_BATCH_MIN", "Simulation", "mind_seeds", "run_minds"]

CycleHook = Callable[[FungusWorld, Sequence[Mind], StepResult], None]
Reporter = Callable[["Simulation"], Any]


class Simulation:
    """A classic world and one mind per robot (``minds[i]`` is robot ``i``), advanced one
    cycle at a time: each :meth:`step` decides every living robot's action, steps the
    world, tells the minds of robots that died (``mind.end(died=True)``) and records the
    cycle. When the world is done (every robot dead, or ``max_cycles``) the minds of the
    living robots are told the run is over (``mind.end(died=False)``); :meth:`end` does
    it earlier for a run stopped before that.

    Args:
        world: a freshly reset world.
        minds: one per robot.
        batch: ``True`` decides the minds that share a structure together, in batch (the
            rest one by one), and keeps no decision traces (``mind.last_trace`` is
            ``None``); ``False`` decides every mind through :meth:`Mind.decide`;
            ``"auto"`` batches when at least :data:`AUTO_BATCH_MIN` minds can be batched
            and there is no ``on_cycle`` hook (hooks such as the CLI's trace printer read
            ``last_trace``). Either way the robots make the same moves.
        on_cycle: called after every cycle with the world, the minds and the step's
            result; what it changes in the minds (parameters, a reset) is read again.
        record: keep one record per cycle in :attr:`records`.
        reporters: more columns for each record: name -> function of the simulation.
        robot_reporters: per-robot values collected after every cycle into
            :attr:`robot_records`: name -> a built-in field
            (:data:`~fungus_world.robot_records.ROBOT_FIELDS`: ``"energy"``,
            ``"position"``, ``"dominant"``, ...) or a function ``(simulation, robot)``,
            as Mesa's agent reporters. ``"dominant"`` reads the decision traces, so with
            it ``batch="auto"`` decides robot by robot (``batch=True`` is refused).
    """

    def __init__(
        self,
        world: FungusWorld,
        minds: Sequence[Mind],
        *,
        batch: bool | Literal["auto"] = "auto",
        on_cycle: CycleHook | None = None,
        record: bool = True,
        reporters: Mapping[str, Reporter] | None = None,
        robot_reporters: Mapping[str, str | RobotReporter] | None = None,
    ) -> None:
        if len(minds) != world.n_robots:
            raise ValueError(
                f"the world has {world.n_robots} robots but {len(minds)} minds were given"
            )
        if not (batch == "auto" if isinstance(batch, str) else batch in (True, False)):
            raise ValueError(f"batch must be True, False or 'auto', not {batch!r}")
        check_minds_fit(world.config, minds)  # a BDI margin's planning grids, say
        self.world = world
        self.minds = list(minds)
        self.on_cycle = on_cycle
        self.record = record
        self.reporters = dict(reporters or {})
        self.records: list[dict[str, Any]] = []
        """One dict per cycle run: ``cycle``, ``alive``, ``died``, ``moved``, ``failed``,
        ``eaten``, ``score_gained``, ``energy_mean``, ``decision_cost`` and the reporters'."""
        self.robot_records = RobotRecords(robot_reporters)
        """One row per robot and cycle (``cycle``, ``robot`` and the robot reporters')."""
        if self.robot_records.reads_trace:
            if batch is True:
                raise ValueError("robot reporter 'dominant' reads decision traces: use batch=False")
            batch = False
        self.plan: BatchMinds | None = batch_plan(
            self.minds, batch, self.on_cycle is not None, stacklevel=3
        )
        self.ended = False
        self._percepts = None
        self._batches: list[PerceptBatch] | None = None

    @property
    def batched(self) -> bool:
        """Whether the minds are decided in batch."""
        return self.plan is not None

    @property
    def done(self) -> bool:
        """Whether the world is done (every robot dead, or ``max_cycles`` run)."""
        return self.world.done

    @property
    def metrics(self) -> WorldMetrics:
        """The world's metrics so far."""
        return self.world.metrics

    def step(self) -> StepResult:
        """Run one cycle; returns the world's :class:`StepResult`."""
        world = self.world
        if world.done:
            raise RuntimeError("the run is over (all robots dead or max_cycles reached)")
        try:
            with collector_paused():  # see smca.collector: a cycle frees what it makes
                result, costs = self._decide_and_step()
        except AgentError as error:
            error.partial_metrics = world.metrics
            raise
        died = result.died.nonzero()[0].tolist()
        if died and self.plan is not None:
            self.plan.settle(died)
        for robot in died:
            self.minds[robot].end(died=True)
        if self.record:
            self.records.append(self._record(result, costs))
        if self.robot_records.reporters:
            self.robot_records.collect(self, result)
        if self.on_cycle is not None:
            self.on_cycle(world, self.minds, result)
            if self.plan is not None:
                self.plan.refresh()
        if world.done:
            self.end()
        return result

    def run(self, cycles: int | None = None) -> WorldMetrics:
        """Run ``cycles`` cycles, or until the world is done; returns the metrics."""
        limit = self.world.config.max_cycles if cycles is None else cycles
        with self._drawing_ahead():
            for _ in range(limit):
                if self.world.done:
                    break
                self.step()
        return self.world.metrics

    def _drawing_ahead(self) -> AbstractContextManager[None]:
        """The batch's words drawn ahead over :meth:`run` (:mod:`smca.batch.ahead`),
        where no hook, reporter or robot reporter runs between cycles."""
        quiet = self.on_cycle is None and not self.reporters and not self.robot_records.reporters
        return self.plan.drawing_ahead() if quiet and self.plan is not None else nullcontext()

    def end(self) -> None:
        """Tell the minds of the living robots that the run is over (once)."""
        if self.ended:
            return
        self.ended = True
        if self.plan is not None:
            self.plan.settle()
        for robot in np.flatnonzero(self.world.alive).tolist():
            self.minds[robot].end(died=False)

    def to_pandas(self) -> pandas.DataFrame:
        """:attr:`records` as a ``pandas.DataFrame`` (pandas is not a dependency of smca:
        ``pip install pandas``)."""
        try:
            import pandas
        except ImportError as exc:
            raise ImportError("Simulation.to_pandas needs pandas: pip install pandas") from exc
        return pandas.DataFrame.from_records(self.records)

    # -- one cycle -------------------------------------------------------------------
    def _decide_and_step(self) -> tuple[StepResult, np.ndarray]:
        world, minds = self.world, self.minds
        observe = self.on_cycle is not None
        if self.plan is None:
            percepts = self._percepts if self._percepts is not None else world.percepts()
            actions: list[Action | None] = [None] * world.n_robots
            costs = np.zeros(world.n_robots)
            for percept in percepts:
                robot = percept.extras["robot"]
                action = actions[robot] = minds[robot].decide(percept)
                costs[robot] = action.decision_cost
            result = world.step(actions)
            self._percepts = result.percepts or []
            return result, costs
        k = world.n_robots
        moves = np.zeros(k, dtype=np.int64)
        costs = np.zeros(k)
        batches = self._batches if self._batches is not None else world.percept_batches()
        for percepts in batches:
            decision = self.plan.decide(percepts)
            moves[percepts.index] = decision.moves
            costs[percepts.index] = decision.decision_costs
            for row, action in decision.actions.items():
                if action.perception_radius is not None:
                    world.set_radius(int(percepts.index[row]), action.perception_radius)
        result = world.step_batch(moves, costs, observe=observe)
        self._batches = [] if world.done else world.percept_batches()
        return result, costs

    def _record(self, result: StepResult, costs: np.ndarray) -> dict[str, Any]:
        record = cycle_record(result, self.world.alive, self.world.energy, costs)
        for name, report in self.reporters.items():
            record[name] = report(self)
        return record


def run_minds(
    world: FungusWorld,
    minds: Sequence[Mind],
    cycles: int | None = None,
    *,
    on_cycle: CycleHook | None = None,
    batch: bool | Literal["auto"] = "auto",
) -> WorldMetrics:
    """Run ``minds[i]`` as robot ``i`` for ``cycles`` cycles (or until the world is done),
    then tell the living robots' minds the run is over; returns the world's metrics.

    The world should be freshly reset. ``batch`` and ``on_cycle`` are
    :class:`Simulation`'s; with a hook and ``batch=True`` the hook's ``StepResult`` still
    carries the next percepts.
    """
    simulation = Simulation(world, minds, batch=batch, on_cycle=on_cycle, record=False)
    metrics = simulation.run(cycles)
    simulation.end()  # tells the minds; the world's metrics are as the run left them
    return metrics
