"""The command line does what it says: conflicting or inert flags are refused, defaults
are shown and honoured, output survives pipes, and listings, graphs, summaries and traces
read as the README shows them."""

from __future__ import annotations

import re
import subprocess

import pytest
from conftest import smca_command
from smca_experiments.paper_config import SCENARIO_ARMS

from smca.cli import build_parser
from smca.cli.paper import paper_settings
from smca.reactive import reactive_agents


def refused(done) -> str:
    assert done.returncode == 2, done.stdout
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    return lines[0]


@pytest.mark.parametrize("command", [["run", "classic"], ["graph"]])
def test_mind_and_mind_config_together_are_refused(smca, tmp_path, command):
    (tmp_path / "mind.toml").write_text('base = "reactive"\n')
    line = refused(smca(*command, "--mind", "deliberative", "--mind-config", "mind.toml"))
    assert "--mind and --mind-config" in line


def test_a_learner_for_a_mind_without_one_is_refused(smca):
    line = refused(smca("run", "field", "--mind", "reactive", "--learner", "madqrl"))
    assert "--learner" in line and "reactive mind has no learner" in line


def test_a_field_run_without_a_learner_does_not_report_one(smca):
    done = smca("run", "field", "--mind", "reactive", "--iterations", "1", "--slots", "2")
    assert done.returncode == 0, done.stderr
    assert "reactive mind, no learner" in done.stdout and "madqrl" not in done.stdout


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        ([], (6, 30, [25, 50, 75, 100])),
        (["--scenario", "link"], (7, 100, [25, 50, 75, 100])),
        (["--quick"], (2, 6, [2, 5, 7, 10])),
        (["--quick", "--seeds", "5"], (5, 6, [2, 5, 7, 10])),
        (["--quick", "--slots", "30", "--iterations", "3"], (2, 30, [3])),
        (["--seeds", "4"], (4, 30, [25, 50, 75, 100])),
    ],
)
def test_paper_seeds_slots_and_iterations_given_are_honoured(args, expected):
    assert paper_settings(build_parser().parse_args(["experiment", "paper", *args])) == expected


def test_paper_help_shows_each_scenarios_defaults(smca):
    """The help's seeds and slots are the ones a run without flags gets."""
    done = smca("experiment", "paper", "--help")
    assert done.returncode == 0, done.stderr
    text = " ".join(done.stdout.split())

    def settings(*args: str) -> tuple[int, int, list[int]]:
        return paper_settings(build_parser().parse_args(["experiment", "paper", *args]))

    seeds = re.search(
        r"seeds per arm \(default: (\d+) in the link, (\d+) in the field; "
        r"--quick (\d+)\)",
        text,
    )
    slots = re.search(
        r"slots per iteration \(default: the scenario's, (\d+) in the field, "
        r"(\d+) in the link",
        text,
    )
    assert seeds and slots, text
    link, field = settings("--scenario", "link"), settings("--scenario", "field")
    assert [int(g) for g in seeds.groups()] == [link[0], field[0], settings("--quick")[0]]
    assert [int(g) for g in slots.groups()] == [field[1], link[1]]
    arms = re.search(r"every arm of the scenario: ([a-z, -]+)\)", text)
    assert arms, text
    for scenario in ("link", "field"):
        assert set(arms.group(1).split(", ")) == set(SCENARIO_ARMS[scenario])


def test_help_shows_the_defaults(smca):
    done = smca("run", "classic", "--help")
    assert done.returncode == 0
    text = " ".join(done.stdout.split())
    for shown in ("(default: reactive)", "(default: 0.05)", "(default: 0)", "max_cycles, 500"):
        assert shown in text
    assert "(default: None)" not in text and "(default: False)" not in text


def test_live_without_a_terminal_draws_the_first_last_and_every_nth_cycle(smca):
    done = smca("run", "classic", "--cycles", "12", "--live", "--every", "5")
    assert done.returncode == 0, done.stderr
    drawn = [line for line in done.stdout.splitlines() if line.startswith("cycle ")]
    assert drawn == ["cycle 0", "cycle 5", "cycle 10", "cycle 12"]


@pytest.mark.parametrize("args", [["graph"], ["list"], ["run", "classic", "--cycles", "5"]])
def test_a_reader_that_goes_away_ends_the_command_quietly(tmp_path, args):
    process = subprocess.Popen(
        [*smca_command(), *args],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    process.stdout.close()  # the reader is gone before the command writes a byte
    stderr = process.stderr.read()
    assert process.wait(timeout=1800) == 141
    assert stderr == ""


def test_list_piped_keeps_whole_names_plain_text_and_parameters(smca):
    done = smca("list")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    (seeker,) = [line for line in lines if " seek_standard_fungus " in line]
    assert "SeekStandardFungus" in seeker and "hungry_below" in seeker
    assert "…" not in done.stdout and "``" not in done.stdout and ":class:" not in done.stdout
    after = lines[lines.index(seeker) + 1]
    assert after.strip().startswith("tunable: ") and "hungry_below=60.0" in after
    assert "MonitorReport each cycle" in done.stdout


def test_graph_text_lists_agents_in_priority_order(smca):
    done = smca("graph", "--mind", "reactive")
    assert done.returncode == 0, done.stderr
    section = done.stdout.split("[reactive]")[1].split("[reflexive]")[0]
    listed = [line.split()[0] for line in section.strip().splitlines()]
    assert listed == [agent.name for agent in reactive_agents()]


def test_summary_has_one_name_per_metric_with_units_and_whole_counts(smca):
    done = smca("run", "classic", "--robots", "3", "--cycles", "20")
    assert done.returncode == 0, done.stderr
    rows = {
        cells[0]: cells[1:]
        for line in done.stdout.splitlines()
        if len(cells := [c.strip() for c in line.strip("│").split("│")]) == 3
    }
    assert "bad fungus eaten mean" not in rows and rows["eaten bad fungus mean"][1] == "items"
    assert rows["life expectancy mean"][1] == "cycles" and rows["wall time"][1] == "s"
    assert rows["robots"] == ["3", "robots"] and rows["cycles"] == ["20", "cycles"]
    link = smca("run", "link", "--learner", "qlearning", "--iterations", "1", "--slots", "4")
    assert link.returncode == 0, link.stderr
    (delivered,) = [line for line in link.stdout.splitlines() if "│ delivered bits " in line]
    value, unit = [c.strip() for c in delivered.strip("│").split("│")][1:]
    assert unit == "bit" and "," not in value  # one format: 85.2k, never 85,168
    assert value.isdigit() or (value[:-1].replace(".", "").isdigit() and value[-1] in "kMG")
