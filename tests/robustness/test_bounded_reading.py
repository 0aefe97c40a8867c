"""The bounded readers of smca.files and the limits they read from smca.limits."""

from __future__ import annotations

import io
import json
import zipfile

import numpy as np
import pytest
from hostile import Member, deflate_repeated, nested, npy_header, stored, zip_bytes
from smca_experiments.records import CorruptRecordsError, load_records

from fungus_world.classic import WorldConfig
from fungus_world.errors import ConfigError
from smca.files import (
    BoundedZip,
    InputFileError,
    NpzReader,
    nesting_depth,
    parse_json,
    parse_toml,
    read_bounded,
)
from smca.limits import Limits, LimitsError, MiB, parse_limits, use_limits


def test_limits_parse_sizes_and_refuse_unknown_names_and_bad_values():
    limits = parse_limits("max_world_bytes=8GiB, max_nesting=200 max_members=10k")
    assert limits.max_world_bytes == 8 * 2**30
    assert limits.max_nesting == 200 and limits.max_members == 10 * 1024
    assert limits.max_checkpoint_bytes == Limits().max_checkpoint_bytes
    for text, message in [
        ("max_nest=3", "unknown limit 'max_nest'"),
        ("max_nesting=-3", "max_nesting"),
        ("max_nesting", "expected name=value"),
        ("max_world_bytes=3 parsecs", "expected"),
        ("max_nesting=0", "greater than or equal to 1"),
    ]:
        with pytest.raises(LimitsError, match=message):
            parse_limits(text)


def test_a_file_is_sized_from_the_file_system_before_it_is_read(tmp_path):
    big = tmp_path / "big.toml"
    with big.open("wb") as handle:
        handle.truncate(3 * 2**30)  # sparse: nothing to read, everything to refuse
    with pytest.raises(InputFileError, match=r"big.toml: the config file \(3.0 GiB\) is over"):
        read_bounded(big, "max_config_bytes", "config file")
    with pytest.raises(InputFileError, match="is a folder"):
        read_bounded(tmp_path, "max_config_bytes", "config file")
    with pytest.raises(InputFileError, match="not a regular file"):
        read_bounded("/dev/zero", "max_config_bytes", "config file")
    with pytest.raises(ConfigError, match="over the"):
        WorldConfig.from_file(big)


@pytest.mark.parametrize("document", [nested(65), '{"a": ' * 65 + "1" + "}" * 65])
def test_json_nesting_is_bounded_before_parsing(document):
    with pytest.raises(InputFileError, match="nested more than 64"):
        parse_json(document, "doc")
    with pytest.raises(InputFileError, match="nested more than 64"):
        parse_json(nested(1_000_000), "doc")  # deeper than the parser could recurse
    with use_limits(max_nesting=100):
        assert nesting_depth(parse_json(document, "doc")) == 65


def test_brackets_inside_json_strings_do_not_count():
    document = '["a\\"[[[[\\\\", ' + nested(62) + "]"
    assert parse_json(document, "doc")[0] == 'a"[[[[\\'


def test_toml_nesting_counts_arrays_inline_tables_and_dotted_keys():
    assert parse_toml("x = 1.5\n[a.b]\nv = [1.5, 2.5] # [ unclosed\n's' = '['\n", "t")
    for text in (f"x = {nested(100)}", "x = " + "{a = " * 80 + "1" + "}" * 80, "a" + ".a" * 80):
        with pytest.raises(InputFileError, match="nested more than 64"):
            parse_toml(text + (" = 1" if text.startswith("a.") else ""), "t")
    with pytest.raises(InputFileError, match="nested more than 64"):
        parse_toml("[" + ".".join(["t"] * 80) + "]\n", "t")


def test_a_zip_member_is_counted_while_it_decompresses_whatever_it_declares(tmp_path):
    bomb = deflate_repeated(b" " * MiB, 64)  # 64 MiB in 64 KiB
    for declared in (64 * MiB, 10, 2**32 - 1):
        path = tmp_path / f"bomb{declared}.zip"
        path.write_bytes(zip_bytes([Member("m", bomb, zipfile.ZIP_DEFLATED, declared, 0)]))
        with use_limits(max_member_bytes=8 * MiB), BoundedZip(path) as archive:
            with pytest.raises(InputFileError, match="over the 8.0 MiB limit|Bad CRC"):
                archive.read("m")


def test_an_archive_with_too_many_members_is_refused_before_zipfile_reads_them(tmp_path):
    path = tmp_path / "many.zip"
    path.write_bytes(zip_bytes([stored(f"m{i}", b"x") for i in range(20)]))
    with use_limits(max_members=10), pytest.raises(InputFileError, match="20 members"):
        BoundedZip(path)
    path.write_bytes(zip_bytes([stored("a", b"x"), stored("a", b"y")]))
    with pytest.raises(InputFileError, match="share a name"):
        BoundedZip(path)


def npz(path, **arrays):
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    path.write_bytes(buffer.getvalue())


def test_npz_arrays_are_checked_from_their_headers_before_allocation(tmp_path):
    path = tmp_path / "a.npz"
    npz(path, q=np.arange(12, dtype=np.float32).reshape(3, 4), name=np.array("text"))
    with NpzReader(path) as arrays:
        assert arrays.array("q", np.float32, (3, 4)).sum() == 66
        assert arrays.text("name") == "text"
        with pytest.raises(InputFileError, match=r"shape \(3, 4\), expected \(4, 3\)"):
            arrays.array("q", shape=(4, 3))
        with pytest.raises(InputFileError, match="float32, expected float64"):
            arrays.array("q", np.float64)
        with pytest.raises(InputFileError, match="missing"):
            arrays.array("nothing")
    huge = npy_header("<f8", (2**20, 2**20)) + b"\0" * 64  # claims 8 TiB
    path.write_bytes(zip_bytes([stored("q.npy", huge)]))
    with NpzReader(path) as arrays, pytest.raises(InputFileError, match="max_array_bytes"):
        arrays.array("q")
    short = npy_header("<f4", (3, 4)) + b"\0" * 8
    path.write_bytes(zip_bytes([stored("q.npy", short)]))
    with NpzReader(path) as arrays, pytest.raises(InputFileError, match="cut off"):
        arrays.array("q")


def test_a_sweep_file_is_bounded_and_a_deep_line_is_named(tmp_path):
    path = tmp_path / "runs.jsonl"
    record = {"key": "a", "experiment": "e", "config": {}, "seed": 0, "result": {}}
    line = json.dumps({**record, "wall_seconds": 0.0})
    path.write_text(f"{line}\n{nested(10_000)}\n{line}\n")
    with pytest.raises(CorruptRecordsError, match=r"line 2: nested more than 64"):
        load_records(path)
    with path.open("wb") as handle:
        handle.truncate(2**31)
    with pytest.raises(InputFileError, match="max_records_bytes"):
        load_records(path)


def test_the_readme_lists_every_limit_with_its_default():
    from pathlib import Path

    from smca.limits import describe_size

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    for name, value in Limits().model_dump().items():
        shown = str(value) if name in ("max_members", "max_nesting") else describe_size(value)
        shown = shown.replace(".0 ", " ")
        assert f"| `{name}` | {shown} |" in readme, name


@pytest.mark.parametrize(
    "text",
    [
        '"\\' * 50_000,  # every quote escapes the next: a backtracking scan is quadratic
        '"""' + '\\"' * 50_000,
        ('"\\"\\"\\' + "\n") * 10_000,
        "'" * 100_000,
        "a" + ".a" * 63 + " " + ".b" * 50_000,
    ],
)
def test_the_toml_pre_scan_reads_pathological_text_in_one_pass(text):
    with pytest.raises(InputFileError, match="not valid TOML|nested more than"):
        parse_toml(text, "t")
