import json

from benchmarks import learner_slot


def test_the_learner_benchmark_runs_end_to_end(tmp_path, capsys):
    out = tmp_path / "bench.json"
    results = learner_slot.main(
        ["--rounds", "1", "--slots", "3", "--steps", "50", "--json", str(out)]
    )
    assert set(results) == {"madqrl", "madqrl_vs_autograd", "tabular"}
    for res in results.values():
        assert res["learner_per_s"] > 0 and res["plain_per_s"] > 0 and res["ratio"] > 0
    assert json.loads(out.read_text()) == results
    assert "MADQRL slots" in capsys.readouterr().out
