"""What minds must share to be decided together, and the plan of a group's decision.

The plan is the mind's own top-down cycle (:meth:`Mind._top_down_plan`) with each
agent position resolved once: a run of consecutive agents with one batch kernel is one
kernel call for every robot; an agent without a twin (or a layer with its own
``arbitrate``) is a step that :class:`~smca.batch.rows.RowAsker` takes robot by
robot, at the same place.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from typing import NamedTuple

from smca.batch.contract import BatchKernel, kernel_for, mirrored_names, registrations
from smca.core.agent import Agent, acts_unselected
from smca.core.layer import Layer
from smca.core.mind import Mind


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
    """Its place in :attr:`Mind._plan`."""
    level: str
    steps: tuple[RowStep, ...]
    runs: tuple[tuple[int, ...], ...]
    """The positions of each kernel step."""


_SHAPES: dict[Hashable, tuple[Hashable, ...] | str] = {}


def structure(mind: Mind) -> tuple[Hashable, ...] | str:
    """What minds must share to be decided together, or why ``mind`` is decided one by
    one. Worked out once per layout of agent classes (minds are usually built alike),
    unless some agent has an attribute of its own named like a method a kernel mirrors."""
    if type(mind).decide is not Mind.decide:
        return f"{type(mind).__name__} overrides decide"
    if mind.record_trace:
        return "it records its decision trace (record_trace=True)"
    layers = mind.layers
    agents = [agent for layer in layers for agent in layer]
    mirrored = mirrored_names()
    if any(not mirrored.isdisjoint(vars(agent)) for agent in agents):
        return _structure(mind)
    key = (
        registrations(),
        layers[0].agents.index(mind.guard),
        tuple((layer.level, type(layer), len(layer)) for layer in layers),
        tuple(map(type, agents)),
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
