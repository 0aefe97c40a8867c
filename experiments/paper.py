"""The paper's experiment: MADQRL-SMCA against Q-Learning-SMCA and arms without learning.

Every arm (:data:`~fungus_world.link.ARMS`: ``madqrl``, ``qlearning``,
``qlearning-compact``, ``full-power``, ``random``) runs every seed of the link (the
paper's robots A and B) or the field (the agriculture field of section III), on the
same channels; learners persist across iterations (episodes of T slots). Each run
records per iteration the sums every metric is a ratio of (never means of ratios):

- ``radio_energy_efficiency``: delivered bits / (transmit energy + the energy of the
  moves the learners chose), bit/J; the headline;
- ``energy_efficiency``: delivered bits / the whole robots' energy, bit/J;
- ``delivery_ratio``: messages delivered / messages created (silence is not free);
- ``success_rate``: messages delivered / transmissions attempted (success per attempt);
- ``transmit_energy_j``, ``move_energy_j``, ``robot_energy_j``: the transmit energy, the
  energy of the learners' link moves and the whole robots' energy, apart (J per
  iteration);
- ``memory_bytes``: learner bytes at the iteration's end (learners that never acted are
  left out and flagged).

:mod:`smca_experiments.paper_summary` turns the records into per-arm intervals and paired
tests, :mod:`smca_experiments.paper_report` into the report and figures.
"""

from __future__ import annotations

import math
import platform
import resource
import time
from pathlib import Path
from typing import Any

from smca_experiments.paper_config import PaperExperiment
from smca_experiments.runner import run_sweep
from smca_experiments.specs import SEED_BATCH, RunSpec, make_specs, spawn_seeds

RUN_FUNCTION = "smca_experiments.paper:run_one"
BATCH_FUNCTION = "smca_experiments.paper:run_seeds"

COUNTS: tuple[str, ...] = (
    "delivered_bits",
    "radio_energy_j",
    "transmit_energy_j",
    "move_energy_j",
    "robot_energy_j",
    "messages_created",
    "messages_delivered",
    "attempts",
    "link_moves",
    "memory_bytes",
    "mean_power_level",
)
"""What a run records per iteration (sums over the iteration's slots; memory and power
level at its end / on average)."""


def learner_finite(learner: Any) -> bool:
    """Whether a learner's values are all finite (False: its SGD diverged)."""
    finite = getattr(learner, "finite", None)
    return bool(finite()) if finite is not None else True


def _link_run(settings: dict[str, Any], arm: str, seed: int, iterations: int) -> dict:
    from fungus_world.link import LinkConfig, run_link

    config = LinkConfig.from_mapping(settings)
    return _link_record(config, run_link(config, arm, seed, iterations), iterations)


def _link_record(config: Any, result: Any, iterations: int) -> dict:
    """What a link run records, from its :class:`~fungus_world.link.LinkResult`."""
    rows = [result.iteration(i) for i in range(iterations)]
    memory = result.memory_bytes_a + result.memory_bytes_b
    per = {
        "delivered_bits": [r["delivered_bits"] for r in rows],
        "radio_energy_j": [r["energy_j"] for r in rows],
        "transmit_energy_j": [r["transmit_energy_j"] for r in rows],
        "move_energy_j": [r["motion_energy_j"] for r in rows],
        "robot_energy_j": [r["robot_energy_j"] for r in rows],
        "messages_created": [r["messages_created"] for r in rows],
        "messages_delivered": [r["messages_delivered"] for r in rows],
        "attempts": [r["attempts"] for r in rows],
        "link_moves": [r["moves"] for r in rows],
        "memory_bytes": [int(m) for m in memory],
        "mean_power_level": [r["mean_power_level"] for r in rows],
    }
    learners = []
    for name, learner in zip(("A", "B"), result.learners, strict=True):
        if learner is None:
            continue
        breakdown = dict(learner.memory_breakdown())
        replay = getattr(learner, "replay", None)
        extra_learner: dict[str, Any] = {}
        if replay is not None:
            breakdown["replay_filled"] = int(replay.filled_bytes)
            extra_learner["transition_bytes"] = int(replay.transition_bytes)
            extra_learner["replay_capacity"] = replay.capacity
        learners.append(
            {
                "robot": name,
                "task": "transmitter" if name == "A" else "receiver",
                "agent": "power" if name == "A" else "mobility",
                "decisions": int(learner.steps),
                "acted": learner.steps > 0,
                "memory_bytes": int(learner.memory_bytes()),
                "memory_breakdown": breakdown,
                "finite": learner_finite(learner),
                "decisions_per_iteration": [config.slots] * iterations,
                **extra_learner,
            }
        )
    extra = {}
    if result.interferer_levels is not None:
        extra["interferer_level"] = [
            float(result.interferer_levels[i].mean()) for i in range(iterations)
        ]
    return {"per_iteration": per, "learners": learners, **extra}


def _field_run(settings: dict[str, Any], arm: str, seed: int, iterations: int) -> dict:
    from fungus_world.field import FieldConfig, run_field

    config = FieldConfig.from_mapping(settings)
    return _field_record(run_field(config, arm, seed=seed, iterations=iterations))


def _field_record(result: Any) -> dict:
    """What a field run records, from its :class:`~fungus_world.field.FieldResult`."""
    its = result.iterations
    per = {
        "delivered_bits": [m.delivered_bits for m in its],
        "radio_energy_j": [m.radio_energy_j for m in its],
        "robot_energy_j": [m.robot_energy_j for m in its],
        "messages_created": [m.messages_created for m in its],
        "messages_delivered": [m.messages_delivered for m in its],
        "attempts": [m.transmissions_attempted for m in its],
        "successes": [m.transmissions_succeeded for m in its],
        "transmit_energy_j": [m.transmit_energy_j for m in its],
        "move_energy_j": [m.move_energy_j for m in its],
        "repositions": [m.repositions for m in its],
        "mean_power_level": [m.mean_power_level for m in its],
        "link_moves": [m.link_moves for m in its],
        "memory_bytes": [int(b) for b in result.memory_bytes],
        "pipeline_completion": [m.pipeline_completion for m in its],
    }
    learners = []
    for j, record in enumerate(result.learners):
        record = dict(record)
        record["decisions_per_iteration"] = [int(v) for v in result.decisions[:, j]]
        learners.append(record)
    return {"per_iteration": per, "learners": learners}


def run_one(spec: RunSpec) -> dict[str, Any]:
    """One arm and one seed of the scenario, measured per iteration (a run whose config
    names a ``device`` other than the CPU: a batch of one seed, there)."""
    config = spec.config
    if config.get("device", "cpu") != "cpu":
        return run_seeds([spec])[0]
    cpu_started = time.process_time()
    started = time.perf_counter()
    run = _link_run if config["scenario"] == "link" else _field_run
    out = run(config["settings"], config["arm"], spec.seed, int(config["iterations"]))
    out["diverged"] = not all(x.get("finite", True) for x in out["learners"])
    out["cpu_seconds"] = time.process_time() - cpu_started
    out["wall_seconds"] = time.perf_counter() - started
    return out


def run_seeds(specs: list[RunSpec]) -> list[dict[str, Any]]:
    """:func:`run_one` for several seeds of one config, as one batch
    (:func:`fungus_world.link.run_link_seeds`, :func:`fungus_world.field.run_field_seeds`):
    each seed's record is the one :func:`run_one` gives it, but for the seconds, here its
    share of the batch's. A config's ``device`` ("cuda") places the link's stacked MADQRL
    networks on that GPU (the field's learners run on the CPU only)."""
    config = specs[0].config
    if any(spec.config != config for spec in specs):
        raise ValueError("the runs of one batch share one config (only their seeds differ)")
    device = config.get("device", "cpu")
    if config["scenario"] != "link" and device != "cpu":
        raise ValueError(f"device {device!r}: the field's learners run on the CPU only")
    cpu_started = time.process_time()
    started = time.perf_counter()
    iterations = int(config["iterations"])
    seeds = [spec.seed for spec in specs]
    if config["scenario"] == "link":
        from fungus_world.link import LinkConfig, run_link_seeds

        link = LinkConfig.from_mapping(config["settings"])
        results = run_link_seeds(link, config["arm"], seeds, iterations, device=device)
        outs = [_link_record(link, result, iterations) for result in results]
    else:
        from fungus_world.field import FieldConfig, run_field_seeds

        field = FieldConfig.from_mapping(config["settings"])
        results = run_field_seeds(field, config["arm"], seeds, iterations)
        outs = [_field_record(result) for result in results]
    cpu = (time.process_time() - cpu_started) / len(specs)
    wall = (time.perf_counter() - started) / len(specs)
    for out in outs:
        out["diverged"] = not all(x.get("finite", True) for x in out["learners"])
        out["cpu_seconds"] = cpu
        out["wall_seconds"] = wall
    return outs


def check_result(result: Any) -> str | None:
    """What the paper's summaries read of a stored run: per-iteration lists of finite
    numbers, one entry per iteration, and a list of learner records."""
    per, learners = result.get("per_iteration"), result.get("learners")
    if not isinstance(per, dict) or not per or not isinstance(learners, list):
        return "result without per-iteration metrics and learners"
    lengths = set()
    for name, values in per.items():
        if not isinstance(values, list) or not all(
            not isinstance(v, bool) and isinstance(v, int | float) and math.isfinite(v)
            for v in values
        ):
            return f"result per_iteration.{name} is not a list of finite numbers"
        lengths.add(len(values))
    if len(lengths) != 1:
        return "result per_iteration lists of different lengths"
    if not all(isinstance(entry, dict) for entry in learners):
        return "result learners are not tables"
    return None


LINK_LEARNING_READ: dict[str, tuple[str, ...]] = {
    "madqrl": ("madqrl",),
    "qlearning": ("qlearning",),
    "qlearning-compact": ("qlearning_compact",),
}
"""The learner settings each link arm reads (the arms without learning read none)."""


def arm_settings(scenario: str, arm: str, settings: dict[str, Any]) -> dict[str, Any]:
    """What of the scenario's settings an arm's run reads: in the link a learner arm keeps
    its own kind's learning settings and the epsilon schedules (the table over mu also
    MADQRL's window W, which it shares), an arm without learning none; so a changed
    setting reruns the arms that read it and only those."""
    if scenario != "link":
        return settings
    learning = settings["learning"]
    kept: dict[str, Any] = {}
    for key in LINK_LEARNING_READ.get(arm, ()):
        kept[key] = learning[key]
    if arm in LINK_LEARNING_READ:
        kept["transmitter_epsilon"] = learning["transmitter_epsilon"]
        kept["receiver_epsilon"] = learning["receiver_epsilon"]
    if arm == "qlearning":
        kept["madqrl"] = {"window": learning["madqrl"]["window"]}
    return {**settings, "learning": kept}


def paper_specs(experiment: PaperExperiment, device: str = "cpu") -> list[RunSpec]:
    """Every arm with every seed; the config holds the settings the arm reads, so a
    changed setting is a different run for the arms that read it (and a resumed sweep
    reruns those). A ``device`` other than the CPU is named in the configs: a GPU's
    networks agree with the CPU's to float rounding only, so its runs are runs of their
    own."""
    from smca_experiments.claims import check_development_root

    check_development_root(experiment.root_seed)
    settings = experiment.scenario_config().model_dump(mode="json")
    configs = [
        {
            "scenario": experiment.scenario,
            "preset": experiment.preset,
            "arm": arm,
            "iterations": experiment.last_iteration,
            "settings": arm_settings(experiment.scenario, arm, settings),
            **({} if device == "cpu" else {"device": device}),
        }
        for arm in experiment.arms
    ]
    return make_specs("paper", configs, spawn_seeds(experiment.root_seed, experiment.seeds))


def versions() -> dict[str, str]:
    """The versions the results were made with."""
    import importlib.metadata as metadata

    out = {"python": platform.python_version(), "platform": platform.platform()}
    for package in ("numpy", "torch", "pydantic", "smca"):
        try:
            out[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            out[package] = "not installed"
    return out


def run_paper(
    out: Path,
    experiment: PaperExperiment,
    *,
    quick: bool = False,
    executor: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
    seed_batch: int = SEED_BATCH,
    device: str = "cpu",
) -> dict[str, Any]:
    """Run (or resume) the sweep into ``out``; write the summary, report and figures.
    ``seed_batch`` seeds of one arm run as one batch (:func:`run_seeds`; 1: one at a
    time); the records are the same either way, so a sweep resumes under any batch.
    ``device`` "cuda" runs the link's MADQRL networks on the GPU (see
    :func:`paper_specs`)."""
    from smca_experiments.field_report import field_summary
    from smca_experiments.paper_report import write_outputs
    from smca_experiments.paper_summary import summarise_paper

    started = time.perf_counter()
    cpu_started = _cpu_seconds()
    out.mkdir(parents=True, exist_ok=True)
    records = run_sweep(
        RUN_FUNCTION,
        paper_specs(experiment, device),
        out / "paper_runs.jsonl",
        executor=executor,
        workers=workers,
        address=address,
        progress=progress,
        check_result=check_result,
        seed_batch=seed_batch,
        batch_function=BATCH_FUNCTION,
    )
    summary = summarise_paper(records, experiment)
    if experiment.scenario == "field":
        summary["field"] = field_summary(records, experiment.arms, experiment.iterations)
    summary["meta"] = {
        "quick": quick,
        "seed_batch": seed_batch,
        "device": device,
        "experiment": experiment.model_dump(mode="json"),
        "settings": experiment.scenario_config().model_dump(mode="json"),
        "versions": versions(),
        "wall_seconds": time.perf_counter() - started,
        "cpu_seconds_this_call": _cpu_seconds() - cpu_started,
        "run_cpu_seconds": float(sum(r["result"]["cpu_seconds"] for r in records)),
        "run_wall_seconds": float(sum(r["result"]["wall_seconds"] for r in records)),
        "machine": "2-core development machine shared with other work (wall times vary)",
    }
    if quick:
        from smca_experiments.formatting import QUICK_VERDICT

        for claim in summary.get("claims", {}).values():  # a quick run decides nothing
            for row in claim["at"].values():
                row["verdict"] = QUICK_VERDICT
            claim["overall"] = QUICK_VERDICT
    write_outputs(out, summary)
    return summary


def _cpu_seconds() -> float:
    """User + system CPU seconds of this process and its finished children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime
