import builtins
import pickle

import numpy as np
import pytest
import torch

from smca.files import atomic_write
from smca.learning import (
    CheckpointError,
    MADQRLConfig,
    MADQRLLearner,
    StateQuantiser,
    TabularQConfig,
    TabularQLearner,
)


class Hostile:
    """Unpickling this creates ``marker``: the stand-in for running a command."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (builtins.open, (self.marker, "w"))


def tabular() -> TabularQLearner:
    q = StateQuantiser(low=[-100.0, -10.0], high=[-40.0, 30.0], bins=[6, 4])
    learner = TabularQLearner(TabularQConfig(n_actions=3, quantiser=q))
    learner.observe(np.array([-70.0, 10.0]), 1, 2.0, np.array([-60.0, 12.0]))
    return learner


def madqrl() -> MADQRLLearner:
    config = MADQRLConfig(
        n_actions=3, window=2, grid_side=4, conv1_channels=2, conv2_channels=2,
        hidden_units=4, replay_capacity=8, batch_size=2,
    )  # fmt: skip
    learner = MADQRLLearner(config)
    for _ in range(3):
        learner.observe(np.array([-70.0, 10.0]), 1, 2.0, np.array([-60.0, 12.0]))
    return learner


LEARNERS = {"tabular": (tabular, TabularQLearner), "madqrl": (madqrl, MADQRLLearner)}


@pytest.fixture(params=list(LEARNERS))
def saved(request, tmp_path):
    build, kind = LEARNERS[request.param]
    path = tmp_path / f"{request.param}.ckpt"
    build().save(path)
    return path, kind


def test_a_saved_checkpoint_loads(saved):
    path, kind = saved
    assert isinstance(kind.load(path), kind)


def test_truncated_files_are_refused(saved):
    path, kind = saved
    data = path.read_bytes()
    for cut in (0, 10, len(data) // 2, len(data) - 5):
        path.write_bytes(data[:cut])
        with pytest.raises(CheckpointError):
            kind.load(path)


def test_corrupt_and_missing_files_are_refused(saved, tmp_path):
    path, kind = saved
    data = bytearray(path.read_bytes())
    rng = np.random.default_rng(0)
    for i in rng.integers(0, len(data), 200):
        data[i] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(CheckpointError):
        kind.load(path)
    path.write_bytes(rng.bytes(4096))
    with pytest.raises(CheckpointError):
        kind.load(path)
    with pytest.raises(CheckpointError):
        kind.load(tmp_path / "missing.ckpt")


def test_a_checkpoint_of_the_other_learner_is_refused(tmp_path):
    tabular().save(tmp_path / "t")
    madqrl().save(tmp_path / "m")
    with pytest.raises(CheckpointError, match="MADQRL checkpoint"):
        MADQRLLearner.load(tmp_path / "t")
    with pytest.raises(CheckpointError, match="tabular Q checkpoint"):
        TabularQLearner.load(tmp_path / "m")


def test_a_wrong_format_version_is_refused(tmp_path):
    tabular().save(tmp_path / "t")
    with np.load(tmp_path / "t", allow_pickle=False) as archive:
        arrays = dict(archive) | {"format_version": np.array(99)}
    with open(tmp_path / "t", "wb") as handle:
        np.savez(handle, **arrays)
    with pytest.raises(CheckpointError, match="version 99"):
        TabularQLearner.load(tmp_path / "t")

    madqrl().save(tmp_path / "m")
    data = torch.load(tmp_path / "m", weights_only=True) | {"format_version": 99}
    torch.save(data, tmp_path / "m")
    with pytest.raises(CheckpointError, match="version 99"):
        MADQRLLearner.load(tmp_path / "m")


def write_npz_object_array(path, obj):
    with open(path, "wb") as handle:  # np.savez pickles object arrays
        np.savez(handle, format=np.array([obj], dtype=object))


PAYLOADS = {
    "raw pickle": lambda path, obj: path.write_bytes(pickle.dumps({"format": obj})),
    "torch.save": lambda path, obj: torch.save({"format": obj}, path),
    "npz object array": write_npz_object_array,
}


@pytest.mark.filterwarnings("ignore:Detected pickle protocol")  # torch, on the raw pickle
@pytest.mark.parametrize("payload", list(PAYLOADS))
@pytest.mark.parametrize("kind", [TabularQLearner, MADQRLLearner])
def test_hostile_pickles_are_refused_and_never_run(tmp_path, kind, payload):
    marker = tmp_path / "marker"
    path = tmp_path / "hostile.ckpt"
    PAYLOADS[payload](path, Hostile(marker))
    assert not marker.exists()  # writing the payload ran nothing
    assert pickle.loads(pickle.dumps(Hostile(tmp_path / "probe"))) is not None
    assert (tmp_path / "probe").exists()  # the payload does run when unpickled blindly
    with pytest.raises(CheckpointError):
        kind.load(path)
    assert not marker.exists(), f"loading a {payload} payload ran its code"


def test_atomic_write_leaves_the_old_file_when_writing_fails(tmp_path):
    path = tmp_path / "ckpt"
    path.write_bytes(b"old")

    def fail(handle):
        handle.write(b"half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        atomic_write(path, fail)
    assert path.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["ckpt"]
    atomic_write(path, lambda handle: handle.write(b"new"))
    assert path.read_bytes() == b"new"
    assert [p.name for p in tmp_path.iterdir()] == ["ckpt"]
