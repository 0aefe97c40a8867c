"""A learner's data inside a mind checkpoint: members no save writes are refused before
they are copied out, and a torch checkpoint carries no member its contents do not use."""

from __future__ import annotations

import io
import zipfile

import numpy as np
import pytest
import torch

from smca.files import BoundedZip, InputFileError
from smca.files.zip_names import MemberNameGuard
from smca.learning import (
    CheckpointError,
    MADQRLConfig,
    MADQRLLearner,
    StateQuantiser,
    TabularQConfig,
    TabularQLearner,
)
from smca.learning.checkpoint import torch_member_names
from smca.learning.uniform import UniformChoice


def tabular_bytes(tmp_path) -> bytes:
    q = StateQuantiser(low=[-100.0, -10.0], high=[-40.0, 30.0], bins=[6, 4])
    learner = TabularQLearner(TabularQConfig(n_actions=3, quantiser=q))
    learner.save(tmp_path / "q.npz")
    return (tmp_path / "q.npz").read_bytes()


def with_member(archive: bytes, name: str, data: bytes) -> bytes:
    out = io.BytesIO(archive)
    with zipfile.ZipFile(out, "a", compression=zipfile.ZIP_STORED) as handle:
        handle.writestr(name, data)
    return out.getvalue()


def outer(tmp_path, inner: bytes):
    path = tmp_path / "outer.zip"
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as handle:
        handle.writestr("learner", inner)
    return path


@pytest.mark.parametrize("piece", [1, 7, 1 << 16])
def test_the_guard_reads_every_name_of_a_saved_learner_whatever_the_pieces(tmp_path, piece):
    data = tabular_bytes(tmp_path)
    seen: list[str] = []
    guard = MemberNameGuard(lambda name: seen.append(name) or True, "q.npz")
    for at in range(0, len(data), piece):
        guard.feed(data[at : at + piece])
    assert seen == zipfile.ZipFile(io.BytesIO(data)).namelist()  # zip64 sizes included


def test_an_unused_member_stops_the_copy_before_its_bytes_are_written(tmp_path):
    big = b"\0" * (8 << 20)
    path = outer(tmp_path, with_member(tabular_bytes(tmp_path), "unused.npy", big))
    target = tmp_path / "copy"
    with (
        BoundedZip(path, "checkpoint") as archive,
        pytest.raises(InputFileError, match="holds 'unused.npy', which no save writes"),
    ):
        archive.extract("learner", target, TabularQLearner.CHECKPOINT_MEMBERS)
    assert target.stat().st_size < 1 << 17  # the learner's own members, not the 8 MiB


def test_a_saved_learner_copies_whole_under_its_own_names(tmp_path):
    data = tabular_bytes(tmp_path)
    target = tmp_path / "copy"
    with BoundedZip(outer(tmp_path, data), "checkpoint") as archive:
        archive.extract("learner", target, TabularQLearner.CHECKPOINT_MEMBERS)
    assert target.read_bytes() == data
    assert isinstance(TabularQLearner.load(target), TabularQLearner)


def test_not_a_zip_inside_is_refused(tmp_path):
    with (
        BoundedZip(outer(tmp_path, b"not an archive at all"), "checkpoint") as archive,
        pytest.raises(InputFileError, match="member layout"),
    ):
        archive.extract("learner", tmp_path / "copy", TabularQLearner.CHECKPOINT_MEMBERS)


def test_uniform_choice_refuses_a_member_no_save_writes(tmp_path):
    UniformChoice(3, seed=1).save(tmp_path / "u.npz")
    path = tmp_path / "u2.npz"
    path.write_bytes(with_member((tmp_path / "u.npz").read_bytes(), "extra.npy", b"x"))
    with pytest.raises(CheckpointError, match="extra.npy"):
        UniformChoice.load(path)
    assert isinstance(UniformChoice.load(tmp_path / "u.npz"), UniformChoice)


def small_madqrl(tmp_path):
    config = MADQRLConfig(
        n_actions=3, window=2, grid_side=4, conv1_channels=2, conv2_channels=2,
        hidden_units=4, replay_capacity=8, batch_size=2,
    )  # fmt: skip
    learner = MADQRLLearner(config)
    for _ in range(3):
        learner.observe(np.array([-70.0, 10.0]), 1, 2.0, np.array([-60.0, 12.0]))
    path = tmp_path / "m.pt"
    learner.save(path)
    return path


def test_torch_save_names_are_the_ones_accepted(tmp_path):
    path = small_madqrl(tmp_path)
    names = zipfile.ZipFile(path).namelist()
    assert all(torch_member_names(name) for name in names)
    assert not torch_member_names("m/data/../../x") and not torch_member_names("m/extra.bin")
    assert isinstance(MADQRLLearner.load(path), MADQRLLearner)


@pytest.mark.parametrize(
    ("name", "message"),
    [("data/999", "4 stored tensors|stored tensors, of which"), ("notes.txt", "never writes")],
)
def test_a_torch_checkpoint_with_a_member_it_does_not_use_is_refused(tmp_path, name, message):
    path = small_madqrl(tmp_path)
    prefix = zipfile.ZipFile(path).namelist()[0].split("/")[0]
    hostile = tmp_path / "hostile.pt"
    hostile.write_bytes(with_member(path.read_bytes(), f"{prefix}/{name}", b"\0" * 4096))
    with pytest.raises(CheckpointError, match=message):
        MADQRLLearner.load(hostile)
    assert torch.load(path, weights_only=True)  # the original still loads


def test_the_guard_follows_a_torch_file_to_its_first_member_and_leaves_the_rest(tmp_path):
    path = small_madqrl(tmp_path)
    seen: list[str] = []
    guard = MemberNameGuard(lambda name: seen.append(name) or True, "m.pt")
    guard.feed(path.read_bytes())
    assert seen == zipfile.ZipFile(path).namelist()[:1]  # sizes after the data: stop there
