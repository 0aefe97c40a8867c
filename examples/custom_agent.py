"""Your own agents in an SMCA mind: a reactive seeker and a BDI agent, run in Fungus World.

Run it:  python examples/custom_agent.py

An agent is a small class with one job. To make your own, subclass a standard agent and
override the one method that says what is different about yours:

- a reactive seeker (``SeekKind``) overrides ``wants``: when its drive is on;
- a BDI agent (``BDICollect``, ``DeliberativeAgent``) overrides ``choose``: what it
  pursues this cycle (or ``chosen_by``: what it does when a higher layer picks it).

Then put your agents in layers next to the standard ones and build a ``Mind``.
"""

from __future__ import annotations

from fungus_world import FungusWorld, WorldConfig
from fungus_world.hosting import run_minds
from smca.core import Layer, Mind, MindState, Percept
from smca.deliberative import (
    BDICollect,
    BDIParameters,
    Deliberation,
    DesireChoice,
    deliberative_agents,
)
from smca.reactive import SeekKind, reactive_agents
from smca.reflexive import reflexive_agents


class WellFedGoldSeeker(SeekKind):
    """Steers to the nearest golden ore in view, on its own only while well fed."""

    kinds = ("golden_ore",)
    tunable = ("avoid", "min_energy")  # what mind.adjust("seek_golden_ore.min_energy", ...) may set

    def __init__(self, name: str = "seek_golden_ore", *, min_energy: float = 40.0, **kw):
        # Named like the standard seeker it replaces, so the BDI agents steer with it.
        super().__init__(name, **kw)
        self.min_energy = min_energy

    def wants(self, percept: Percept, state: MindState) -> bool:
        return percept.energy > self.min_energy


class GoldRush(BDICollect):
    """Collects golden ore, and goes for gold it knows of whenever energy is above
    ``min_energy``, even when the standard thresholds would make another desire dominate."""

    def __init__(self, min_energy: float = 45.0, **kw):
        super().__init__("golden_ore", name="gold_rush", **kw)
        self.min_energy = min_energy

    def choose(self, bdi: Deliberation, state: MindState) -> DesireChoice | None:
        gold = bdi.best(self.kinds())  # the best-utility golden ore known, planned with A*
        energy = bdi.beliefs.energy
        if gold is not None and energy > self.min_energy:
            return DesireChoice(self.desire, gold, f"gold rush (energy {energy:.0f})")
        return super().choose(bdi, state)  # otherwise behave like the standard collector


def gold_rush_mind(seed: int = 0) -> Mind:
    """The standard deliberative mind with the two agents above swapped in."""
    reactive = [a for a in reactive_agents() if a.name != "seek_golden_ore"]
    reactive.insert(1, WellFedGoldSeeker())  # after avoid_harm, the highest priority

    params = BDIParameters()  # one set of BDI thresholds, shared by the whole layer
    standard = deliberative_agents(params)  # cure, eat, golden ore, crystal, ore, explore
    deliberative = [standard[0], GoldRush(params=params), *standard[1:]]

    layers = [
        Layer("reflexive", reflexive_agents()),
        Layer("reactive", reactive),
        Layer("deliberative", deliberative),
    ]
    return Mind(layers, name="gold_rush", seed=seed, record_trace=True)


def main(cycles: int = 300, seed: int = 1) -> None:
    # The default world with fungus growing back faster, so the robot can last the run.
    config = WorldConfig(robots=1, kinds={"standard_fungus": {"respawn_rate": 0.15}})
    world = FungusWorld(config, seed=seed)
    mind = gold_rush_mind(seed)
    world.reset()
    metrics = run_minds(world, [mind], cycles=cycles)

    summary = metrics.summary()
    print(f"mind {mind.name!r}, levels {', '.join(mind.levels)}")
    for key in ("cycles", "alive", "score_mean", "efficiency", "collected_golden_ore_mean"):
        print(f"  {key:<26} {summary[key]:g}")

    rushes = [t for t in mind.trace if any(e.agent == "gold_rush" for e in t.entries)]
    print(f"gold_rush dominated {len(rushes)} of {len(mind.trace)} cycles; a few of them:")
    for trace in rushes[:3]:
        print(" ", trace)


if __name__ == "__main__":
    main()
