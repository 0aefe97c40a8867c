"""``smca experiment paper --device``: a device the run cannot use is refused in one line,
exit 2, before anything is written."""

from __future__ import annotations

import pytest
import torch


@pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has a CUDA GPU")
def test_cuda_without_a_gpu_is_refused(smca, tmp_path):
    done = smca("experiment", "paper", "--scenario", "link", "--device", "cuda", "--out", "r")
    assert done.returncode == 2
    [line] = done.stderr.strip().splitlines()
    assert "--device cuda" in line and "no CUDA GPU" in line
    assert not (tmp_path / "r").exists()


def test_cuda_for_the_field_is_refused(smca, tmp_path):
    done = smca("experiment", "paper", "--scenario", "field", "--device", "cuda", "--out", "r")
    assert done.returncode == 2
    [line] = done.stderr.strip().splitlines()
    assert "--device cuda" in line and "CPU only" in line
    assert not (tmp_path / "r").exists()
