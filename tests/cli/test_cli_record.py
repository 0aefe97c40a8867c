"""``smca run classic --record``: the grid the live view draws, as an animated GIF (or an
MP4 where ffmpeg is installed), a frame every ``--every`` cycles, its path checked before
the run like every output."""

from __future__ import annotations

import numpy as np
import pytest

from fungus_world.classic.recording import BAND_PIXELS, ffmpeg_available, frame_shape

IMMORTAL = "base_cost = 0.0\nmove_cost = 0.0\ncharge_decision_cost = false\n"

PIL = pytest.importorskip("PIL.Image")


def refused(done) -> str:
    assert done.returncode == 2, done.stdout
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    return lines[0]


def test_a_gif_holds_a_frame_every_every_cycles_and_the_first_and_last(smca, tmp_path):
    (tmp_path / "world.toml").write_text(IMMORTAL + "robots = 3\n")
    run = ("run", "classic", "--config", "world.toml", "--cycles", "100", "--every", "25")
    done = smca(*run, "--record", "run.gif")
    assert done.returncode == 0, done.stderr
    assert "wrote 5 frames to run.gif" in done.stdout
    data = (tmp_path / "run.gif").read_bytes()
    assert data[:6] == b"GIF89a"
    with PIL.open(tmp_path / "run.gif") as image:
        assert image.n_frames == 5  # cycles 0, 25, 50, 75, 100
        height, width = frame_shape(20, 20)
        assert image.size == (width, height)
        assert image.info["duration"] == 100 and image.info["loop"] == 0
        frames = []
        for index in range(image.n_frames):
            image.seek(index)
            frames.append(np.asarray(image.convert("RGB"))[BAND_PIXELS:])
    assert not np.array_equal(frames[0], frames[-1]), "the robots never moved on the frames"


def test_without_every_a_recording_has_a_frame_a_cycle(smca, tmp_path):
    (tmp_path / "world.toml").write_text(IMMORTAL)
    done = smca("run", "classic", "--config", "world.toml", "--cycles", "12", "--record", "r.gif")
    assert done.returncode == 0, done.stderr
    with PIL.open(tmp_path / "r.gif") as image:
        assert image.n_frames == 13


def test_a_recording_is_checked_before_the_run(smca, tmp_path):
    (tmp_path / "world.toml").write_text(IMMORTAL)
    assert "--record" in refused(smca("run", "classic", "--record", "run.avi"))
    assert "no/such/folder" in refused(smca("run", "classic", "--record", "no/such/folder/run.gif"))
    line = refused(smca("run", "classic", "--record", "world.toml"))
    assert "world.toml" in line
    assert (tmp_path / "world.toml").read_text() == IMMORTAL  # an input is never written over
    big = ("--config", "world.toml", "--cycles", "1000000", "--record", "big.gif")
    assert "MiB" in refused(smca("run", "classic", *big))
    assert not (tmp_path / "big.gif").exists()


@pytest.mark.skipif(ffmpeg_available(), reason="ffmpeg is installed here")
def test_an_mp4_without_ffmpeg_is_refused_before_the_run(smca):
    assert "ffmpeg" in refused(smca("run", "classic", "--record", "run.mp4"))


@pytest.mark.skipif(not ffmpeg_available(), reason="ffmpeg is not installed")
def test_an_mp4_is_written_where_ffmpeg_is_installed(smca, tmp_path):
    done = smca("run", "classic", "--cycles", "20", "--record", "run.mp4")
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "run.mp4").read_bytes()[4:8] == b"ftyp"
