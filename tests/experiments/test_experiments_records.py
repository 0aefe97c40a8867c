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


def test_cut_off_last_line_is_passed_over_then_set_aside_before_appending(
    tmp_path: Path, capsys
) -> None:
    path = tmp_path / "runs.jsonl"
    whole = json.dumps(record("a")) + "\n"
    cut = json.dumps(record("b"))[:25]
    write_lines(path, whole, cut)
    assert list(load_records(path)) == ["a"]
    with RecordLog(path) as log:
        log.append(record("c"))
    lines = path.read_text(encoding="utf-8").splitlines()
    assert [json.loads(line)["key"] for line in lines] == ["a", "c"]
    side = tmp_path / "runs.jsonl.damaged"
    assert sorted(tmp_path.iterdir()) == [path, side]
    assert side.read_text(encoding="utf-8") == cut + "\n"
    assert "moved to" in capsys.readouterr().err


def test_complete_last_line_without_newline_is_kept(tmp_path: Path) -> None:
    path = tmp_path / "runs.jsonl"
    write_lines(path, json.dumps(record("a")) + "\n", json.dumps(record("b")))
    with RecordLog(path) as log:
        assert set(log.records) == {"a", "b"}
        log.append(record("c"))
    assert list(load_records(path)) == ["a", "b", "c"]


@pytest.mark.parametrize(
    "line",
    [
        '{"key": "b"}',
        json.dumps(record("b")).replace('"result": {"v": 1.0}', '"result": "abc"'),
        json.dumps(record("b")).replace('"result": {"v": 1.0}', '"result": {"v": NaN}'),
        json.dumps(record("b")).replace('"seed": 0', '"seed": "zero"'),
        "{oops",
    ],
)
def test_a_whole_damaged_line_stops_the_sweep_wherever_it_is(tmp_path: Path, line: str) -> None:
    path = tmp_path / "runs.jsonl"
    good = json.dumps(record("a")) + "\n"
    for lines, number in (((good, line + "\n"), 2), ((line + "\n", good), 1)):
        write_lines(path, *lines)
        before = path.read_bytes()
        for read in (load_records, RecordLog):
            with pytest.raises(CorruptRecordsError, match=rf"runs\.jsonl, line {number}: "):
                read(path)
        assert path.read_bytes() == before and list(tmp_path.iterdir()) == [path]


def test_a_stored_result_the_experiment_cannot_read_is_named_by_line(tmp_path: Path) -> None:
    from smca_experiments.records import check_number_fields

    path = tmp_path / "runs.jsonl"
    write_lines(path, json.dumps(record("a")) + "\n", json.dumps(record("b")) + "\n")
    with RecordLog(path) as log:
        log.check(["a", "b"], check_number_fields(("v",)))
        with pytest.raises(CorruptRecordsError, match="line 1: result lacks w"):
            log.check(["a", "b"], check_number_fields(("w",)))


def test_records_are_strict_json_and_never_written_through_a_link(tmp_path: Path) -> None:
    from smca.files import OutputError

    path = tmp_path / "runs.jsonl"
    with RecordLog(path) as log, pytest.raises(ValueError, match="JSON compliant"):
        log.append(record("a", float("nan")))
    outside = tmp_path / "outside"
    outside.write_text("precious")
    link = tmp_path / "link.jsonl"
    link.symlink_to(outside)
    with pytest.raises(OutputError, match="symbolic link"):
        RecordLog(link)
    assert outside.read_text() == "precious"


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
