"""The twin contract as data: a kernel names its agent class once (``twin_of``), the
standard twins load on first use, and every kernel decides exactly as its agent class does."""

from __future__ import annotations

import subprocess
import sys

import pytest

from smca.batch import RowsAgent
from smca.batch.contract import (
    BatchKernel,
    kernel_for,
    register_kernel,
    registered_kernels,
    twin_of,
)
from smca.core import Agent, Guard, Layer, Mind
from smca.minds import build_mind
from smca.reactive import SeekOre, reactive_agents
from smca.reflexive import SenseBoundary, Wander, reflexive_agents
from smca.testing import check_batch_twin, check_kernel, random_batch

STANDARD = {
    "AvoidHarmKernel",
    "CollisionGuardKernel",
    "MoveRelativeKernel",
    "SeekKindKernel",
    "SenseBoundaryKernel",
    "WanderKernel",
}


def test_importing_the_layers_loads_no_kernel():
    code = (
        "import sys, smca.minds, smca.reactive, smca.reflexive; "
        "print([m for m in ('smca.reactive.twins', 'smca.reflexive.twins') if m in sys.modules])"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


def test_a_kernel_loads_when_first_asked_for():
    code = (
        "import sys; from smca.batch import kernel_for; from smca.reactive import SeekOre; "
        "k = kernel_for(SeekOre()); print(type(k).__name__, 'smca.reactive.twins' in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["SeekKindKernel", "True"]


def instance_of(cls: type[Agent], kernel: BatchKernel) -> Agent:
    """An agent of ``cls`` or of a subclass twinned by ``kernel``, built with defaults."""
    for candidate in (cls, *_subclasses(cls)):
        try:
            agent = candidate()
        except (TypeError, ValueError):
            continue
        if kernel_for(agent) is kernel:
            return agent
    raise AssertionError(f"no {cls.__name__} can be built with its defaults")


def _subclasses(cls):
    for sub in cls.__subclasses__():
        yield sub
        yield from _subclasses(sub)


def mind_with(agent: Agent, seed: int) -> Mind:
    reflexive, reactive = reflexive_agents(), reactive_agents()
    if isinstance(agent, Guard):
        reflexive[-1] = agent
    elif agent.level == "reflexive":
        reflexive = [a for a in reflexive if a.name != agent.name]
        reflexive.insert(0, agent)
    elif agent.level == "reactive":
        reactive = [a for a in reactive if a.name != agent.name]
        reactive.insert(0, agent)
    layers = [Layer("reflexive", reflexive), Layer("reactive", reactive)]
    if agent.level not in ("reflexive", "reactive"):
        layers.append(Layer(agent.level, [agent]))
    return Mind(layers, seed=seed)


def standard_kernels() -> list[BatchKernel]:
    import examples.batch_twin  # noqa: F401  (registers DisperseKernel)

    return [
        k
        for k in registered_kernels()
        if k.agent_class.__module__.startswith(("smca.", "examples."))
        and k.agent_class
        is not RowsAgent  # every rows-first agent's: tests/batch/test_rows_agent.py
    ]


def test_every_kernel_decides_as_its_agent():
    kernels = standard_kernels()
    names = {type(k).__name__ for k in kernels}
    assert names >= STANDARD | {"DisperseKernel"}
    for kernel in kernels:
        agent_class = type(instance_of(kernel.agent_class, kernel))
        for radius in (1, 3):
            batches = [random_batch(radius * 10 + c, 12, radius, cycle=c) for c in range(4)]
            check_batch_twin(lambda robot, cls=agent_class: mind_with(cls(), robot), batches)


def test_a_twin_is_paired_once_on_the_kernel_and_its_contract_is_checked_data():
    with pytest.raises(TypeError, match="twin_of needs an Agent class"):
        twin_of(int)
    with pytest.raises(TypeError, match="decorates a BatchKernel class"):
        twin_of(SeekOre)(dict)
    with pytest.raises(TypeError, match="'scratch_pad' is not a mind-state field"):

        class Sloppy(BatchKernel):
            reads = ("scratch_pad",)

    wander = kernel_for(Wander())
    assert type(wander).agent_class is Wander and wander.draws
    assert wander.reads_scratch == ("at_border", "toward_middle")
    assert wander.proposes and not wander.perceives
    sense = kernel_for(SenseBoundary())
    assert sense.perceives and not sense.proposes and "scratch.at_border" in sense.writes


def test_a_registered_kernel_replaces_a_declared_one_and_only_kernels_register():
    class Greedy(SeekOre):
        kinds = ("golden_ore",)

    standard = kernel_for(Greedy())
    assert type(standard).__name__ == "SeekKindKernel"

    class GreedyKernel(type(standard)):
        agent_class = Greedy

    mine = register_kernel(GreedyKernel())
    assert kernel_for(Greedy()) is mine and kernel_for(SeekOre()) is standard
    with pytest.raises(TypeError, match="needs a BatchKernel instance"):
        register_kernel(GreedyKernel)


def test_a_method_replaced_on_one_agent_leaves_it_without_a_twin():
    agent = SeekOre()
    agent.wants = lambda percept, state: False
    assert kernel_for(agent) is None and kernel_for(SeekOre()) is not None
    mind = build_mind("reactive")
    assert all(kernel_for(a) is not None for a in mind.agents())


def test_a_method_replaced_on_one_agent_is_honoured_among_minds_built_alike():
    from smca.batch import BatchMinds
    from smca.testing import check_batch_mind

    def make(robot):
        mind = build_mind("reactive", seed=robot)
        if robot % 3 == 0:
            mind.agent("seek_ore").wants = lambda percept, state: percept.energy > 50
        return mind

    plan = BatchMinds([make(robot) for robot in range(6)])
    assert len(plan.groups) == 2 and plan.batched.all()
    batches = [random_batch(40 + c, 6, 3, cycle=c) for c in range(4)]
    check_batch_mind(make, batches)


def test_every_standard_agent_keeps_the_contract_its_twin_declares():
    batches = [random_batch(60 + c, 10, cycle=c) for c in range(3)]
    for agent in build_mind("reactive").agents():
        check_kernel(agent, batches)


def test_a_twin_whose_agent_breaks_its_declared_contract_is_named():
    class Dicey(SeekOre):
        def propose(self, percept, state):
            state.rng.random()
            return super().propose(percept, state)

    class Nosy(SeekOre):
        def perceive(self, percept, state):
            state.memory["seen"] = True

    @twin_of(Dicey)
    class DiceyKernel(type(kernel_for(SeekOre()))):
        pass

    @twin_of(Nosy)
    class NosyKernel(type(kernel_for(SeekOre()))):
        pass

    batches = [random_batch(70, 6)]
    with pytest.raises(AssertionError, match="DiceyKernel, cycle 0, row 0: propose\\(\\) drew"):
        check_kernel(Dicey(), batches)
    with pytest.raises(AssertionError, match="NosyKernel, cycle 0, row 0: perceive\\(\\) wrote"):
        check_kernel(Nosy(), batches)
