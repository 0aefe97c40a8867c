"""``smca run classic`` and ``smca list`` through the installed entry point."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def test_help_works_for_every_command(smca):
    for args in (["--help"], ["run", "--help"], ["run", "classic", "--help"], ["list", "--help"]):
        done = smca(*args)
        assert done.returncode == 0, done.stderr
        assert "usage:" in done.stdout


@pytest.mark.parametrize("mind", ["reflexive", "reactive"])
def test_run_prints_a_summary_table(smca, mind):
    done = smca("run", "classic", "--mind", mind, "--cycles", "60", "--seed", "3")
    assert done.returncode == 0, done.stderr
    for metric in ("life expectancy mean", "efficiency", "score total", "cycles diseased mean"):
        assert metric in done.stdout
    assert f"{mind} mind, seed 3" in done.stdout


def test_same_seed_same_numbers(smca, tmp_path):
    first = smca("run", "classic", "--cycles", "80", "--seed", "5", "--json", "a.json")
    second = smca("run", "classic", "--cycles", "80", "--seed", "5", "--json", "b.json")
    assert first.returncode == second.returncode == 0
    a = json.loads((tmp_path / "a.json").read_text())["summary"]
    b = json.loads((tmp_path / "b.json").read_text())["summary"]
    a.pop("wall_seconds"), b.pop("wall_seconds")
    assert a == b


def test_several_robots(smca, tmp_path):
    done = smca("run", "classic", "--robots", "5", "--cycles", "30", "--json", "out.json")
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "out.json").read_text())["summary"]["robots"] == 5


def test_trace_shows_the_dominating_agents(smca):
    done = smca("run", "classic", "--mind", "reactive", "--cycles", "15", "--trace")
    assert done.returncode == 0, done.stderr
    cycles = done.stdout.split("\ncycle ")[1:]
    assert len(cycles) >= 10
    for cycle in cycles:
        first, *rest = cycle.splitlines()
        steps = [line for line in rest if line.startswith("  | ")]
        assert " <= " in first and steps == rest[: len(steps)]
        assert steps[-1].startswith("  | reflexive:collision_guard -> move ")
    assert any("reactive:seek_" in cycle for cycle in cycles)


def test_live_without_a_terminal_prints_plain_snapshots(smca):
    done = smca("run", "classic", "--cycles", "40", "--live", "--every", "10")
    assert done.returncode == 0, done.stderr
    assert done.stdout.count("cycle ") >= 3
    assert "\x1b[" not in done.stdout.split("cycle 10", 1)[1].split("metric", 1)[0]


def test_config_file_is_used(smca, tmp_path):
    (tmp_path / "world.toml").write_text("size = 12\nrobots = 2\n[kinds.ore]\ncount = 3\n")
    done = smca("run", "classic", "--config", "world.toml", "--cycles", "20", "--json", "o.json")
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "o.json").read_text())["summary"]
    assert summary["robots"] == 2
    assert summary["available_value"] == 3 + 4 * 5 + 4 * 3


def test_mind_config_file_is_used(smca):
    example = REPO / "examples" / "gold_digger.toml"
    done = smca("run", "classic", "--mind-config", str(example), "--cycles", "20", "--trace")
    assert done.returncode == 0, done.stderr
    assert "gold_digger" in done.stdout


def test_list_names_worlds_minds_layers_and_agents(smca):
    done = smca("list")
    assert done.returncode == 0, done.stderr
    for word in ("classic", "reflexive", "reactive", "collision_guard", "seek_ore", "wander"):
        assert word in done.stdout


BAD_INPUTS = [
    (["run", "classic", "--cycles", "-5"], "--cycles"),
    (["run", "classic", "--cycles", "many"], "--cycles"),
    (["run", "classic", "--mind", "genius"], "--mind"),
    (["run", "classic", "--robots", "0"], "--robots"),
    (["run", "classic", "--config", "missing.toml"], "missing.toml"),
    (["run", "nowhere"], "nowhere"),
    ([], "COMMAND"),
]


@pytest.mark.parametrize(("args", "named"), BAD_INPUTS)
def test_bad_flags_give_one_line_and_exit_2(smca, args, named):
    done = smca(*args)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert named in lines[0]
    assert "Traceback" not in done.stderr


BAD_CONFIGS = [
    ("size = 0\n", "size"),
    ("sise = 20\n", "sise"),
    ("size = [1, 2\n", "TOML"),
    ("robots = 100000\n", "robots"),
    ("[kinds.ore]\ncount = -1\n", "count"),
]


@pytest.mark.parametrize(("text", "named"), BAD_CONFIGS)
def test_bad_config_gives_one_line_and_exit_2(smca, tmp_path, text, named):
    (tmp_path / "world.toml").write_text(text)
    done = smca("run", "classic", "--config", "world.toml", "--cycles", "5")
    assert done.returncode == 2, done.stdout
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert named in lines[0] and "world.toml" in lines[0]
    assert "Traceback" not in done.stderr


@pytest.mark.parametrize(
    ("text", "named"),
    [
        ('base = "reactive"\n[layers.reactive]\nappend = [{ type = "SeekGold" }]\n', "SeekGold"),
        (
            'base = "reactive"\n[layers.reactive]\n'
            'append = [{ type = "SeekKind", kindz = ["ore"] }]\n',
            "kindz",
        ),
        ('base = "reactive"\n[layers.reactive]\nremove = ["seek_nothing"]\n', "seek_nothing"),
        ('base = "omniscient"\n', "omniscient"),
        ("[layers.telepathic]\nagents = []\n", "telepathic"),
    ],
)
def test_bad_mind_config_names_the_culprit(smca, tmp_path, text, named):
    (tmp_path / "mind.toml").write_text(text)
    done = smca("run", "classic", "--mind-config", "mind.toml", "--cycles", "5")
    assert done.returncode == 2, done.stdout
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and named in lines[0], done.stderr


def test_save_then_load_a_learning_mind(smca, tmp_path):
    saved = smca("run", "classic", "--mind", "learning", "--cycles", "80", "--save", "m.smca")
    assert saved.returncode == 0, saved.stderr
    assert (tmp_path / "m.smca").stat().st_size > 0
    loaded = smca("run", "classic", "--mind", "learning", "--cycles", "20", "--load", "m.smca")
    assert loaded.returncode == 0, loaded.stderr


@pytest.mark.parametrize("content", [b"", b"not a checkpoint at all", b"PK\x03\x04broken"])
def test_bad_checkpoint_gives_one_line_and_exit_2(smca, tmp_path, content):
    (tmp_path / "bad.smca").write_bytes(content)
    done = smca("run", "classic", "--mind", "learning", "--cycles", "5", "--load", "bad.smca")
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and "bad.smca" in done.stderr
