"""What minds must share to be decided together, and their plan, as pure data.

A group's plan is the mind's own top-down cycle (:attr:`Mind.plan`) with each agent
position resolved once: a run of consecutive agents with one batch kernel is one kernel
call for every robot; an agent without a twin (or a layer with its own ``arbitrate``)
is a step that :class:`~smca.batch.rows.RowAsker` takes robot by robot, at the same
place. Nothing here runs: :mod:`smca.batch.group` follows the plan.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from itertools import chain
from operator import attrgetter
from typing import NamedTuple

from smca.batch.contract import BatchKernel, kernel_for, mirrored_names, registrations
from smca.core.agent import Agent, acts_unselected
from smca.core.layer import Layer
from smca.core.mind import Mind


class PerceiveStep(NamedTuple):
    """A perceiving agent, in the mind's perceive order: its position and its kernel
    (``None``: it has no twin and perceives robot by robot)."""

    position: int
    kernel: BatchKernel | None


class RowStep(NamedTuple):
    """A step of a layer: consecutive agents that share one kernel (``kernel``), or
    agents without one, asked robot by robot (``kernel`` is ``None``)."""

    positions: tuple[int, ...]
    kernel: BatchKernel | None
    run: int
    """Which of the tier's kernel runs (kernel steps)."""
    layer_wide: bool
    """The layer's own ``arbitrate`` over all its volunteers (a layer subclass)."""
    rest: int | None
    """Where the layer's volunteers go on after this step (``None``: the layer is done),
    for a robot that leaves the batch here."""


class Tier(NamedTuple):
    """A deciding layer of the plan, top down."""

    index: int
    """Its place in :attr:`Mind.plan`."""
    level: str
    steps: tuple[RowStep, ...]
    runs: tuple[tuple[int, ...], ...]
    """The positions of each kernel step."""


class GroupPlan(NamedTuple):
    """How a group of minds of one structure decides, position by position (agents
    numbered bottom layer first, in layer order)."""

    kernels: tuple[BatchKernel | None, ...]
    """Each position's kernel (``None``: no twin)."""
    levels: tuple[str, ...]
    guard: int
    """The guard's position."""
    perceive_steps: tuple[PerceiveStep, ...]
    tiers: tuple[Tier, ...]
    mixed: bool
    """Whether some agent is asked robot by robot."""
    watched: tuple[str, ...]
    """``scratch`` entries a twin's agent reads, which an agent without a twin may change."""

    @property
    def distinct_kernels(self) -> tuple[BatchKernel, ...]:
        return tuple(k for k in dict.fromkeys(self.kernels) if k is not None)


_AGENTS = attrgetter("agents")


def positions(mind: Mind) -> list[Agent]:
    """The mind's agents by position, bottom layer first (in C loops: a sweep lists
    every agent of a thousand minds)."""
    return list(chain.from_iterable(map(_AGENTS, mind.layers)))


def compile_plan(mind: Mind) -> GroupPlan:
    """The plan of the group whose first member is ``mind`` (see :func:`structure`)."""
    flat = positions(mind)
    position = {id(agent): p for p, agent in enumerate(flat)}
    kernels = tuple(kernel_for(a) for a in flat)
    perceive_steps = tuple(
        PerceiveStep(position[id(a)], kernels[position[id(a)]]) for a in mind.perceivers
    )
    tiers = tuple(_tiers(mind, position, kernels))
    mixed = any(step.kernel is None for step in perceive_steps) or any(
        step.kernel is None for tier in tiers for step in tier.steps
    )
    distinct = [k for k in dict.fromkeys(kernels) if k is not None]
    return GroupPlan(
        kernels=kernels,
        levels=tuple(layer.level for layer in mind.layers for _ in layer),
        guard=position[id(mind.guard)],
        perceive_steps=perceive_steps,
        tiers=tiers,
        mixed=mixed,
        watched=tuple(sorted({key for k in distinct for key in k.reads_scratch})),
    )


def _tiers(
    mind: Mind, position: dict[int, int], kernels: tuple[BatchKernel | None, ...]
) -> list[Tier]:
    tiers = []
    for index, plan in enumerate(mind.plan):
        if not plan.deciding:
            continue
        steps: list[RowStep] = []
        runs: list[tuple[int, ...]] = []
        if type(plan.layer).arbitrate is not Layer.arbitrate:
            positions = tuple(position[id(a)] for a in plan.volunteers)
            steps.append(RowStep(positions, None, -1, True, None))
        else:
            for k, agent in enumerate(plan.volunteers):
                p = position[id(agent)]
                kernel = kernels[p]
                if kernel is not None and not kernel.proposes:
                    continue  # it abstains on its own initiative
                last = steps[-1] if steps else None
                if last is not None and last.kernel is kernel:
                    run = last.run
                    if kernel is not None:
                        runs[run] = (*runs[run], p)
                    steps[-1] = last._replace(positions=(*last.positions, p), rest=k + 1)
                else:
                    run = -1
                    if kernel is not None:
                        run = len(runs)
                        runs.append((p,))
                    steps.append(RowStep((p,), kernel, run, False, k + 1))
        tiers.append(Tier(index, plan.level, tuple(steps), tuple(runs)))
    return tiers


_SHAPES: dict[Hashable, tuple[Hashable, ...] | str] = {}
_LEVEL = attrgetter("level")


def structure(mind: Mind) -> tuple[Hashable, ...] | str:
    """What minds must share to be decided together, or why ``mind`` is decided one by
    one. Worked out once per layout of agent classes (minds are usually built alike),
    unless some agent has an attribute of its own named like a method a kernel mirrors."""
    if type(mind).decide is not Mind.decide:
        return f"{type(mind).__name__} overrides decide"
    if mind.record_trace:
        return "it records its decision trace (record_trace=True)"
    layers = mind.layers
    agents = positions(mind)
    if not mirrored_names().isdisjoint(chain.from_iterable(map(vars, agents))):
        return _structure(mind)
    key = (  # flat, in C loops: a sweep builds this for every mind of every world
        registrations(),
        layers[0].agents.index(mind.guard),
        len(layers),
        *map(_LEVEL, layers),
        *map(type, layers),
        *map(len, layers),
        *map(type, agents),
    )
    shape = _SHAPES.get(key)
    if shape is None:
        if len(_SHAPES) > 256:
            _SHAPES.clear()
        shape = _SHAPES[key] = _structure(mind)
    return shape


def _structure(mind: Mind) -> tuple[Hashable, ...] | str:
    shape: list[Hashable] = [mind.layers[0].agents.index(mind.guard)]
    for layer in mind.layers:
        entries: list[Hashable] = []
        for agent in layer:
            if type(agent).reads_trace:
                return (
                    f"agent {agent.name!r} ({type(agent).__name__}) reads state.last_trace, "
                    "which deciding in batch does not keep"
                )
            kernel = kernel_for(agent)
            if kernel is None:
                perceives = type(agent).perceive is not Agent.perceive
                entries.append((None, acts_unselected(agent), perceives))
            else:
                entries.append(kernel)
        custom = type(layer).arbitrate is not Layer.arbitrate
        shape.append((layer.level, type(layer) if custom else None, tuple(entries)))
    guard = kernel_for(mind.guard)
    if guard is None or type(guard).legalise is BatchKernel.legalise:
        return f"its guard {mind.guard.name!r} ({type(mind.guard).__name__}) has no batch twin"
    return tuple(shape)


def groups_of(minds: Sequence[Mind]) -> tuple[list[list[int]], dict[int, str]]:
    """The indices of minds that share a structure, and why the others are decided one
    by one."""
    by_shape: dict[Hashable, list[int]] = {}
    reasons: dict[int, str] = {}
    for i, mind in enumerate(minds):
        shape = structure(mind)
        if isinstance(shape, str):
            reasons[i] = shape
        else:
            by_shape.setdefault(shape, []).append(i)
    return list(by_shape.values()), reasons
