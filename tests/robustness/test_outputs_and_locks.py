"""Writing: one atomic writer that keeps permissions and leaves nothing behind, output
paths checked before a run, and one sweep per results folder."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from smca_experiments.lock import LOCK_NAME, FolderInUseError, folder_lock

from smca.checkpoint import save_minds
from smca.files import (
    OutputError,
    atomic_write,
    check_distinct_paths,
    check_output_folder,
    check_output_path,
)
from smca.minds import build_mind


def test_an_overwritten_file_keeps_its_permissions_and_a_new_one_gets_the_umask(tmp_path):
    path = tmp_path / "mind.smca"
    path.write_bytes(b"old")
    path.chmod(0o640)
    save_minds([build_mind("learning", seed=0)], path)
    assert path.stat().st_mode & 0o777 == 0o640
    fresh = tmp_path / "fresh.json"
    atomic_write(fresh, lambda handle: handle.write(b"{}"))
    mask = os.umask(0)
    os.umask(mask)
    assert fresh.stat().st_mode & 0o777 == 0o666 & ~mask


def test_a_symbolic_link_is_never_written_through(tmp_path):
    real = tmp_path / "real.txt"
    real.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(real)
    loop = tmp_path / "loop"
    loop.symlink_to(loop)
    for path in (link, loop):
        with pytest.raises(OutputError, match="symbolic link"):
            check_output_path(path)
        with pytest.raises(OutputError, match="symbolic link"):
            atomic_write(path, lambda handle: handle.write(b"new"))
    assert link.is_symlink() and real.read_text() == "old"
    assert sorted(os.listdir(tmp_path)) == ["link.txt", "loop", "real.txt"]


@pytest.mark.parametrize("failure", [OSError("disk full"), KeyboardInterrupt(), ValueError()])
def test_a_failed_write_leaves_the_old_file_and_no_temporary_file(tmp_path, failure):
    path = tmp_path / "out.json"
    path.write_text("old")

    def write(handle):
        handle.write(b"half")
        raise failure

    with pytest.raises(type(failure)):
        atomic_write(path, write)
    assert path.read_text() == "old" and os.listdir(tmp_path) == ["out.json"]


def test_a_killed_writers_temporary_file_is_removed_by_the_next_write(tmp_path):
    path = tmp_path / "out.json"
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        text=True,
        capture_output=True,
        check=True,
    ).stdout.strip()
    (tmp_path / f".out.json.{dead}.abc123.tmp").write_text("left by a killed write")
    (tmp_path / f".out.json.{os.getppid()}.live.tmp").write_text("a live writer's")
    atomic_write(path, lambda handle: handle.write(b"{}"))
    assert sorted(os.listdir(tmp_path)) == [f".out.json.{os.getppid()}.live.tmp", "out.json"]


def test_devices_pipes_and_folders_are_refused_as_outputs(tmp_path):
    pipe = tmp_path / "pipe"
    os.mkfifo(pipe)
    for path, message in [
        ("/dev/full", "is a device"),
        ("/dev/null", "is a device"),
        (pipe, "is a pipe"),
        (tmp_path, "is a folder"),
        (tmp_path / ("x" * 300), "File name too long"),
    ]:
        with pytest.raises(OutputError, match=message):
            check_output_path(path)
        with pytest.raises(OutputError, match=message):
            atomic_write(path, lambda handle: handle.write(b"x"))


def test_a_long_name_gets_a_temporary_file_that_fits(tmp_path):
    path = tmp_path / ("x" * 250)
    check_output_path(path)
    atomic_write(path, lambda handle: handle.write(b"x"))
    assert path.read_bytes() == b"x" and os.listdir(tmp_path) == [path.name]


def test_one_file_for_two_outputs_or_an_input_and_an_output_is_refused(tmp_path):
    config = tmp_path / "c.toml"
    config.write_text("size = 20\n")
    (tmp_path / "hard.toml").hardlink_to(config)
    check_distinct_paths({"--save": tmp_path / "a", "--json": tmp_path / "b"}, {"--config": config})
    with pytest.raises(OutputError, match="given to both --save and --json"):
        check_distinct_paths({"--save": tmp_path / "a", "--json": tmp_path / "." / "a"})
    for same in (config, tmp_path / "hard.toml", tmp_path / "sub" / ".." / "c.toml"):
        (tmp_path / "sub").mkdir(exist_ok=True)
        with pytest.raises(OutputError, match="an output never replaces an input"):
            check_distinct_paths({"--save": same}, {"--config": config})


def test_output_paths_are_checked_before_a_run(tmp_path):
    (tmp_path / "folder").mkdir()
    (tmp_path / "file").write_text("x")
    assert check_output_path(tmp_path / "new.json") == tmp_path / "new.json"
    for path, message in [
        (tmp_path / "folder", "is a folder"),
        (tmp_path / "missing" / "x.json", "does not exist"),
        (tmp_path / "file" / "x.json", "is not a folder"),
    ]:
        with pytest.raises(OutputError, match=message):
            check_output_path(path)
    assert check_output_folder(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"
    with pytest.raises(OutputError, match="is a file"):
        check_output_folder(tmp_path / "file")
    assert os.listdir(tmp_path / "folder") == []  # the probes leave nothing


def test_a_sweep_folder_is_held_by_one_process_and_freed_when_it_dies(tmp_path):
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time\n"
            "from smca_experiments.lock import folder_lock\n"
            f"with folder_lock({str(tmp_path)!r}):\n"
            "    print('held', flush=True)\n"
            "    time.sleep(600)\n",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(FolderInUseError, match=f"process {holder.pid} on"):
            with folder_lock(tmp_path):
                pass
    finally:
        holder.kill()  # no chance to clean up: its lock file stays behind
        holder.wait()
    assert (tmp_path / LOCK_NAME).exists()
    with folder_lock(tmp_path) as path:  # a dead owner's lock is taken over
        assert str(os.getpid()) in path.read_text()
        with folder_lock(tmp_path):  # and re-entered by its holder
            pass
    assert not (tmp_path / LOCK_NAME).exists()


@pytest.mark.parametrize("kind", ["link", "dangling link", "folder", "pipe"])
def test_a_lock_file_that_is_not_a_plain_file_is_refused_and_nothing_is_written(tmp_path, kind):
    outside = tmp_path / "outside.txt"
    outside.write_text("precious")
    folder = tmp_path / "sweep"
    folder.mkdir()
    lock = folder / LOCK_NAME
    if kind == "link":
        lock.symlink_to(outside)
    elif kind == "dangling link":
        lock.symlink_to(tmp_path / "nothing")
    elif kind == "folder":
        lock.mkdir()
    else:
        os.mkfifo(lock)
    with pytest.raises(OutputError, match="lock file must be a plain file"):
        with folder_lock(folder):
            pass
    assert outside.read_text() == "precious" and not (tmp_path / "nothing").exists()
