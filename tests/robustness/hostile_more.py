"""More hostile inputs: writes that would follow a link or land on another file, values
that size memory, settings that are not finite, and agents that fail in every way.

Like :mod:`hostile`, each case is built at test time into a scratch folder; ``more_cases``
returns the runs and writes their files when given a folder (``None``: names only).
:data:`UNTOUCHED` lists the files a case must leave exactly as they were.
"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path

from hostile import (
    MADQRL_MIND,
    Case,
    Member,
    agents_of,
    deflate_repeated,
    learner_arrays,
    set_parameter,
    stored,
    with_manifest,
    write_checkpoint,
    zip_bytes,
)

MiB = 2**20
PRECIOUS = "precious: not to be overwritten\n"
UNTOUCHED = (
    "outside.txt",
    "c.toml",
    "bad_last_line/ladder_runs.jsonl",
    "world_in_out/ladder_summary.json",
)
"""Files (in the scratch folder) that no case may change."""

RUN = ["run", "classic", "--cycles", "2"]
LEARNING = [*RUN, "--mind", "learning"]
DELIBERATIVE = [*RUN, "--mind", "deliberative"]
SWEEP = ["experiment", "ladder", "--seeds", "1", "--cycles", "2", "--train-episodes", "0"]

BAD_AGENTS = """
import sys

from smca.reactive import ReactiveAgent


class RaisesRuntimeError(ReactiveAgent):
    def __init__(self, name=None, **kw):
        raise RuntimeError("no hardware")


class RaisesKeyError(ReactiveAgent):
    def __init__(self, name=None, **kw):
        raise KeyError("missing")


class Recurses(ReactiveAgent):
    def __init__(self, name=None, **kw):
        Recurses.__init__(self, name, **kw)


class ExitsWhenBuilt(ReactiveAgent):
    def __init__(self, name=None, **kw):
        sys.exit(0)


class ExitsWhenAsked(ReactiveAgent):
    def propose(self, percept, state):
        sys.exit(0)


class RaisesSystemExitOne(ReactiveAgent):
    def propose(self, percept, state):
        raise SystemExit(1)


class AdjustsToNaN(ReactiveAgent):
    def propose(self, percept, state):
        from smca.core import Proposal

        return Proposal(reason="nan", adjust={"wander.turn_probability": float("nan")})


class AsksRadiusNaN(ReactiveAgent):
    def propose(self, percept, state):
        state.request(self, "perception_radius", float("nan"))
        return None


class RaisesEscape(ReactiveAgent):
    def propose(self, percept, state):
        raise ValueError("\\x1b[2J\\x1b[31mred\\x1b[0m")
"""


def _mind(agent: str, name: str | None = None) -> str:
    entry = f'{{ type = "{agent}", name = {json.dumps(name)} }}' if name else f'"{agent}"'
    return f'base = "reactive"\n[layers.reactive]\nprepend = [{entry}]\n'


def _torch_replay(data: bytes, rows: int) -> bytes:
    """A MADQRL learner member whose replay columns are expand()-ed views of ``rows``
    rows over one stored row: a small file claiming a huge memory."""
    import torch

    checkpoint = torch.load(io.BytesIO(data), weights_only=True)
    replay = checkpoint["replay"]
    for name in ("states", "actions", "rewards", "next_states", "dones"):
        column = replay[name]
        one = torch.zeros((1, *column.shape[1:]), dtype=column.dtype)
        replay[name] = one.expand(rows, *column.shape[1:])
    replay["next"], replay["added"] = 0, rows
    buffer = io.BytesIO()
    torch.save(checkpoint, buffer)
    return buffer.getvalue()


def set_everywhere(key: str, value) -> object:
    """A manifest change setting parameter ``key`` on every agent that has it (the BDI
    agents share one parameter set, so the last one loaded would win)."""

    def change(manifest: dict) -> None:
        for entry in agents_of(manifest).values():
            if key in entry.get("parameters", {}):
                entry["parameters"][key] = value

    return change


def _ladder_key() -> str:
    """The key of the first run of the ``SWEEP`` command's sweep."""
    from smca_experiments.ladder import ladder_specs

    from smca.minds import LADDER

    return ladder_specs(list(LADDER), 1, 2, 0, 0, None, None)[0].key


def more_cases(folder: Path | None, bases: dict[str, dict[str, bytes]]) -> list[Case]:
    write = folder is not None
    cases: list[Case] = []
    q_member = "minds/0/learners/q_learner"

    def case(name: str, argv: list[str], expect: str, **kw) -> None:
        cases.append(Case(name, argv, expect, **kw))

    def text(path: str, content: str) -> None:
        if write:
            (folder / path).parent.mkdir(parents=True, exist_ok=True)
            (folder / path).write_text(content)

    def checkpoint(name: str, payload, expect: str, argv=LEARNING, **kw) -> None:
        if write:
            write_checkpoint(folder / f"{name}.smca", payload())
        case(name, [*argv, "--load", f"{name}.smca"], expect, **kw)

    # --- nothing written through a link, on another output or on an input ----------------
    text("outside.txt", PRECIOUS)
    text("c.toml", "size = 20\n")
    if write:
        (folder / "lock_link").mkdir()
        (folder / "lock_link" / ".smca-sweep.lock").symlink_to(folder / "outside.txt")
        (folder / "lock_folder" / ".smca-sweep.lock").mkdir(parents=True)
        (folder / "save_link.smca").symlink_to(folder / "outside.txt")
        (folder / "loop").symlink_to(folder / "loop")
        os.mkfifo(folder / "fifo")
    case("lock_file_is_a_link_outside", [*SWEEP, "--out", "lock_link"], "symbolic link")
    case("lock_file_is_a_folder", [*SWEEP, "--out", "lock_folder"], "is a folder")
    case("save_and_json_one_file", [*LEARNING, "--save", "b.out", "--json", "b.out"], "both")
    case("save_over_the_config", [*LEARNING, "--config", "c.toml", "--save", "c.toml"], "input")
    case("json_over_the_config", [*RUN, "--config", "c.toml", "--json", "./c.toml"], "input")
    case("save_through_a_link", [*LEARNING, "--save", "save_link.smca"], "symbolic link")
    case("save_into_a_link_loop", [*LEARNING, "--save", "loop"], "symbolic link")
    case("save_to_a_fifo", [*LEARNING, "--save", "fifo"], "is a pipe")
    case("save_to_dev_null", [*LEARNING, "--save", "/dev/null"], "is a device")
    case("json_name_of_300_characters", [*RUN, "--json", "x" * 300], "too long")
    case("json_under_a_link_loop", [*RUN, "--json", "loop/out.json"], "symbolic links")
    case("sweep_out_is_a_link_loop", [*SWEEP, "--out", "loop"], "symbolic links")
    case("sweep_out_of_300_characters", [*SWEEP, "--out", "y" * 300], "too long")
    case("graph_out_over_its_mind_config", ["graph", "--mind-config", "c.toml", "--out", "c.toml"],
         "input")  # fmt: skip
    text("world_in_out/ladder_summary.json", '{"size": 20}\n')
    case("sweep_world_is_one_of_its_outputs",
         [*SWEEP, "--world", "world_in_out/ladder_summary.json", "--out", "world_in_out"],
         "an output never replaces an input")  # fmt: skip
    good = {"experiment": "ladder", "config": {}, "seed": 0, "wall_seconds": 0.0}
    line = json.dumps({**good, "key": "k", "result": {}})
    text("bad_last_line/ladder_runs.jsonl", f"{line}\n{line[:-1]}, oops}}\n")
    case("records_damaged_last_line", [*SWEEP, "--out", "bad_last_line"], "line 2")
    if write:
        key = _ladder_key()
        bad = {"abc": '"abc"', "nan": '{"life_expectancy": NaN}', "empty": "{}"}
        for name, result in bad.items():
            record = json.dumps({**good, "key": key, "result": "RESULT"})
            text(f"records_{name}/ladder_runs.jsonl", record.replace('"RESULT"', result) + "\n")
    problems = {"abc": "result is str", "nan": "not valid JSON", "empty": "result lacks"}
    for name, expect in problems.items():
        case(f"records_result_{name}", [*SWEEP, "--out", f"records_{name}"], f"line 1: {expect}")

    # --- values that size memory, bounded before they are allocated ------------------------
    text("madqrl_mind.toml", MADQRL_MIND)
    madqrl = [*RUN, "--mind-config", "madqrl_mind.toml"]
    views = {"replay_view_of_200m_rows": 200_000_000, "replay_view_of_2m_rows": 2_000_000}
    for name, rows in views.items():

        def viewed(r=rows) -> dict[str, bytes]:
            return {**bases["madqrl"], q_member: _torch_replay(bases["madqrl"][q_member], r)}

        checkpoint(
            name,
            viewed,
            "replay",
            madqrl,
        )
    checkpoint(
        "bdi_margin_3000",
        lambda: with_manifest(bases["deliberative"], set_everywhere("margin", 3000)),
        "margin",
        DELIBERATIVE,
    )
    checkpoint(
        "bdi_margin_256_over_the_world_limit",
        lambda: with_manifest(bases["deliberative"], set_everywhere("margin", 256)),
        "margin",
        DELIBERATIVE,
        env={"SMCA_LIMITS": "max_world_bytes=32MiB"},
    )
    world = [*RUN, "--config"]
    configs = {
        "world_radius_1000.toml": ("radius = 1000\nmax_radius = 1000\n", "max_radius"),
        "world_radius_300.toml": ("radius = 300\nmax_radius = 300\nrobots = 4\n", "max_radius"),
        "world_30m_by_1.toml": ("height = 30000000\nwidth = 1\nblock_fraction = 0.0\n", "height"),
        "world_size_string.toml": ('size = "20"\n', "size"),
        "world_energy_delta_nan.toml": ("[kinds.ore]\nenergy_delta = nan\n", "energy_delta"),
        "world_score_inf.toml": ("[kinds.ore]\nscore = inf\n", "score"),
        "world_energy_inf.toml": ("energy_start = inf\nenergy_cap = inf\n", "energy_start"),
        "world_food_abundance_inf.toml": ("food_abundance = inf\n", "food_abundance"),
        "world_food_abundance_1e30.toml": ("food_abundance = 1e30\n", "food_abundance"),
        "world_hazard_density_inf.toml": ("hazard_density = inf\n", "hazard_density"),
        "world_hazard_density_1e30.toml": ("hazard_density = 1e30\n", "hazard_density"),
        "world_respawn_rate_inf.toml": ("[kinds.ore]\nrespawn_rate = inf\n", "respawn_rate"),
        "world_respawn_rate_1e30.toml": ("[kinds.ore]\nrespawn_rate = 1e30\n", "respawn_rate"),
    }
    for name, (content, expect) in configs.items():
        text(name, content)
        case(name, [*world, name], expect)
    env = "from fungus_world.envs.{0} import {1}\n"
    case("radio_link_env_window_10_to_8", [], "window", python=(
        env.format("radio_link", "RadioLinkEnv") + "RadioLinkEnv(window=10**8)"))  # fmt: skip
    case("rgb_array_cell_pixels_1500", [], "cell_pixels", python=(
        env.format("classic", "FungusWorldEnv")
        + "FungusWorldEnv(render_mode='rgb_array', cell_pixels=1500)"))  # fmt: skip
    case("rgb_array_frame_over_the_limit", [], "cell_pixels", python=(
        env.format("classic", "FungusWorldEnv")
        + "FungusWorldEnv({'size': 1000}, render_mode='rgb_array', cell_pixels=64)"))  # fmt: skip

    def unused_member() -> dict[str, bytes]:
        arrays = learner_arrays(bases["learning"][q_member])
        inner = zip_bytes(
            [stored(k, v) for k, v in arrays.items()]
            + [Member("unused.npy", deflate_repeated(b"\0" * MiB, 40), 8, 40 * MiB, 0)]
        )
        return {**bases["learning"], q_member: inner}

    checkpoint("learner_with_an_unused_40mib_member", unused_member, "unused.npy",
               [*LEARNING, "--robots", "8"])  # fmt: skip

    # --- settings finite where they must be -------------------------------------------------
    for key, value in (
        ("e_high", float("inf")),
        ("path_cost", float("inf")),
        ("explore_value", float("nan")),
        ("unknown_penalty", float("inf")),
        ("score_values", {"ore": float("nan")}),
    ):
        checkpoint(
            f"bdi_{key}_{value if not isinstance(value, dict) else 'nan'}",
            lambda k=key, v=value: with_manifest(bases["deliberative"], set_everywhere(k, v)),
            key,
            DELIBERATIVE,
        )
    checkpoint(
        "default_controller_no_agent",
        lambda: with_manifest(
            bases["metacontrol"], set_parameter("affect_norms", "default_controller", "nobody")
        ),
        "default_controller",
        [*RUN, "--mind", "metacontrol"],
    )
    for name, version in (("float", 1.0), ("true", True)):
        checkpoint(
            f"manifest_version_{name}",
            lambda v=version: with_manifest(bases["learning"], lambda m: m.update(version=v)),
            "version",
        )

    # --- agents that fail in every way ------------------------------------------------------
    text("bad_agents.py", BAD_AGENTS)
    agents = {
        "RaisesRuntimeError": "RuntimeError",
        "RaisesKeyError": "KeyError",
        "Recurses": "RecursionError",
        "ExitsWhenBuilt": "SystemExit",
        "ExitsWhenAsked": "SystemExit",
        "RaisesSystemExitOne": "SystemExit",
        "AdjustsToNaN": "turn_probability",
        "AsksRadiusNaN": "perception_radius",
    }
    for agent, expect in agents.items():
        text(f"mind_{agent}.toml", _mind(f"bad_agents:{agent}"))
        case(f"agent_{agent}", [*RUN, "--mind-config", f"mind_{agent}.toml"], expect)
    text("mind_escape.toml", _mind("bad_agents:RaisesEscape", "\x1b[2Jesc\x1b[31m"))
    case("agent_name_and_message_with_escapes", [*RUN, "--mind-config", "mind_escape.toml"],
         "\\x1b[2Jesc")  # fmt: skip
    return cases
