"""Where the benchmarks write their figures."""

import argparse
import json

import pytest


def test_benchmark_figures_go_only_where_they_can_be_written_whole(tmp_path, capsys):
    from benchmarks.output import earlier_figures, json_target, write_json

    parser = argparse.ArgumentParser()
    kept = tmp_path / "kept.json"
    kept.write_text('{"earlier": 1}\n')
    link = tmp_path / "link.json"
    link.symlink_to(kept)
    with pytest.raises(SystemExit) as refused:
        json_target(parser, link)
    assert refused.value.code == 2
    message = capsys.readouterr().err.strip().splitlines()[-1]
    assert message.count(str(link)) == 1 and "symbolic link" in message
    target = json_target(parser, tmp_path / "new" / "figures.json")
    assert target is not None and target.parent.is_dir() and not target.exists()
    write_json(target, {"ratio": 3.0})
    assert json.loads(target.read_text()) == {"ratio": 3.0}
    assert earlier_figures(parser, target) == {"ratio": 3.0}
    assert earlier_figures(parser, tmp_path / "absent.json") == {}
    (tmp_path / "list.json").write_text("[1, 2]\n")
    with pytest.raises(SystemExit):
        earlier_figures(parser, tmp_path / "list.json")
    assert kept.read_text() == '{"earlier": 1}\n'
