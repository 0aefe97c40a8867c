"""The benchmarks' baselines play by the classic world's rules, and every entry point
runs end to end and reports what it promises (the figures themselves are not asserted:
they are machine-dependent)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from fungus_world.classic import WorldConfig

mesa = pytest.importorskip("mesa", reason="Mesa is not installed")
pytest.importorskip("stable_baselines3", reason="Stable-Baselines3 is not installed")

from benchmarks import vs_mesa, vs_sb3  # noqa: E402
from benchmarks.mesa_classic import HEADINGS, FungusModel  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def test_mesa_robots_keep_the_world_invariants():
    model = FungusModel(WorldConfig.scaled(20, 12), seed=3)
    cap = model.config.energy_cap
    living = [model.living]
    for _ in range(60):
        model.step()
        cells = [robot.cell for robot in model.agents]
        assert len(set(cells)) == len(cells)  # never two robots in one cell
        for robot in model.agents:
            assert 0 < robot.energy <= cap
            assert robot in robot.cell.agents
            assert not model.blocks[robot.cell.kind]
        living.append(model.living)
    assert living == sorted(living, reverse=True)  # the dead do not come back
    assert living[-1] < living[0]  # 60 cycles at 2 energy each starve some robots


def test_a_hungry_mesa_robot_walks_to_fungus_and_eats_it():
    config = WorldConfig.scaled(12, 1, max_cycles=50)
    model = FungusModel(config, seed=0)
    model.grid.kind.data[:] = 0
    fungus = model.table.legend["standard_fungus"]
    model.grid.kind.data[5, 8] = fungus
    (robot,) = model.agents
    robot.cell = model.grid[(5, 5)]
    robot.energy = 20.0
    for distance in (2, 1):
        model.step()  # one step nearer on a shortest path (north-east first, like smca's)
        r, c = robot.cell.coordinate
        assert max(abs(r - 5), abs(c - 8)) == distance
    assert HEADINGS[robot.heading] in ((-1, 1), (0, 1), (1, 1))
    model.step()
    assert robot.cell.coordinate == (5, 8)
    assert model.grid.kind.data[5, 8] == 0  # eaten
    costs = config.base_cost + config.move_cost
    expected = min(20.0 - 3 * costs + model.table.energy_delta[fungus], config.energy_cap)
    assert robot.energy == pytest.approx(expected)
    assert robot.consumed["standard_fungus"] == 1


def test_the_mesa_model_is_determined_by_its_seed():
    def trajectory(seed: int) -> list:
        model = FungusModel(WorldConfig.scaled(20, 12), seed=seed)
        out = []
        for _ in range(15):
            model.step()
            out.append(sorted((r.cell.coordinate, r.energy) for r in model.agents))
        return out

    assert trajectory(5) == trajectory(5)
    assert trajectory(5) != trajectory(6)


def test_vs_mesa_reports_every_implementation_and_case(tmp_path):
    record = tmp_path / "out" / "vs_mesa.json"
    argv = ["--rounds", "1", "--warmup", "1", "--cycles", "2", "--figures", "steady"]
    out = vs_mesa.main([*argv, "--json", str(record)])
    for size, robots in vs_mesa.CASES:
        for implementation in (
            "smca_batch",
            "smca_batch_user_agent",
            "smca_batch_rows_agent",
            "smca_per_robot",
        ):
            key = f"{implementation}_{size}x{size}_{robots}"
            assert out[f"{key}_robot_cycles_per_s"] > 0
            assert out[f"{key}_vs_mesa"] > 0 and out[f"{key}_vs_batch_cpu"] > 0
        assert out[f"mesa_{size}x{size}_{robots}_robot_cycles_per_s"] > 0
    written = json.loads(record.read_text())
    assert written["figures"] == out
    assert written["settings"]["rounds"] == 1
    assert len(written["rounds"]) == len(vs_mesa.CASES) * len(vs_mesa.IMPLEMENTATIONS)
    assert all(len(r["robot_cycles_per_cpu_s"]) == 1 for r in written["rounds"])


@pytest.mark.parametrize("implementation", vs_mesa.IMPLEMENTATIONS)
def test_a_whole_run_lasts_until_every_robot_is_dead(implementation):
    if implementation == "mesa":
        robot_cycles, wall, cpu = vs_mesa.whole_mesa(20, 8, 1)
    else:
        robot_cycles, wall, cpu = vs_mesa.whole_smca(implementation, 20, 8, 1)
    assert robot_cycles > 8 * 10 and wall > 0 and cpu > 0  # 50 energy at 2 a cycle, or more


def test_the_user_agent_mind_is_decided_in_batch_and_asks_its_agent():
    from smca.batch import BatchMinds

    minds = [vs_mesa.user_agent_mind(seed) for seed in range(4)]
    plan = BatchMinds(minds)
    assert plan.batched.all() and plan.groups[0].plan.mixed
    rows_first = BatchMinds([vs_mesa.user_agent_mind(s, vs_mesa.RowsAbstain) for s in range(4)])
    assert rows_first.batched.all() and not rows_first.groups[0].plan.mixed


def test_vs_mesa_refuses_a_run_in_which_robots_would_starve():
    with pytest.raises(SystemExit) as exit_:
        vs_mesa.main(["--warmup", "40", "--cycles", "40"])
    assert exit_.value.code == 2


def test_vs_sb3_times_both_learners_and_writes_json(tmp_path, capsys):
    out = tmp_path / "sb3.json"
    result = vs_sb3.main(["--slots", "60", "--rounds", "1", "--json", str(out)])
    assert json.loads(out.read_text()) == result
    for key in ("madqrl_slots_per_s", "madqrl_modules_slots_per_s", "sb3_dqn_slots_per_s"):
        assert result[key] > 0
    assert result["madqrl_over_sb3"] == pytest.approx(
        result["madqrl_slots_per_s"] / result["sb3_dqn_slots_per_s"]
    )
    printed = capsys.readouterr().out
    assert "SB3 DQN" in printed and "MADQRLLearner (modules)" in printed


def test_the_entry_point_prints_a_table_and_writes_json(tmp_path):
    out = tmp_path / "all.json"
    done = subprocess.run(
        [sys.executable, "-m", "benchmarks", "--quick", "--only", "world_step", "--json", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    results = json.loads(out.read_text())
    assert list(results) == ["world_step"] and results["world_step"]
    assert "smca benchmarks" in done.stdout


def test_whole_run_parts_add_up_to_every_living_robot_cycle(tmp_path):
    from benchmarks import whole_run_parts

    record = tmp_path / "parts.json"
    argv = ["--size", "20", "--robots", "8", "--worlds", "2", "--json", str(record)]
    out = whole_run_parts.main(argv)
    parts = out["parts"]
    assert {"plan", "end and metrics"} <= set(parts)
    assert all(p["cpu_s"] >= 0 for p in parts.values())
    cycles = {name: p for name, p in parts.items() if name.startswith("cycles, ")}
    assert cycles and all(p["robot_cycles"] > 0 for p in cycles.values())
    whole = sum(
        vs_mesa.whole_smca("smca batch", 20, 8, seed)[0] for seed in range(2)
    )  # the same worlds, run by run_minds
    assert sum(p["robot_cycles"] for p in parts.values()) == whole
    assert json.loads(record.read_text())["parts"] == parts


def test_the_paired_user_agent_benchmark_times_both_minds_on_twin_worlds(tmp_path, monkeypatch):
    from benchmarks import user_agent

    batch, user = user_agent.paired_round(20, 8, 1, warmup=1, cycles=3, worlds=2)
    assert batch > 0 and user > 0
    monkeypatch.setattr(user_agent, "CASES", ((20, 8), (24, 12)))
    monkeypatch.setattr(user_agent, "worlds_per_round", lambda robots: 1)
    record = tmp_path / "pairs.json"
    argv = ["--rounds", "2", "--warmup", "1", "--cycles", "2"]
    out = user_agent.main([*argv, "--json", str(record)])
    assert json.loads(record.read_text()) == out
    assert [(c["grid"], c["robots"]) for c in out["cases"]] == [(20, 8), (24, 12)]
    assert all(len(c["ratios"]) == 2 and c["median_ratio"] > 0 for c in out["cases"])
    with pytest.raises(SystemExit):
        user_agent.main(["--warmup", "40", "--cycles", "40"])
