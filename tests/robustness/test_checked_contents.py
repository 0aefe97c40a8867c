"""What no run can produce is refused wherever it comes from: a mind config, a higher
layer at run time, or a checkpoint (one declaration per parameter checks all three)."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest
import torch

from fungus_world.classic import WorldConfig
from fungus_world.errors import ConfigError
from smca.core import Mind, MindError
from smca.deliberative.parameters import PARAMETER_NAMES
from smca.learning import CheckpointError, MADQRLConfig, MADQRLLearner, TabularQConfig
from smca.learning.quantise import StateQuantiser
from smca.limits import use_limits
from smca.mindconfig import mind_spec_from_mapping
from smca.minds import build_mind
from smca.registry import agent_class

BAD_VALUES = [math.nan, math.inf, "often", -(10**12), 10**12, [1, 2]]


def tunable_parameters():
    """Each tunable parameter of each standard agent class once (the BDI agents share
    theirs)."""
    seen = set()
    for agent in build_mind("metacognition", seed=0).agents():
        for key in agent.tunable:
            owner = "bdi" if key in PARAMETER_NAMES else type(agent)
            if (owner, key) not in seen:
                seen.add((owner, key))
                yield pytest.param(agent, key, id=f"{agent.name}.{key}")


@pytest.mark.parametrize(("agent", "key"), list(tunable_parameters()))
def test_every_tunable_parameter_refuses_what_no_run_sets_and_keeps_its_value(agent, key):
    before = getattr(agent, key)
    refused = 0
    for value in BAD_VALUES:
        try:
            setattr(agent, key, value)
        except (TypeError, ValueError):
            refused += 1
            assert getattr(agent, key) == before or before != before
        else:
            setattr(agent, key, before)
    assert refused >= 4, f"{agent.name}.{key} took {len(BAD_VALUES) - refused} of {BAD_VALUES}"


def test_a_mind_config_and_a_checkpoint_use_the_same_check():
    spec = mind_spec_from_mapping(
        {"layers": {"reflexive": {"agents": [{"type": "Wander", "turn_probability": "often"}]}}}
    )
    with pytest.raises(MindError, match="turn_probability: Input should be a valid number"):
        spec.build()
    wander = build_mind("reactive").agent("wander")
    with pytest.raises(ValueError, match="turn_probability: Input should be a valid number"):
        wander.turn_probability = "often"


@pytest.mark.parametrize("cost", [math.nan, -1e308, math.inf, "cheap"])
def test_decision_costs_are_checked_when_the_mind_is_made(cost):
    with pytest.raises(MindError, match="decision_costs.reactive"):
        mind_spec_from_mapping({"base": "reactive", "decision_costs": {"reactive": cost}})
    with pytest.raises(MindError, match="decision_costs.reactive"):
        Mind(list(build_mind("reactive").layers), decision_costs={"reactive": cost})


def test_a_world_that_asks_for_too_much_memory_is_refused_naming_the_field():
    with pytest.raises(ConfigError, match=r"^size: a 30000x30000 world .* over the 1.0 GiB"):
        WorldConfig(size=30000)
    with pytest.raises(ConfigError, match="^robots: "):
        WorldConfig(size=1000, robots=100_000)
    with pytest.raises(ConfigError, match="^height and width: "):
        WorldConfig(height=40_000, width=40_000)
    with use_limits(max_world_bytes=64 * 2**30):
        assert WorldConfig(size=30000).cells == 9 * 10**8  # a limit raised is a limit
    assert WorldConfig(size=2000, robots=1000).robots == 1000  # big, but not absurd


def test_a_dense_table_over_the_learner_limit_is_refused_and_sparse_is_not():
    quantiser = StateQuantiser(low=[0.0], high=[1.0], bins=[120_000_000])
    with pytest.raises(ValueError, match="dense table of 120000000 states x 7 actions"):
        TabularQConfig(n_actions=7, quantiser=quantiser)
    assert TabularQConfig(n_actions=7, quantiser=quantiser, table="sparse").table == "sparse"
    with pytest.raises(ValueError, match="replay memory of 100000000 transitions"):
        MADQRLConfig(n_actions=7, replay_capacity=100_000_000)


def saved_madqrl(tmp_path, change):
    learner = MADQRLLearner(MADQRLConfig(n_actions=3, batch_size=2, replay_capacity=8))
    rng = np.random.default_rng(0)
    for _ in range(4):
        learner.observe(rng.normal(size=2), 1, 0.5, rng.normal(size=2))
    path = tmp_path / "m.pt"
    learner.save(path)
    data = torch.load(path, weights_only=True)
    change(data)
    torch.save(data, path)
    return path


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d["optimizer"]["param_groups"][0].update(lr=math.inf), "learning rate"),
        (lambda d: d["optimizer"]["param_groups"][0].update(momentum=0.5), "momentum differ"),
        (lambda d: d["replay"]["rewards"].__setitem__(0, math.nan), "replay rewards"),
        (lambda d: d["replay"]["actions"].__setitem__(0, 7), "replay actions outside"),
        (lambda d: d["target"].__setitem__("0.bias", torch.zeros(5)), "target weights: 0.bias"),
        (lambda d: d.update(runtime='{"steps": -1}'), "run-time state holds"),
        (lambda d: d["history"].__setitem__(0, math.inf), "window"),
        (lambda d: d.update(extra=1), "holds"),
    ],
)
def test_a_madqrl_checkpoint_holds_only_what_a_run_of_its_config_writes(tmp_path, change, message):
    with pytest.raises(CheckpointError, match=message):
        MADQRLLearner.load(saved_madqrl(tmp_path, change))


def test_a_madqrl_checkpoint_survives_its_own_round_trip(tmp_path):
    loaded = MADQRLLearner.load(saved_madqrl(tmp_path, lambda d: None))
    assert loaded.steps == 0 and len(loaded.replay) == 4


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("this:X", "standard library"),
        ("antigravity:X", "standard library"),
        ("./agents:X", "not a module name"),
        ("/tmp/agents:X", "not a module name"),
        (".agents:X", "not a module name"),
        ("agents.py:X", "no module 'agents'"),
        ("no_such_module_here:X", "run smca from the folder that holds no_such_module_here.py"),
        ("smca.reactive:NotThere", "has no 'NotThere'"),
        ("smca.core:Mind", "is not an smca Agent class"),
    ],
)
def test_a_module_agent_type_is_looked_up_before_anything_is_imported(spec, message, tmp_path):
    before = set(sys.modules)
    with pytest.raises(MindError, match=message):
        agent_class(spec)
    assert not {"this", "antigravity"} & (set(sys.modules) - before)


def test_a_module_is_found_only_in_the_working_directory_or_installed_packages(
    tmp_path, monkeypatch
):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "far_agents.py").write_text("raise SystemExit('imported')\n")
    monkeypatch.syspath_prepend(str(elsewhere))
    with pytest.raises(MindError, match="neither in the working directory"):
        agent_class("far_agents:X")
    here = tmp_path / "here"
    here.mkdir()
    (here / "near_agents.py").write_text(
        "from smca.reactive import ReactiveAgent\n"
        "class Near(ReactiveAgent):\n"
        "    def propose(self, percept, state):\n"
        "        return None\n"
    )
    monkeypatch.chdir(here)
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p not in ("", str(here))])
    assert agent_class("near_agents:Near").__name__ == "Near"
    sys.modules.pop("near_agents", None)


def test_the_smca_command_finds_an_agent_module_in_the_working_directory(tmp_path):
    import subprocess
    from pathlib import Path

    (tmp_path / "near_agents.py").write_text(
        "from smca.reactive import ReactiveAgent\n"
        "class Near(ReactiveAgent):\n"
        "    def propose(self, percept, state):\n"
        "        return None\n"
    )
    (tmp_path / "mind.toml").write_text(
        'base = "reactive"\n[layers.reactive]\nprepend = ["near_agents:Near"]\n'
    )
    script = Path(sys.executable).with_name("smca")
    if not script.exists():
        pytest.skip("the smca console script is not installed (pip install -e .)")
    done = subprocess.run(
        [str(script), "run", "classic", "--mind-config", "mind.toml", "--cycles", "3"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert "life expectancy" in done.stdout


@pytest.fixture(scope="module")
def saved_learning_mind(tmp_path_factory):
    from hostile import checkpoint_members

    from smca.checkpoint import save_minds

    path = tmp_path_factory.mktemp("fuzz") / "mind.smca"
    save_minds([build_mind("learning", seed=0)], path)
    return path, checkpoint_members(path)


def test_random_damage_inside_a_checkpoint_is_one_checkpoint_error_or_a_load(
    saved_learning_mind, tmp_path
):
    from hostile import learner_arrays, stored, write_checkpoint, zip_bytes
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    from smca.checkpoint import load_minds

    path, members = saved_learning_mind
    member = "minds/0/learners/q_learner"
    arrays = learner_arrays(members[member])
    target = tmp_path / "damaged.smca"
    mind = build_mind("learning", seed=0)  # a load that succeeds just overwrites it

    @settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
    @given(
        part=st.sampled_from(["manifest.json", member, *arrays]),
        flips=st.lists(
            st.tuples(st.floats(0, 1, exclude_max=True), st.integers(0, 255)),
            min_size=1,
            max_size=8,
        ),
    )
    def check(part, flips):
        damaged = dict(members)
        inner = dict(arrays)
        data = bytearray(members[part] if part in members else arrays[part])
        for where, value in flips:
            data[int(where * len(data))] = value
        if part in members:
            damaged[part] = bytes(data)
        else:
            inner[part] = bytes(data)
            damaged[member] = zip_bytes([stored(k, v) for k, v in inner.items()])
        write_checkpoint(target, damaged)
        try:
            load_minds([mind], target)
        except CheckpointError as error:
            assert "\n" not in str(error)

    check()
