"""Field minds and run_field: the mind ladder, learners kept across iterations, summaries."""

from __future__ import annotations

import pytest

from fungus_world.field import FieldConfig, FieldWorld, TaskSpec, field_mind, run_field
from smca.core import Mind
from smca.learning.radio_agents import LinkMobilityLearner, TransmitPowerLearner

TINY = FieldConfig(
    rows=8,
    cols=8,
    chargers=1,
    battery_capacity_j=8000.0,
    tasks=[
        TaskSpec(name="ploughing", robots=2, base_slots=2),
        TaskSpec(name="levelling", robots=1, base_slots=1),
        TaskSpec(name="sowing", robots=1, base_slots=1),
    ],
    edges=[("ploughing", "levelling"), ("levelling", "sowing")],
    slots=40,
)


def test_mind_levels():
    reactive = field_mind("reactive", seed=0)
    learning = field_mind("learning", "qlearning", seed=0)
    assert isinstance(reactive, Mind) and reactive.levels == ["reflexive", "reactive"]
    assert learning.levels == ["reflexive", "reactive", "learning"]
    kinds = [type(a) for a in learning.layer("learning")]
    assert kinds == [TransmitPowerLearner, LinkMobilityLearner]
    assert [a.name for a in learning.layer("reactive")] == ["recharge", "work_cell", "seek_task"]
    with pytest.raises(ValueError, match="unknown field mind level"):
        field_mind("metacognition")


def test_reactive_robots_work_the_pipeline_and_recharge():
    world = FieldWorld(TINY, seed=1)
    minds = [field_mind("reactive", seed=i) for i in range(world.n_robots)]
    percepts = world.reset()
    charged = False
    for _ in range(150):
        percepts = world.step([m.decide(p) for m, p in zip(minds, percepts, strict=True)]).percepts
        charged |= world.metrics.charged_energy_j > 0
    done = world.metrics.cells_completed
    assert done["ploughing"] > 0 and done["levelling"] > 0
    assert charged  # low batteries sent robots to the charger
    # reactive minds ask for no level: the world sends at its default, full power L = 10
    assert all(m.decide(p).power_level is None for m, p in zip(minds, percepts, strict=True))
    assert world.config.power_level == 10


@pytest.mark.parametrize("kind", ["qlearning", "madqrl"])
def test_run_field_keeps_learners_across_iterations(kind):
    result = run_field(TINY, kind, "learning", seed=2, iterations=2)
    assert len(result.iterations) == 2
    assert result.memory_bytes[0] > 0
    s = result.summary()
    assert s["iterations"] == 2 and s["slots_per_iteration"] == 40 and s["learner"] == kind
    total = result.total
    assert s["transmissions_attempted"] == sum(m.transmissions_attempted for m in result.iterations)
    assert s["bits_per_joule"] == pytest.approx(
        total.delivered_bits / (total.transmit_energy_j + total.motion_energy_j)
    )
    assert 0.0 <= s["success_rate"] <= 1.0 and s["wall_time_s"] > 0
    assert s["learner_choices"] > 0 and s["learner_memory_bytes"] == result.memory_bytes[-1]
    assert all(isinstance(v, (int, float, str)) for v in s.values())
    rows = result.iteration_summaries()
    assert [r["iteration"] for r in rows] == [1, 2]


def test_run_field_is_deterministic():
    a = run_field(TINY, "qlearning", "learning", seed=3, iterations=2).summary()
    b = run_field(TINY, "qlearning", "learning", seed=3, iterations=2).summary()
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b
    reactive = run_field(TINY, "qlearning", "reactive", seed=3, iterations=1).summary()
    assert reactive["learner_memory_bytes"] == 0 and reactive["mind"] == "reactive"
