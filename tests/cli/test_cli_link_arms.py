"""The CLI names the link's arms without importing the scenario, and names all of them."""

import subprocess
import sys

from fungus_world.link import ARMS
from smca.cli.link import LINK_ARMS


def test_the_cli_offers_every_arm_of_the_link():
    assert tuple(LINK_ARMS) == tuple(ARMS)


def test_the_oracle_arm_runs_from_the_command_line():
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "smca",
            "run",
            "link",
            "--arm",
            "oracle",
            "--iterations",
            "1",
            "--slots",
            "5",
        ],
        capture_output=True,
        text=True,
        timeout=1800,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "oracle" in done.stdout
