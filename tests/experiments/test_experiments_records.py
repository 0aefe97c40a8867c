"""The results file survives a crash: a cut-off last line is dropped, other damage is named."""

import json
from pathlib import Path

import numpy as np
import pytest
from smca_experiments.records import CorruptRecordsError, RecordLog, load_records


def record(key: str, value: float = 1.0) -> dict:
    return {
        "key": key,
        "experiment": "e",
        "config": {},
        "seed": 0,
        "result": {"v": value},
        "wall_seconds": 0.1,
    }


def write_lines(path: Path, *lines: str) -> None:
    path.write_text("".join(lines), encoding="utf-8")


def test_a_missing_file_is_an_empty_sweep(tmp_path: Path) -> None:
    assert load_records(tmp_path / "none.jsonl") == {}


def test_appended_records_read_back_as_returned(tmp_path: Path) -> None:
    path = tmp_path / "deep" / "runs.jsonl"
    with RecordLog(path) as log:
        stored = log.append({**record("a"), "result": {"x": np.float32(0.5), "y": np.arange(3)}})
    assert stored["result"] == {"x": 0.5, "y": [0, 1, 2]}
    assert load_records(path) == {"a": stored}


def test_cut_off_last_line_is_ignored_then_removed_before_appending(tmp_path: Path) -> None:
    path = tmp_path / "runs.jsonl"
    whole = json.dumps(record("a")) + "\n"
    write_lines(path, whole, json.dumps(record("b"))[:25])
    assert list(load_records(path)) == ["a"]
    with RecordLog(path) as log:
        log.append(record("c"))
    lines = path.read_text(encoding="utf-8").splitlines()
    assert [json.loads(line)["key"] for line in lines] == ["a", "c"]
    assert list(tmp_path.iterdir()) == [path]


def test_complete_last_line_without_newline_is_kept(tmp_path: Path) -> None:
    path = tmp_path / "runs.jsonl"
    write_lines(path, json.dumps(record("a")) + "\n", json.dumps(record("b")))
    with RecordLog(path) as log:
        assert set(log.records) == {"a", "b"}
        log.append(record("c"))
    assert list(load_records(path)) == ["a", "b", "c"]


def test_a_valid_json_line_that_is_not_a_record_counts_as_damage(tmp_path: Path) -> None:
    path = tmp_path / "runs.jsonl"
    write_lines(path, json.dumps(record("a")) + "\n", '{"key": "b"}\n')
    assert list(load_records(path)) == ["a"]


def test_damage_before_the_last_line_names_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "runs.jsonl"
    write_lines(
        path,
        json.dumps(record("a")) + "\n",
        "\n",
        '{"key": "b", "oops\n',
        json.dumps(record("c")) + "\n",
    )
    with pytest.raises(CorruptRecordsError, match=r"runs\.jsonl, line 3: not valid JSON"):
        load_records(path)
    with pytest.raises(CorruptRecordsError):
        RecordLog(path)
    assert path.read_text(encoding="utf-8").count("\n") == 4


def test_a_repeated_key_keeps_the_first_record(tmp_path: Path) -> None:
    path = tmp_path / "runs.jsonl"
    write_lines(path, json.dumps(record("a", 1.0)) + "\n", json.dumps(record("a", 2.0)) + "\n")
    assert load_records(path)["a"]["result"] == {"v": 1.0}
