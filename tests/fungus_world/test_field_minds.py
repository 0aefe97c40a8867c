"""Field minds and run_field: the layers of Fig. 1, the presets reaching the learners,
the arms, learners kept across iterations, summaries."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fungus_world import ConfigError
from fungus_world.field import (
    FIELD_ARMS,
    BDIRecharge,
    BDIWork,
    FieldConfig,
    FieldWorld,
    TaskSpec,
    field_mind,
    run_field,
)
from fungus_world.link import LinkConfig
from smca.core import Mind, Move
from smca.learning import MADQRLLearner, TabularQLearner
from smca.learning.radio_agents import (
    LinkMobilityLearner,
    ReceiverMobilityLearner,
    TransmitPowerLearner,
)
from smca.learning.uniform import UniformChoice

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
    transmission="packet",
    radio={"slot_fading": "draw"},  # these tests are about the minds and the pipeline
    # a packet's amplifier energy would price a move at 3.8e5 dB (D_S's default formula)
    minds={"move_cost_db": 10.0},
)


def test_the_paper_minds_have_the_four_layers_of_fig_1():
    learning = field_mind("learning", "madqrl", seed=0)
    assert isinstance(learning, Mind)
    assert learning.levels == ["reflexive", "reactive", "deliberative", "learning"]
    assert [type(a) for a in learning.layer("deliberative")] == [BDIRecharge, BDIWork]
    kinds = [type(a) for a in learning.layer("learning")]
    assert kinds == [TransmitPowerLearner, ReceiverMobilityLearner]
    assert [a.name for a in learning.layer("reactive")] == ["recharge", "work_cell", "seek_task"]
    assert field_mind("reactive", seed=0).levels == ["reflexive", "reactive"]
    assert field_mind("deliberative", seed=0).levels[-1] == "deliberative"
    with pytest.raises(ValueError, match="unknown field mind level"):
        field_mind("metacognition")
    with pytest.raises(ValueError, match="unknown learner kind"):
        field_mind("learning", "sarsa")


def test_paper_and_tuned_settings_reach_the_field_learners():
    paper = FieldConfig.preset("paper")
    minds = paper.resolved_minds
    mind = field_mind("learning", "madqrl", 0, minds=minds, power_levels=50)
    power, mobility = mind.layer("learning").agents
    assert power.learner.n_actions == 50 and power.lowest_level == 1  # levels 1..50
    c = power.learner.config
    assert (c.optimizer, c.loss, c.batch_size, c.learning_starts) == ("sgd", "mse", 1, 1)
    assert c.epsilon == paper.minds.learning.transmitter_epsilon
    assert mobility.move_cost_db == paper.move_cost_db and mobility.reposition
    assert power.power_cost_mbps == paper.power_cost_mbps
    # the one learner configuration of both scenarios, with the field's changes laid over it
    from fungus_world.field.mindconfig import FIELD_LEARNING_CHANGES
    from fungus_world.link.presets import deep_merge

    shared = LinkConfig().learning.model_dump()
    assert paper.minds.learning.model_dump() == deep_merge(shared, FIELD_LEARNING_CHANGES)
    assert (power.learner.config.gamma, power.learner.learning_rate) == (0.0, 0.003)
    b = mobility.learner.config
    assert (b.gamma, b.learning_rate, b.reward_scale) == (0.9, 0.001, 20.0)
    assert b.replay_capacity is None  # E unbounded, the paper preset's

    tuned = FieldConfig.preset("tuned")
    assert tuned.power_levels == 10 and tuned.transmission == "packet"
    mind = field_mind("learning", "madqrl", 0, minds=tuned.resolved_minds, power_levels=10)
    assert mind.levels == ["reflexive", "reactive", "learning"]  # the old minds: no BDI
    power, mobility = mind.layer("learning").agents
    assert isinstance(mobility, LinkMobilityLearner) and power.learner.n_actions == 11
    assert (power.learner.config.optimizer, power.learner.config.batch_size) == ("adam", 32)


def test_a_toml_file_sets_the_minds_over_a_preset(tmp_path):
    path = tmp_path / "field.toml"
    path.write_text(
        "rows = 8\ncols = 8\n\n[minds]\nlow_battery = 0.2\nmove_cost_db = 4.0\n\n"
        "[minds.learning.madqrl]\nlearning_rate = 0.0002\n"
    )
    cfg = FieldConfig.preset_file("paper", str(path))
    assert cfg.minds.low_battery == 0.2 and cfg.minds.move_cost_db == 4.0
    assert cfg.minds.learning.madqrl.learning_rate == 0.0002
    assert cfg.minds.learning.madqrl.batch_size == 1  # the rest stays the preset's
    path.write_text("[minds]\nlow_battery = 0.99\n")
    with pytest.raises(ConfigError, match="minds: .*low_battery"):
        FieldConfig.preset_file("paper", str(path))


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
    # minds without learners ask for no level: the world sends at its default, full power
    assert all(m.decide(p).power_level is None for m, p in zip(minds, percepts, strict=True))
    assert world.config.power_level == 50


def test_bdi_robots_work_the_pipeline_too():
    world = FieldWorld(TINY, seed=1)
    minds = [field_mind("deliberative", seed=i) for i in range(world.n_robots)]
    percepts = world.reset()
    for _ in range(150):
        percepts = world.step([m.decide(p) for m, p in zip(minds, percepts, strict=True)]).percepts
    done = world.metrics.cells_completed
    assert done["ploughing"] > 0 and done["levelling"] > 0
    chose = {m.last_trace.dominant.agent for m in minds}
    assert chose & {"bdi_work", "bdi_recharge", "work_cell", "seek_task", "recharge"}


@pytest.mark.parametrize("arm", FIELD_ARMS)
def test_every_arm_runs_and_keeps_its_learners_across_iterations(arm):
    result = run_field(TINY, arm, seed=2, iterations=2)
    s = result.summary()
    assert s["iterations"] == 2 and s["slots_per_iteration"] == 40 and s["arm"] == arm
    total = result.total
    assert s["radio_energy_efficiency"] == pytest.approx(
        total.delivered_bits
        / (total.transmit_energy_j + total.link_motion_energy_j + total.reposition_energy_j)
    )
    assert s["delivery_ratio"] == pytest.approx(total.messages_delivered / total.messages_created)
    assert 0.0 <= s["success_rate"] <= 1.0 and s["wall_time_s"] > 0
    assert all(isinstance(v, (int, float, str)) for k, v in s.items() if k != "learner")
    assert s["learner"] == (None if arm in ("full-power", "random", "oracle") else arm)
    if arm in ("full-power", "oracle"):
        assert result.learners == [] and s["link_moves"] == 0 and s["learner_memory_bytes"] == 0
        return
    kinds = {"madqrl": MADQRLLearner, "random": UniformChoice}
    expected = kinds.get(arm, TabularQLearner)
    assert len(result.learners) == 2 * 4 and result.decisions.shape == (2, 8)
    acted = [x for x in result.learners if x["acted"]]
    assert acted and all(x["decisions"] > 0 for x in acted)
    assert all(x["finite"] for x in result.learners)  # no learner diverged
    if arm != "random":
        assert result.memory_bytes[-1] == sum(x["memory_bytes"] for x in acted)
    if arm == "madqrl":  # what E holds, for the memory at other capacities of E
        for x in acted:
            stored, rest = divmod(x["memory_breakdown"]["replay_filled"], x["transition_bytes"])
            assert rest == 0 and 0 < stored <= x["decisions"]
    never = [x for x in result.learners if not x["acted"]]
    # the first task's robots receive nothing: their mobility learners never act
    assert any(x["task"] == "ploughing" and "mobility" in x["agent"] for x in never)
    assert s["learners_never_acting"] == len(never)
    minds_learner = field_mind("learning", "uniform" if arm == "random" else arm, 0)
    assert isinstance(minds_learner.layer("learning").agents[0].learner, expected)


def test_link_moves_are_counted_and_charged():
    cells = TINY.updated(minds={"mobility": "receiver"})  # the receiver's task-cell moves
    result = run_field(cells, "random", seed=3, iterations=2)
    total = result.total
    assert total.link_moves > 0 and total.link_moves <= total.moves
    assert 0 < total.link_motion_energy_j <= total.motion_energy_j
    reactive = run_field(cells, "full-power", seed=3, iterations=1).total
    assert reactive.link_moves == 0 and reactive.link_motion_energy_j == 0


def test_repositioning_steps_are_counted_and_charged_apart_from_driving():
    stream = TINY.updated(transmission="stream")
    total = run_field(stream, "random", seed=3, iterations=2).total
    assert total.link_moves == 0 and total.repositions > 0
    assert total.move_energy_j == pytest.approx(total.reposition_energy_j)
    assert total.move_energy_j > 0
    assert total.radio_energy_j == pytest.approx(total.transmit_energy_j + total.move_energy_j)
    assert run_field(stream, "full-power", seed=3, iterations=1).total.repositions == 0


def test_run_field_is_deterministic():
    a = run_field(TINY, "qlearning-compact", seed=3, iterations=2).summary()
    b = run_field(TINY, "qlearning-compact", seed=3, iterations=2).summary()
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b
    reactive = run_field(TINY, "madqrl", "reactive", seed=3, iterations=1).summary()
    assert reactive["learner_memory_bytes"] == 0 and reactive["mind"] == "reactive"


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.integers(-6, 6), st.integers(-6, 6)), unique=True, max_size=30),
    st.sampled_from([0.0, 0.1, 0.25, 1.0 / 3.0, -0.2]),
    st.tuples(st.integers(0, 9), st.integers(0, 9)),
)
def test_the_bdi_appraisal_is_the_first_of_the_sorted_options(known, cost, position):
    """The work agent's kept appraisal (best option, each cell's utility) is what its
    sorted options give: most utility first, the lowest cell on ties; a second look at
    the same percept reads the kept one."""
    import numpy as np

    from smca.core import Percept

    percept = Percept(
        cycle=0,
        position=position,
        heading=Move.N,
        energy=1.0,
        energy_cap=1.0,
        diseased=False,
        window=np.zeros((1, 1), dtype=np.int8),
        blocked=np.zeros((1, 1), dtype=bool),
        robots=np.zeros((1, 1), dtype=bool),
        legend={"empty": 0},
        radius=0,
        extras={"known_tasks": tuple(known)},
    )
    agent = BDIWork("bdi_work", path_cost=cost)
    options = agent.options(percept)
    for _ in range(2):
        best, utility_of = agent.appraise(percept)
        assert best == (options[0] if options else None)
        assert utility_of == {cell: u for u, cell in options}
