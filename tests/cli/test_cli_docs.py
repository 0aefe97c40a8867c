"""``smca docs``: the API reference built from the docstrings by pdoc, every public module
a page."""

from __future__ import annotations

import pytest

from smca.cli.docs import public_modules


def test_the_reference_is_built_into_a_fresh_folder(smca, tmp_path):
    pytest.importorskip("pdoc", reason="the docs extra is not installed")
    done = smca("docs", "--out", "api")
    assert done.returncode == 0, done.stderr
    api = tmp_path / "api"
    assert "wrote the API reference of" in done.stdout and (api / "index.html").is_file()
    core = (api / "smca" / "core.html").read_text()
    assert "Mind" in core and "propose" in core
    hosting = (api / "fungus_world" / "hosting.html").read_text()
    assert "robot_reporters" in hosting
    assert (api / "smca_experiments" / "runner.html").is_file()
    pages = {
        p.relative_to(api).with_suffix("").as_posix().replace("/", ".") for p in api.rglob("*.html")
    }
    assert set(public_modules()) <= pages


def test_private_modules_are_left_out_and_public_ones_found():
    modules = public_modules()
    assert {"smca.core.mind", "fungus_world.hosting", "smca_experiments.ladder"} <= set(modules)
    assert not any(part.startswith("_") for m in modules for part in m.split("."))


def test_without_pdoc_the_command_says_what_to_install(smca, tmp_path):
    blocker = tmp_path / "blocked"
    (blocker / "pdoc").mkdir(parents=True)
    (blocker / "pdoc" / "__init__.py").write_text("raise ImportError('pdoc is blocked here')\n")
    done = smca("docs", "--out", "api", env={"PYTHONPATH": str(blocker)})
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        'smca: error: smca docs needs pdoc: pip install -e ".[docs]"'
    ]
    assert not (tmp_path / "api").exists()
