"""The world memory estimate bounds what a world really takes: under a small
``max_world_bytes``, every config it accepts peaks (its own resident memory above a run
of the default world, measured as the hostile cases are) within its estimate, and a
config just past the limit is refused, naming the field that asks for the memory."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from hostile_more import set_everywhere

from fungus_world.classic import WorldConfig
from fungus_world.classic.footprint import estimated_bytes, minds_parts
from smca.limits import use_limits
from smca.minds import build_mind

DRIVER = Path(__file__).with_name("cli_driver.py")
LIMIT = "max_world_bytes=64MiB"
RUN = ["run", "classic", "--cycles", "3", "--config"]
ACCEPTED = {
    "narrow": ("height = 350000\nwidth = 1\nblock_fraction = 0.0\n", "reactive"),
    "square": ("size = 1000\n", "reactive"),
    "radius": ("radius = 30\nmax_radius = 30\n", "reactive"),
    "robots": ("size = 100\nrobots = 1000\n", "reactive"),
    "margin": ("size = 100\nrobots = 3\n", "deliberative"),
}
REFUSED = {
    "narrow_over": ("height = 600000\nwidth = 1\nblock_fraction = 0.0\n", "height and width"),
    "square_over": ("size = 1400\n", "size"),
    "radius_over": ("radius = 45\nmax_radius = 45\n", "max_radius"),
    "robots_over": ("size = 100\nrobots = 2000\n", "robots"),
}
MARGIN = 100


def _estimate(text: str, mind: str) -> int:
    import tomllib

    with use_limits(max_world_bytes=2**40):
        config = WorldConfig(**tomllib.loads(text))
        minds = [build_mind(mind, seed=0) for _ in range(config.robots)]
        if mind == "deliberative":
            for agent in minds[0].agents():
                if hasattr(agent, "params"):
                    agent.params.margin = MARGIN
                    break
            minds = minds[:1] * config.robots  # one parameter set: the estimate per mind
        extra = minds_parts(minds, config.rows, config.cols)
    return estimated_bytes(config) + sum(extra.values())


@pytest.fixture(scope="module")
def measured(tmp_path_factory) -> dict:
    from smca.checkpoint import save_minds

    work = tmp_path_factory.mktemp("estimate")
    with use_limits(max_world_bytes=2**40):
        deliberative = build_mind("deliberative", seed=0)
        save_minds([deliberative], work / "base.smca")
    from hostile import checkpoint_members, with_manifest, write_checkpoint

    members = with_manifest(
        checkpoint_members(work / "base.smca"), set_everywhere("margin", MARGIN)
    )
    write_checkpoint(work / "margin.smca", members)
    cases = [{"name": "baseline", "argv": RUN[:-1], "cwd": str(work)}]
    for name, (text, mind) in {
        **ACCEPTED,
        **{k: (v[0], "reactive") for k, v in REFUSED.items()},
    }.items():
        (work / f"{name}.toml").write_text(text)
        argv = [*RUN, f"{name}.toml", "--mind", mind]
        if mind == "deliberative":
            argv += ["--load", "margin.smca"]
        cases.append({"name": name, "argv": argv, "cwd": str(work), "env": {"SMCA_LIMITS": LIMIT}})
    (work / "cases.json").write_text(json.dumps(cases))
    subprocess.run(
        [sys.executable, str(DRIVER), str(work / "cases.json"), str(work / "out.json")],
        check=True,
        timeout=1800,
    )
    report = json.loads((work / "out.json").read_text())
    return {result["name"]: result for result in report["cases"]}


@pytest.mark.parametrize("name", list(ACCEPTED))
def test_an_accepted_world_peaks_within_its_estimate(measured, name):
    result, baseline = measured[name], measured["baseline"]
    assert result["status"] == 0, result["stderr"][-2000:]
    grown = (result["max_rss_kib"] - baseline["max_rss_kib"]) * 1024
    estimate = _estimate(*ACCEPTED[name])
    print(f"{name}: grew {grown / 2**20:.1f} MiB, estimate {estimate / 2**20:.1f} MiB")
    assert estimate <= 64 * 2**20
    assert grown <= estimate, (
        f"{name}: grew {grown / 2**20:.1f} MiB, estimated {estimate / 2**20:.1f}"
    )


@pytest.mark.parametrize("name", list(REFUSED))
def test_a_world_past_the_limit_is_refused_naming_its_field(measured, name):
    result = measured[name]
    lines = result["stderr"].strip().splitlines()
    assert result["status"] == 2 and len(lines) == 1, result["stderr"][-2000:]
    assert f": {REFUSED[name][1]}: a " in lines[0] and "max_world_bytes" in lines[0]
