"""Hostile and broken files, built at test time and small on disk.

Each ``make_*`` function writes one file into a folder and returns its name. The big
ones are big only inside: a deflate stream of a repeated block is built in constant time
(each block is compressed after a full flush, so its bytes repeat), so a 2 MB file can
expand to gigabytes, and a sparse file reports gigabytes it does not hold. Zip archives
are written by hand, so a member can declare whatever size it likes.
"""

from __future__ import annotations

import io
import json
import os
import struct
import zipfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

MiB, GiB = 2**20, 2**30


# --- building blocks ---------------------------------------------------------------------


def deflate_repeated(block: bytes, repeats: int) -> bytes:
    """A raw deflate stream of ``block * repeats``, built without compressing it all."""
    compressor = zlib.compressobj(9, zlib.DEFLATED, -15)
    first = compressor.compress(block) + compressor.flush(zlib.Z_FULL_FLUSH)
    again = compressor.compress(block) + compressor.flush(zlib.Z_FULL_FLUSH)
    return first + again * (repeats - 1) + compressor.flush(zlib.Z_FINISH)


@dataclass
class Member:
    """One zip member as it will be written: raw (stored or deflated) bytes and what the
    archive declares about them."""

    name: str
    raw: bytes
    method: int = zipfile.ZIP_STORED
    size: int | None = None  # declared uncompressed size (default: the true one, if stored)
    crc: int | None = None


def stored(name: str, data: bytes) -> Member:
    return Member(name, data, zipfile.ZIP_STORED, len(data), zlib.crc32(data))


def deflated(name: str, data: bytes) -> Member:
    compressor = zlib.compressobj(6, zlib.DEFLATED, -15)
    raw = compressor.compress(data) + compressor.flush()
    return Member(name, raw, zipfile.ZIP_DEFLATED, len(data), zlib.crc32(data))


def zip_bytes(members: list[Member], entries: int | None = None) -> bytes:
    """A zip archive of ``members``; ``entries`` overrides the count its end record
    declares."""
    out = io.BytesIO()
    directory = []
    for member in members:
        name = member.name.encode()
        size = member.size if member.size is not None else len(member.raw)
        crc = member.crc if member.crc is not None else 0
        offset = out.tell()
        out.write(
            struct.pack(
                "<4s2B4HL2L2H",
                b"PK\x03\x04",
                20,
                0,
                0,
                member.method,
                0,
                0x21,
                crc,
                len(member.raw),
                size,
                len(name),
                0,
            )
        )
        out.write(name + member.raw)
        directory.append(
            struct.pack(
                "<4s4B4HL2L5H2L",
                b"PK\x01\x02",
                20,
                3,
                20,
                0,
                0,
                member.method,
                0,
                0x21,
                crc,
                len(member.raw),
                size,
                len(name),
                0,
                0,
                0,
                0,
                0o644 << 16,
                offset,
            )
            + name
        )
    start = out.tell()
    out.write(b"".join(directory))
    count = len(members) if entries is None else entries
    out.write(
        struct.pack("<4s4H2LH", b"PK\x05\x06", 0, 0, count, count, out.tell() - start, start, 0)
    )
    return out.getvalue()


def npy_bytes(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array, allow_pickle=False)
    return buffer.getvalue()


def npy_header(dtype: str, shape: tuple[int, ...]) -> bytes:
    """Just the ``.npy`` header (magic included) of an array of ``dtype`` and ``shape``."""
    buffer = io.BytesIO()
    header = {"descr": np.dtype(dtype).str, "fortran_order": False, "shape": shape}
    np.lib.format.write_array_header_1_0(buffer, header)
    return buffer.getvalue()


# --- checkpoints -------------------------------------------------------------------------


def checkpoint_members(path: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(path) as archive:
        return {name: archive.read(name) for name in archive.namelist()}


def learner_arrays(data: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(data)) as inner:
        return {name: inner.read(name) for name in inner.namelist()}


def write_checkpoint(path: Path, members: dict[str, bytes]) -> None:
    path.write_bytes(zip_bytes([deflated(name, data) for name, data in members.items()]))


def with_manifest(base: dict[str, bytes], change) -> dict[str, bytes]:
    manifest = json.loads(base["manifest.json"])
    change(manifest)
    return {**base, "manifest.json": json.dumps(manifest).encode()}


def with_learner(base: dict[str, bytes], member: str, arrays: dict[str, bytes]) -> dict[str, bytes]:
    inner = zip_bytes([stored(name, data) for name, data in arrays.items()])
    return {**base, member: inner}


def agents_of(manifest: dict) -> dict:
    return manifest["minds"][0]["agents"]


def set_parameter(agent: str, key: str, value) -> Callable[[dict], None]:
    def change(manifest: dict) -> None:
        agents_of(manifest)[agent]["parameters"][key] = value

    return change


def nested(depth: int, opener: str = "[", closer: str = "]") -> str:
    return opener * depth + closer * depth


# --- the cases ---------------------------------------------------------------------------


@dataclass
class Case:
    """One run of the ``smca`` command on a hostile input: it must end with exit status 2
    and one line on stderr (containing ``expect``), within the memory ceiling."""

    name: str
    argv: list[str]
    expect: str
    stdout: str | None = None  # a file to send stdout to instead of a scratch file
    env: dict[str, str] | None = None
    file_size_limit: int | None = None  # RLIMIT_FSIZE: a disk that fills up
    python: str | None = None  # code of the Python API to run instead of the command


LEARNING = ["run", "classic", "--mind", "learning", "--cycles", "1"]
META = ["run", "classic", "--mind", "metacognition", "--cycles", "1"]
MADQRL_MIND = """base = "learning"
[layers.learning]
agents = [{ type = "ControllerLearner", learner_kind = "madqrl" }]
"""
DENSE_MIND = """base = "learning"
[layers.learning]
agents = [{ type = "ControllerLearner", learner = { kind = "qlearning", n_actions = 7, \
table = "dense", quantiser = { low = [0.0], high = [1.0], bins = [120000000] } } }]
"""


def _sparse(path: Path, size: int) -> None:
    with path.open("wb") as handle:
        handle.truncate(size)


def _checkpoints(folder: Path) -> dict[str, dict[str, bytes]]:
    """Valid checkpoints to start from, by mind (written by smca itself)."""
    from smca.checkpoint import save_minds
    from smca.mindconfig import load_mind
    from smca.minds import build_mind

    minds = {
        "learning": build_mind("learning", seed=0),
        "deliberative": build_mind("deliberative", seed=0),
        "metacontrol": build_mind("metacontrol", seed=0),
        "metacognition": build_mind("metacognition", seed=0),
        "madqrl": load_mind(folder / "madqrl_mind.toml", seed=0),
    }
    bases = {}
    for name, mind in minds.items():
        path = folder / f"valid_{name}.smca"
        save_minds([mind], path)
        bases[name] = checkpoint_members(path)
    return bases


def build_cases(folder: Path | None) -> list[Case]:
    """The runs that read hostile files, with every file written into ``folder`` (with
    ``None``, only the list of runs, for test collection)."""
    write = folder is not None
    bases: dict[str, dict[str, bytes]] = {}
    if write:
        (folder / "madqrl_mind.toml").write_text(MADQRL_MIND)
        bases.update(_checkpoints(folder))
    cases: list[Case] = []
    q_member = "minds/0/learners/q_learner"

    def learning() -> dict[str, bytes]:
        return bases["learning"]

    def tabular() -> dict[str, bytes]:
        return learner_arrays(bases["learning"][q_member])

    def checkpoint(name: str, payload, expect: str, argv=LEARNING) -> None:
        """A checkpoint file ``name.smca`` of ``payload()`` (members, or raw bytes)."""
        if write:
            path, members = folder / f"{name}.smca", payload()
            if isinstance(members, bytes):
                path.write_bytes(members)
            else:
                write_checkpoint(path, members)
        cases.append(Case(name, [*argv, "--load", f"{name}.smca"], expect))

    def tabular_with(**arrays: bytes) -> dict[str, bytes]:
        return with_learner(learning(), q_member, {**tabular(), **arrays})

    # memory: what a file claims is never what is read
    manifest_bomb = lambda declared: zip_bytes(  # noqa: E731
        [Member("manifest.json", deflate_repeated(b" " * MiB, 2150), 8, declared, 0)]
    )  # 2.1 GiB of manifest in 2.2 MB
    checkpoint("manifest_bomb", lambda: manifest_bomb(2150 * MiB), "max_config_bytes")
    checkpoint("manifest_declared_small", lambda: manifest_bomb(1000), "not a readable")
    if write:
        _sparse(folder / "sparse_3gb.smca", 3 * GiB)
    cases.append(Case("sparse_3gb", [*LEARNING, "--load", "sparse_3gb.smca"], "max_checkpoint"))
    checkpoint(
        "learner_declared_small",
        lambda: zip_bytes(
            [
                deflated("manifest.json", learning()["manifest.json"]),
                Member(q_member, deflate_repeated(b"\0" * MiB, 2400), 8, 4096, 0),
            ]
        ),
        "not a readable",
    )

    def npz_with_deflated_q(q_bytes: bytes) -> dict[str, bytes]:
        others = [stored(k, v) for k, v in tabular().items() if k != "q.npy"]
        return {**learning(), q_member: zip_bytes([*others, deflated("q.npy", q_bytes)])}

    checkpoint(
        "npz_q_claims_2_6gb",
        lambda: npz_with_deflated_q(npy_header("<f4", (100_000_000, 7)) + b"\0" * 1024),
        "max_array_bytes",
    )
    checkpoint(
        "npz_q_longer_than_header",
        lambda: npz_with_deflated_q(npy_header("<f4", (36, 7)) + b"\0" * (36 * 7 * 4 + 64 * MiB)),
        "more data than",
    )
    checkpoint(
        "bzip2_member",
        lambda: zip_bytes([Member("manifest.json", b"BZh9", 12, 10**9, 0)]),
        "compression 12",
    )
    checkpoint(
        "million_members",
        lambda: zip_bytes([deflated("manifest.json", learning()["manifest.json"])], entries=60000),
        "max_members",
    )

    def dense_config() -> dict[str, bytes]:
        config = json.loads(np.load(io.BytesIO(tabular()["config.npy"])).item())
        config.update(table="dense", quantiser={"low": [0.0], "high": [1.0], "bins": [120_000_000]})
        return tabular_with(**{"config.npy": npy_bytes(np.array(json.dumps(config)))})

    checkpoint("learner_config_dense_120m_x_7", dense_config, "table")
    checkpoint(
        "manifest_nested_100k",
        lambda: {**learning(), "manifest.json": nested(100_000).encode()},
        "nested more than",
    )

    # contents no run writes
    def nan_q() -> dict[str, bytes]:
        q = np.load(io.BytesIO(tabular()["q.npy"]))
        q[3, 2] = np.nan
        return tabular_with(**{"q.npy": npy_bytes(q)})

    checkpoint("nan_in_q_table", nan_q, "NaN")
    madqrl = ["run", "classic", "--mind-config", "madqrl_mind.toml", "--cycles", "1"]

    def madqrl_with(change) -> dict[str, bytes]:
        deep = bases["madqrl"]
        return {**deep, q_member: _torch_with(deep[q_member], change)}

    checkpoint(
        "inf_in_network_weights",
        lambda: madqrl_with(lambda d: d["online"]["0.weight"].__setitem__(0, np.inf)),
        "NaN or infinite",
        madqrl,
    )
    parameters = [
        ("nan_epsilon", "q_learner", "epsilon", float("nan"), "learning", LEARNING),
        (
            "infinite_learning_rate",
            "q_learner",
            "learning_rate",
            float("inf"),
            "learning",
            LEARNING,
        ),
        ("negative_hold", "q_learner", "hold", -1, "learning", LEARNING),
        ("string_turn_probability", "wander", "turn_probability", "often", "learning", LEARNING),
        ("window_of_10_to_12", "monitor", "window", 10**12, "metacognition", META),
    ]
    for name, agent, key, value, base, argv in parameters:
        change = set_parameter(agent, key, value)
        checkpoint(name, lambda b=base, c=change: with_manifest(bases[b], c), key, argv)
    checkpoint(
        "malformed_klines",
        lambda: with_manifest(
            bases["metacognition"],
            lambda m: agents_of(m)["schema_training"].update(klines=[[1, 2]]),
        ),
        "K-line",
        META,
    )
    checkpoint(
        "q_table_of_other_shape",
        lambda: tabular_with(**{"q.npy": npy_bytes(np.zeros((36, 5), np.float32))}),
        "shape",
    )
    checkpoint(
        "other_minds_checkpoint", lambda: bases["metacognition"], "differs from the 'learning'"
    )
    checkpoint(
        "pickle_as_learner_data",
        lambda: {**learning(), q_member: b"\x80\x04cos\nsystem\n(S'true'\ntR."},
        "cannot read",
    )
    object_q = b"\x93NUMPY\x01\x00" + _padded_header(
        "{'descr': '|O', 'fortran_order': False, 'shape': (36, 7), }"
    )
    checkpoint(
        "object_array",
        lambda: tabular_with(**{"q.npy": object_q + b"\x80\x04N."}),
        "Python objects",
    )
    checkpoint(
        "wrong_version",
        lambda: with_manifest(learning(), lambda m: m.update(version=99)),
        "version 99",
    )
    from hostile_more import more_cases

    return cases + _config_cases(folder) + _output_cases(folder) + more_cases(folder, bases)


def _padded_header(text: str) -> bytes:
    header = text.encode("latin1")
    padding = 64 - (10 + len(header) + 1) % 64
    header += b" " * padding + b"\n"
    return struct.pack("<H", len(header)) + header


def _torch_with(data: bytes, change) -> bytes:
    """A MADQRL learner member (``torch.save`` bytes) with ``change`` applied to its dict."""
    import torch

    checkpoint = torch.load(io.BytesIO(data), weights_only=True)
    change(checkpoint)
    buffer = io.BytesIO()
    torch.save(checkpoint, buffer)
    return buffer.getvalue()


def _config_cases(folder: Path | None) -> list[Case]:
    """World and mind configs that ask for too much or hold what no config may."""
    world = ["run", "classic", "--cycles", "5", "--config"]
    mind = ["run", "classic", "--cycles", "5", "--mind-config"]
    files = {
        "world_size_30000.toml": ("size = 30000\n", world, "size:"),
        "world_size_1e9.toml": ("size = 1000000000\n", world, "size:"),
        "world_robots_100000.toml": ("robots = 100000\nsize = 1000\n", world, "robots:"),
        "world_nested_100k.toml": (f"size = {nested(100_000)}\n", world, "nested more than"),
        "world_nested_100k.json": ('{"size": ' + nested(100_000) + "}", world, "nested more"),
        "world_dotted_10k.toml": ("a" + ".a" * 10_000 + " = 1\n", world, "nested more than"),
        "mind_nested_100k.toml": (f"name = {nested(100_000)}\n", mind, "nested more than"),
        "mind_nested_100k.json": (nested(100_000, '{"a": ', "}"), mind, "nested more than"),
        "decision_cost_nan.toml": (
            'base = "reactive"\n[decision_costs]\nreactive = nan\n',
            mind,
            "decision_costs.reactive",
        ),
        "decision_cost_minus_1e308.toml": (
            'base = "reactive"\n[decision_costs]\nreactive = -1e308\n',
            mind,
            "decision_costs.reactive",
        ),
        "dense_learner_120m_x_7.toml": (DENSE_MIND, mind, "table"),
        "type_this_x.toml": (
            'base = "reactive"\n[layers.reactive]\nprepend = ["this:X"]\n',
            mind,
            "standard library",
        ),
        "type_path.toml": (
            'base = "reactive"\n[layers.reactive]\nprepend = ["../evil:X"]\n',
            mind,
            "not a module name",
        ),
        "type_not_found.toml": (
            'base = "reactive"\n[layers.reactive]\nprepend = ["nowhere_to_be_found:X"]\n',
            mind,
            "no module 'nowhere_to_be_found'",
        ),
    }
    cases = []
    for name, (text, argv, expect) in files.items():
        if folder is not None:
            (folder / name).write_text(text)
        cases.append(Case(name, [*argv, name], expect))
    if folder is not None:
        _sparse(folder / "world_sparse_3gb.toml", 3 * GiB)
    cases.append(Case("world_sparse_3gb.toml", [*world, "world_sparse_3gb.toml"], "max_config"))
    cases.append(Case("robots_flag_100000", [*world[:-1], "--robots", "100000"], "robots:"))
    return cases


def _output_cases(folder: Path | None) -> list[Case]:
    """Outputs that cannot be written, seeds out of range, a broken sweep folder."""
    unwritable = "/sys" if os.geteuid() == 0 else "read_only"
    if folder is not None:
        (folder / "a_folder").mkdir()
        (folder / "a_file").write_text("not a folder\n")
        (folder / "full.smca").write_bytes(b"the checkpoint before")  # a full disk keeps it
        (folder / "full.smca").chmod(0o640)
        if unwritable == "read_only":
            (folder / "read_only").mkdir(mode=0o555)
        good = {"key": "k", "experiment": "e", "config": {}, "seed": 0, "result": {}}
        line = json.dumps({**good, "wall_seconds": 0.0})
        (folder / "corrupt_sweep").mkdir()
        (folder / "corrupt_sweep" / "ladder_runs.jsonl").write_text(f"{line}\n{{oops\n{line}\n")
    run = ["run", "classic", "--cycles", "3"]
    sweep = ["experiment", "ladder", "--seeds", "1", "--cycles", "2", "--train-episodes", "0"]
    return [
        Case("save_into_missing_folder", [*run, "--save", "missing/mind.smca"], "does not exist"),
        Case("json_into_missing_folder", [*run, "--json", "missing/out.json"], "does not exist"),
        Case("save_into_a_folder", [*run, "--save", "a_folder"], "is a folder"),
        Case("json_under_a_file", [*run, "--json", "a_file/out.json"], "not a folder"),
        Case("json_read_only_folder", [*run, "--json", f"{unwritable}/out.json"], "cannot write"),
        Case("graph_out_missing_folder", ["graph", "--out", "missing/g.txt"], "does not exist"),
        Case("graph_out_a_folder", ["graph", "--out", "a_folder"], "is a folder"),
        Case("sweep_out_is_a_file", [*sweep, "--out", "a_file"], "is a file"),
        Case("json_to_dev_full", [*run, "--json", "/dev/full"], "is a device"),
        Case("save_to_dev_full", [*run, "--mind", "learning", "--save", "/dev/full"], "a device"),
        Case("stdout_to_dev_full", run, "standard output", stdout="/dev/full"),
        Case(
            "save_on_a_full_disk",
            [*run, "--mind", "learning", "--save", "full.smca"],
            "not written",
            file_size_limit=4096,
        ),
        Case("seed_minus_1", [*run, "--seed", "-1"], "--seed"),
        Case("seed_2_to_64", [*run, "--seed", str(2**64)], "--seed"),
        Case("sweep_seed_minus_1", [*sweep, "--seed", "-1", "--out", "s"], "--seed"),
        Case("corrupt_sweep_line", [*sweep, "--out", "corrupt_sweep"], "line 2"),
        Case("bad_limits_variable", run, "SMCA_LIMITS", env={"SMCA_LIMITS": "max_nesting=-3"}),
        Case("second_sweep_into_a_locked_folder", [*sweep, "--out", "locked"], "in use by"),
    ]
