"""Every example runs: the scripts as a user would run them, the configs through their
loaders (world configs by ``WorldConfig.from_file``, mind configs by ``load_mind``)."""

from __future__ import annotations

import functools
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

from fungus_world import FungusWorld, WorldConfig
from fungus_world.hosting import run_minds
from fungus_world.loading import read_table
from smca.batch import kernel_for
from smca.core import MindState, Move, validate_dominance_graph
from smca.mindconfig import load_mind
from smca.minds import build_mind
from smca.testing import batch_from_percepts, check_agent, check_batch_twin, percept_from_rows

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
SCRIPTS = sorted(EXAMPLES.glob("*.py"))
TRAINING = {"sb3_classic.py"}
"""Scripts that train for a while: run with a small budget in their own test."""
WINDOW_EMPTY = [".....", ".....", "..@..", ".....", "....."]
CONFIGS = sorted(EXAMPLES.glob("*.toml"))


def is_mind_config(path: Path) -> bool:
    data = read_table(path)
    return "layers" in data or "base" in data


def test_the_examples_are_there():
    assert {EXAMPLES / "custom_agent.py", EXAMPLES / "batch_twin.py"} <= set(SCRIPTS)
    assert {EXAMPLES / "gold_digger.toml", EXAMPLES / "classic_world.toml"} <= set(CONFIGS)
    assert is_mind_config(EXAMPLES / "gold_digger.toml")
    assert not is_mind_config(EXAMPLES / "classic_world.toml")


# -- scripts -------------------------------------------------------------------------------


@functools.cache
def run_script(path: Path) -> subprocess.CompletedProcess[str]:
    """Run an example as ``python examples/<name>.py`` from the repository root (once)."""
    paths = [str(ROOT), os.environ.get("PYTHONPATH", "")]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in paths if p)}
    return subprocess.run(
        [sys.executable, str(path)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=1800,
    )


@pytest.mark.parametrize(
    "script", [s for s in SCRIPTS if s.name not in TRAINING], ids=lambda p: p.name
)
def test_every_example_script_runs(script):
    done = run_script(script)
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.strip(), f"{script.name} printed nothing"


def test_custom_agent_prints_a_summary_and_trace_lines():
    done = run_script(EXAMPLES / "custom_agent.py")
    assert done.returncode == 0, done.stderr[-3000:]
    out = done.stdout
    assert "mind 'gold_rush', levels reflexive, reactive, deliberative" in out
    for key in ("cycles", "score_mean", "efficiency"):
        assert key in out
    lines = [line for line in out.splitlines() if line.strip().startswith("cycle ")]
    assert 1 <= len(lines) <= 3
    assert all("deliberative:gold_rush -> select" in line for line in lines)
    traces = out.split("  cycle ")[1:]
    assert len(traces) == len(lines)
    assert all("\n  | reflexive:collision_guard -> move" in trace for trace in traces)


def load_example(name: str):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_custom_agents_behave_as_their_docstrings_say():
    example = load_example("custom_agent")
    seeker, rush = example.WellFedGoldSeeker(), example.GoldRush()
    gold = [".....", ".g...", "..@..", ".....", "....."]
    check_agent(seeker, [percept_from_rows(gold, energy=e) for e in (20.0, 80.0)])
    mind = example.gold_rush_mind(seed=0)
    validate_dominance_graph(mind.graph)
    assert mind.agent("seek_golden_ore") is not None
    assert isinstance(mind.agent("seek_golden_ore"), example.WellFedGoldSeeker)
    assert "seek_golden_ore" in set(mind.graph.successors("gold_rush"))
    assert rush.name == "gold_rush" and rush.kinds() == ("golden_ore",)
    # well fed with gold in view: the gold rush dominates and its seeker steers
    mind.decide(percept_from_rows(gold, energy=50.0))
    first, second = mind.last_trace.entries[:2]
    assert (first.agent, first.choice) == ("gold_rush", "select seek_golden_ore")
    assert first.reason.startswith("gold rush (energy 50)")
    assert second.agent == "seek_golden_ore" and second.choice == "move NW"
    # hungry: it leaves the choice to the standard thresholds (eat)
    mind = example.gold_rush_mind(seed=0)
    hungry = [".....", ".g...", "..@..", "...F.", "....."]
    mind.decide(percept_from_rows(hungry, energy=20.0))
    assert mind.last_trace.entries[0].agent == "bdi_eat"
    # the seeker's own drive is on only while well fed
    state = mind.state
    assert not seeker.wants(percept_from_rows(gold, energy=40.0), state)
    assert seeker.wants(percept_from_rows(gold, energy=41.0), state)
    mind.adjust("seek_golden_ore.min_energy", 10.0)
    assert mind.agent("seek_golden_ore").min_energy == 10.0


def test_batch_twin_prints_that_both_ways_agree():
    done = run_script(EXAMPLES / "batch_twin.py")
    assert done.returncode == 0, done.stderr[-3000:]
    assert "minds decided in batch: 100 of 100" in done.stdout
    assert "same metrics both ways: True" in done.stdout


def test_the_rows_first_example_needs_no_twin_and_agrees():
    done = run_script(EXAMPLES / "rows_agent.py")
    assert done.returncode == 0, done.stderr[-3000:]
    assert "decided alike both ways, no twin written" in done.stdout
    example = load_example("rows_agent")
    assert kernel_for(example.Disperse()) is not None


def test_disperse_steps_away_from_a_crowd_and_its_twin_agrees():
    example = load_example("batch_twin")
    agent = example.Disperse(crowd=3)
    assert kernel_for(agent) is not None
    crowd = [".....", "..RR.", "..@R.", ".....", "....."]  # others N, NE and E of the robot
    state = MindState(0)
    state.begin_cycle(0)
    proposal = agent.propose(percept_from_rows(crowd), state)
    assert proposal.action.move is Move.SW
    assert example.Disperse(crowd=4).propose(percept_from_rows(crowd), state) is None
    balanced = [".....", "..R..", "..@..", "..R..", "....."]  # N and S cancel out
    assert example.Disperse(crowd=2).propose(percept_from_rows(balanced), state) is None

    def make(robot):
        mind = example.dispersing_mind(seed=robot)
        mind.agent("disperse").crowd = 1 + robot % 3  # thresholds differ from robot to robot
        return mind

    drawings = [crowd, balanced, [".R...", "R....", "..@..", ".....", "...RR"], WINDOW_EMPTY]
    batches = [
        batch_from_percepts(
            [
                percept_from_rows(drawings[(r + c) % 4], cycle=c, heading=Move(1 + r % 8))
                for r in range(9)
            ]
        )
        for c in range(4)
    ]
    check_batch_twin(make, batches)


# -- configs -------------------------------------------------------------------------------


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_every_example_config_loads_and_runs(path, monkeypatch):
    monkeypatch.chdir(EXAMPLES)  # as `cd examples && smca run ...`: module:name finds its module
    if is_mind_config(path):
        mind = load_mind(path, seed=0, record_trace=True)
        world = FungusWorld(WorldConfig(), seed=0)
        world.reset()
        metrics = run_minds(world, [mind], cycles=20, batch=False)
        assert len(mind.trace) == metrics.summary()["cycles"] > 0
        assert all(t.entries for t in mind.trace)
    else:
        config = WorldConfig.from_file(path)
        world = FungusWorld(config, seed=0)
        world.reset()
        minds = [build_mind("reactive", seed=i) for i in range(config.robots)]
        metrics = run_minds(world, minds, cycles=20)
        assert metrics.summary()["cycles"] == 20
        assert metrics.summary()["robots"] == config.robots


def test_gold_digger_puts_golden_ore_first():
    mind = load_mind(EXAMPLES / "gold_digger.toml", seed=0, record_trace=True)
    assert mind.name == "gold_digger"
    assert mind.levels == ["reflexive", "reactive"]
    reactive = [a.name for a in mind.layer("reactive")]
    assert reactive[0] == "seek_gold_first"
    assert "seek_golden_ore" not in reactive
    assert mind.decision_costs["reactive"] == 0.05
    # golden ore and ore in view, ore nearer: the gold digger still goes for the gold
    mind.decide(percept_from_rows([".....", ".....", "..@o.", ".....", "g...."], energy=90.0))
    first = mind.last_trace.entries[0]
    assert (first.agent, first.choice) == ("seek_gold_first", "move SW")
    standard = build_mind("reactive", seed=0, record_trace=True)
    standard.decide(percept_from_rows([".....", ".....", "..@o.", ".....", "g...."], energy=90.0))
    assert standard.last_trace.entries[0].agent == "seek_golden_ore"


def test_classic_world_config_changes_what_it_says():
    config = WorldConfig.from_file(EXAMPLES / "classic_world.toml")
    assert (config.size, config.robots, config.max_cycles) == (24, 3, 400)
    assert config.energy_start == 60.0 and config.block_fraction == 0.08
    assert config.kinds["golden_ore"].score == 8.0 and config.kinds["golden_ore"].count == 6
    assert config.kinds["standard_fungus"].count == 20
    # kinds it does not name keep the defaults, fields it does not name too
    assert config.kinds["ore"] == WorldConfig().kinds["ore"]
    assert (
        config.kinds["standard_fungus"].energy_delta
        == WorldConfig().kinds["standard_fungus"].energy_delta
    )
    world = FungusWorld(config, seed=0)
    world.reset()
    assert world.shape == (24, 24) and world.n_robots == 3
    assert (world.grid == world.legend["golden_ore"]).sum() == 6
