"""Checks a researcher runs on a twin of their own: the kernel's declared contract, and
the batch against the per-robot path on given percepts (:mod:`smca.testing` hands them
on)."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from smca.batch.contract import BatchKernel, kernel_for
from smca.batch.engine import BatchMinds
from smca.batch.percepts import PerceptBatch
from smca.core.action import Action, Move
from smca.core.agent import Agent, MindState
from smca.core.errors import AgentError, call_agent
from smca.core.mind import Mind

_KEPT = ("delegated", "selected_by", "avoid", "body", "requests", "memory", "intent")
"""What an abstaining ``propose`` leaves as it found it."""


def check_kernel(agent: Agent, batches: Sequence[PerceptBatch], seed: int = 0) -> BatchKernel:
    """Raise ``AssertionError`` unless ``agent`` keeps the contract its twin declares,
    robot by robot on the percepts of ``batches``: its ``perceive`` draws no random
    numbers and writes only the kernel's ``writes``; its ``propose`` draws only if the
    kernel ``draws``, and when it abstains leaves the state as it found it (its declared
    writes aside). Returns the kernel."""
    kernel = kernel_for(agent)
    assert kernel is not None, f"{type(agent).__name__} has no batch twin"
    name = type(kernel).__name__
    state = MindState(seed)
    writes = {field.partition(".")[0] for field in kernel.writes}
    for batch in batches:
        for row in range(len(batch)):
            percept = batch.percept(row)
            where = f"{name}, cycle {batch.cycle}, row {row}"
            state.begin_cycle(batch.cycle)
            before = _snapshot(state)
            _call(agent, "perceive", state, percept, state)
            changed = {k for k, v in _snapshot(state).items() if v != before[k]} - {"rng"}
            assert _rng(state) == before["rng"], f"{where}: perceive() drew random numbers"
            assert changed <= writes, f"{where}: perceive() wrote {sorted(changed - writes)}"
            for delegated in (False, True):
                state.delegated = delegated
                before = _snapshot(state)
                proposal = _call(agent, "propose", state, percept, state)
                if not kernel.draws:
                    assert _rng(state) == before["rng"], f"{where}: propose() drew random numbers"
                if proposal is None:
                    after = _snapshot(state)
                    moved = {k for k in _KEPT if after[k] != before[k] and k not in writes}
                    assert not moved, f"{where}: an abstaining propose() changed {sorted(moved)}"
    return kernel


def _call(agent: Agent, method: str, state: MindState, *args: object) -> object:
    try:
        return call_agent(agent, method, state.cycle, *args)
    except AgentError as error:
        raise AssertionError(str(error)) from error


def _rng(state: MindState) -> object:
    return state.rng.bit_generator.state


def _snapshot(state: MindState) -> dict[str, object]:
    values = {name: _frozen(getattr(state, name)) for name in _KEPT}
    values["scratch"] = _frozen(state.scratch)
    values["rng"] = _rng(state)
    return values


def _frozen(value: object) -> object:
    if isinstance(value, dict):
        return tuple((k, id(v)) for k, v in value.items())
    if isinstance(value, set | list):
        return tuple(sorted(map(repr, value)))
    return value


def check_batch_twin(make_mind: Callable[[int], Mind], batches: Sequence[PerceptBatch]) -> None:
    """Raise ``AssertionError`` unless minds decide ``batches`` in batch exactly as they do
    one by one: the same moves, decision costs, body requests and random draws, cycle
    after cycle.

    ``batches`` are consecutive cycles' percepts (``world.percept_batches()``); row ``j``
    of each is robot ``batch.index[j]``, whose mind is ``make_mind(robot)`` (two twins
    are built per robot, one for each way). Use it on your own agent class once you have
    registered its :class:`~smca.batch.contract.BatchKernel`: it also fails, naming the
    agents, when some agent has no twin (see :func:`check_batch_mind` for minds that mix
    twins and agents without one) or the minds are not decided in batch at all.
    """
    _check_batch(make_mind, batches, twins_only=True)


def check_batch_mind(make_mind: Callable[[int], Mind], batches: Sequence[PerceptBatch]) -> None:
    """:func:`check_batch_twin` for minds that may hold agents without a batch twin (asked
    robot by robot inside the batch): the minds must be decided in batch, and exactly as
    one by one."""
    _check_batch(make_mind, batches, twins_only=False)


def _check_batch(
    make_mind: Callable[[int], Mind], batches: Sequence[PerceptBatch], *, twins_only: bool
) -> None:
    robots = 1 + max((int(batch.index.max()) for batch in batches if len(batch)), default=-1)
    alone = [make_mind(robot) for robot in range(robots)]
    together = [make_mind(robot) for robot in range(robots)]
    plan = BatchMinds(together)
    if not plan.batched.all():
        robot = int(np.argmin(plan.batched))
        raise AssertionError(
            f"{together[robot].name} is not decided in batch: {plan.reasons[robot]}"
        )
    if twins_only:
        twinless = sorted({a.name for m in together for a in m.agents() if kernel_for(a) is None})
        if twinless:
            raise AssertionError(f"no batch twin for {', '.join(twinless)}")
    for batch in batches:
        decision = plan.decide(batch)
        for row, robot in enumerate(batch.index.tolist()):
            action = alone[robot].decide(batch.percept(row))
            where = f"cycle {batch.cycle}, robot {robot}"
            code = int(decision.moves[row])
            assert 0 <= code < len(Move), f"{where}: in batch, move code {code} is not a Move"
            batched = Move(code)
            assert batched is action.move, (
                f"{where}: one by one {action.move.name}, in batch {batched.name}"
            )
            cost = float(decision.decision_costs[row])
            assert cost == action.decision_cost, (
                f"{where}: decision cost one by one {action.decision_cost}, in batch {cost}"
            )
            full = decision.actions.get(row, Action(move=batched, decision_cost=cost))
            for request in ("power_level", "perception_radius"):
                mine, theirs = getattr(full, request), getattr(action, request)
                assert mine == theirs, f"{where}: {request} one by one {theirs}, in batch {mine}"
        for robot, (a, b) in enumerate(zip(alone, together, strict=True)):
            assert a.state.rng.bit_generator.state == b.state.rng.bit_generator.state, (
                f"cycle {batch.cycle}, robot {robot}: the batch drew other random numbers"
            )
