"""Bad input of every kind gets one clear error of the project's own type, nothing else."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fungus_world.classic import FungusWorld, WorldConfig
from fungus_world.errors import ConfigError
from fungus_world.hosting import run_minds
from smca.core import AgentError, Layer, Mind, MindError, Proposal
from smca.mindconfig import MindSpec, load_mind, mind_spec_from_mapping
from smca.minds import build_mind, standard_layer
from smca.reactive import ReactiveAgent

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**6), max_value=10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=10), inner, max_size=4)
    ),
    max_leaves=12,
)
world_keys = st.sampled_from(
    [
        "size",
        "robots",
        "block_fraction",
        "radius",
        "max_cycles",
        "energy_start",
        "kinds",
        "energy_cap",
        "min_radius",
        "max_radius",
        "sise",
        "height",
    ]
)
world_documents = st.dictionaries(world_keys | st.text(max_size=8), values, max_size=6)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(world_documents)
def test_random_world_documents_give_config_error_or_a_world(document):
    try:
        config = WorldConfig.from_mapping(document, source="doc")
    except ConfigError as error:
        assert "\n" not in str(error)
        assert str(error).startswith("doc")
        return
    FungusWorld(config, seed=0).step([None] * config.robots)


mind_documents = st.dictionaries(
    st.sampled_from(["name", "base", "layers", "decision_costs", "extra"]),
    st.one_of(
        values,
        st.dictionaries(
            st.sampled_from(["reactive", "reflexive", "learning", "psychic"]),
            st.dictionaries(
                st.sampled_from(["agents", "prepend", "append", "remove", "other"]),
                st.lists(
                    st.one_of(
                        st.sampled_from(["SeekOre", "Wander", "SeekKind", "Nope"]),
                        st.fixed_dictionaries(
                            {"type": st.sampled_from(["SeekKind", "SeekOre", "AvoidHarm"])},
                            optional={"kinds": values, "avoid": values, "colour": values},
                        ),
                    ),
                    max_size=3,
                ),
                max_size=3,
            ),
            max_size=2,
        ),
    ),
    max_size=4,
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mind_documents)
def test_random_mind_documents_give_mind_error_or_a_mind(document):
    try:
        spec = mind_spec_from_mapping(document, source="doc")
        mind = spec.build(seed=0)
    except MindError as error:
        assert str(error) and "\n" not in str(error)
        return
    assert isinstance(spec, MindSpec) and isinstance(mind, Mind)


@pytest.mark.parametrize("text", ["", "size = ", "[[[", "size = 20\nsize = 21\n", "\x00\x01"])
def test_broken_world_files_raise_config_error(tmp_path, text):
    path = tmp_path / "world.toml"
    path.write_text(text)
    if text == "":
        assert WorldConfig.from_file(path) == WorldConfig()
        return
    with pytest.raises(ConfigError, match="world.toml"):
        WorldConfig.from_file(path)


def test_broken_json_mind_file_raises_mind_error(tmp_path):
    path = tmp_path / "mind.json"
    path.write_text(json.dumps({"base": "reactive", "layers": {"reactive": {"agents": 3}}}))
    with pytest.raises(MindError, match="mind.json"):
        load_mind(path)


class Faulty(ReactiveAgent):
    """Misbehaves at a given cycle: raises, or returns something that is not a Proposal."""

    def __init__(self, at: int, how: str) -> None:
        super().__init__("faulty")
        self.at, self.how = at, how

    def propose(self, percept, state):
        if percept.cycle < self.at:
            return None
        if self.how == "raise":
            raise ZeroDivisionError("division by zero")
        if self.how == "type":
            return "north, please"
        return Proposal.select("seek_nothing", "a name that is not there")


@pytest.mark.parametrize(
    ("how", "message"),
    [("raise", "raised ZeroDivisionError"), ("type", "returned str"), ("name", "seek_nothing")],
)
def test_a_misbehaving_agent_names_itself_and_the_cycle_and_keeps_the_results(how, message):
    mind = Mind([standard_layer("reflexive"), Layer("reactive", [Faulty(12, how)])], seed=0)
    world = FungusWorld(WorldConfig(), seed=1)
    with pytest.raises(AgentError) as caught:
        run_minds(world, [mind], 100)
    error = caught.value
    assert error.agent == "faulty" and error.cycle == 12
    assert "'faulty' at cycle 12" in str(error) and message in str(error)
    partial = error.partial_metrics
    assert partial.cycles == 12
    assert partial.robots[0].life_expectancy == 12


def test_a_misbehaving_agent_in_a_run_from_the_cli_keeps_the_table(tmp_path):
    import subprocess
    import sys

    script = tmp_path / "bad_agent.py"
    script.write_text(
        "from smca.reactive import ReactiveAgent\n"
        "class Broken(ReactiveAgent):\n"
        "    def propose(self, percept, state):\n"
        "        if percept.cycle == 7:\n"
        "            raise RuntimeError('sensor fault')\n"
    )
    (tmp_path / "mind.toml").write_text(
        'base = "reactive"\n[layers.reactive]\nprepend = ["bad_agent:Broken"]\n'
    )
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "smca",
            "run",
            "classic",
            "--mind-config",
            "mind.toml",
            "--cycles",
            "50",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env={"PYTHONPATH": str(tmp_path), **__import__("os").environ},
    )
    assert done.returncode == 2
    assert "stopped early" in done.stdout and "life expectancy" in done.stdout
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "'broken' at cycle 7" in lines[0] and "sensor fault" in lines[0]


def test_non_finite_numbers_in_configs_are_refused():
    with pytest.raises(ConfigError):
        WorldConfig.from_mapping({"block_fraction": math.nan})
    assert build_mind("reactive").name == "reactive"
