"""Writing: one atomic writer that keeps permissions and leaves nothing behind, output
paths checked before a run, and one sweep per results folder."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from smca_experiments.lock import LOCK_NAME, FolderInUseError, folder_lock

from smca.checkpoint import save_minds
from smca.files import OutputError, atomic_write, check_output_folder, check_output_path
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


def test_a_symbolic_link_is_followed_and_stays_a_link(tmp_path):
    real = tmp_path / "real.txt"
    real.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(real)
    atomic_write(link, lambda handle: handle.write(b"new"))
    assert link.is_symlink() and real.read_text() == "new"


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


def test_a_full_device_is_one_output_error(tmp_path):
    with pytest.raises(OutputError, match="/dev/full: not written: No space left on device"):
        atomic_write("/dev/full", lambda handle: handle.write(b"x" * 65536))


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
