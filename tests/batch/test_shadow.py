"""Shadow mode: the reference beside the batch, on a sample of worlds and minds, and the
first difference named when a twin breaks its contract."""

from __future__ import annotations

import numpy as np
import pytest

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.hosting import Simulation, mind_seeds
from smca.batch import BatchMinds
from smca.batch.contract import twin_of
from smca.batch.shadow import SHADOW_VARIABLE, ShadowMismatch
from smca.core import BORDER, Layer, Mind, Move, Proposal
from smca.minds import build_mind
from smca.reactive import ReactiveAgent, reactive_agents
from smca.reflexive import Wander, reflexive_agents
from smca.reflexive.twins import WanderKernel
from smca.testing import LEGEND, random_batch

WORLDS = {
    "default": WorldConfig.scaled(16, 6, max_cycles=20),
    "crowded": WorldConfig.scaled(12, 12, block_fraction=0.25, max_cycles=12, respawn_dead=True),
}


class Remembering(ReactiveAgent):
    """A user's agent without a twin: it remembers last cycle's percept and sometimes acts."""

    def propose(self, percept, state):
        last = state.memory.get("last")
        state.memory["last"] = percept
        state.memory["seen"] = state.memory.get("seen", 0) + 1
        if last is not None and last.energy > percept.energy + 1 and state.memory["seen"] % 3:
            return Proposal.act(Move.E, "weaker than last cycle")
        return None


def probing_mind(seed) -> Mind:
    """The reactive mind with a user's agent that remembers and sometimes acts."""
    layers = [
        Layer("reflexive", reflexive_agents()),
        Layer("reactive", [Remembering(), *reactive_agents()]),
    ]
    return Mind(layers, name="probing", seed=seed)


@pytest.mark.parametrize("mind", ["reactive", "deliberative", "metacontrol", "probing"])
@pytest.mark.parametrize("world", WORLDS)
def test_a_sample_of_worlds_and_minds_runs_in_shadow_mode(world, mind, monkeypatch):
    monkeypatch.setenv(SHADOW_VARIABLE, "1")
    config = WORLDS[world]
    make = probing_mind if mind == "probing" else (lambda s: build_mind(mind, seed=s))
    simulation = Simulation(
        FungusWorld(config, seed=2), [make(s) for s in mind_seeds(2, config.robots)], batch=True
    )
    assert simulation.plan.shadow
    simulation.run()
    assert simulation.world.done


def mind_with(wander: Wander, seed: int) -> Mind:
    reflexive = [a if not isinstance(a, Wander) else wander for a in reflexive_agents()]
    return Mind([Layer("reflexive", reflexive), Layer("reactive", reactive_agents())], seed=seed)


class Contrary(Wander):
    """Turns back every cycle: its twin below wrongly wanders."""

    def propose(self, percept, state):
        return super().propose(percept, state) and None or None


@twin_of(Contrary)
class WrongKernel(WanderKernel):
    pass


class Quiet(Wander):
    def propose(self, percept, state):
        return super().propose(percept, state)


@twin_of(Quiet)
class NoisyKernel(WanderKernel):
    """Draws one number too many for every row."""

    def propose(self, slots, state):
        super().propose(slots, state)
        state.uniforms(np.arange(state.rows))


class Counting(Wander):
    def propose(self, percept, state):
        state.memory["wandered"] = state.memory.get("wandered", 0) + 1
        return super().propose(percept, state)


@twin_of(Counting)
class ForgetfulKernel(WanderKernel):
    """Writes nothing of the count its agent keeps."""


@pytest.mark.parametrize(
    ("agent", "problem"),
    [
        (Contrary, r"cycle 0, robot \d+ \('reactive'\): move alone STAY, in batch"),
        (Quiet, r"cycle 0, robot 0 \('reactive'\): the generator's state differs"),
        (Counting, r"cycle 0, robot 0 \('reactive'\): state.memory: keys \['wandered'\]"),
    ],
)
def test_shadow_mode_names_the_first_difference(agent, problem):
    minds = [mind_with(agent(), robot) for robot in range(6)]
    plan = BatchMinds(minds, shadow=True)
    assert plan.batched.all()
    batch = random_batch(5, 6, cycle=0)
    batch.windows[batch.windows != LEGEND[BORDER]] = LEGEND["empty"]  # nothing to seek:
    batch.blocked[:] = batch.windows == LEGEND[BORDER]  # the wanderer decides every robot
    with pytest.raises(ShadowMismatch, match=problem):
        plan.decide(batch)
    plan = BatchMinds([mind_with(agent(), robot) for robot in range(6)])
    assert not plan.shadow
    plan.decide(batch)  # without the shadow, nothing checks
