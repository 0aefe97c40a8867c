"""The SMCA ladder: each cumulative mind in the classic world, over many seeds.

Reflexive, reactive, deliberative, ... metacognition: each mind is the one below plus
its own layer. For each mind and seed one robot lives in a classic world (the default
one, or any world config) until it dies or the cycles run out; we compare life
expectancy, resources collected, efficiency (collected value / available value) and
decision cost, with the mean and 95% interval over seeds, and each mind against the one
below it, paired over the same seeds. Whether higher layers do better is measured, not
assumed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from smca_experiments.own_minds import OwnMind, own_comparisons, own_run_configs
from smca_experiments.own_minds import builder as own_builder
from smca_experiments.paired import paired_difference
from smca_experiments.records import check_number_fields
from smca_experiments.report import Measure, summarise, write_csv, write_json
from smca_experiments.runner import run_sweep
from smca_experiments.specs import SEED_BATCH, RunSpec, make_specs, spawn_seeds

from smca.core.mind import CHARGE_BYPASSED_LAYERS

RUN_FUNCTION = "smca_experiments.ladder:run_one"
MEASURES: tuple[Measure, ...] = (
    Measure("life_expectancy", "life expectancy (cycles)", "life (cycles)"),
    Measure("resources_collected", "resources collected", "resources"),
    Measure("efficiency", "efficiency (collected / available)", "efficiency", "proportion"),
    Measure("decision_cost", "decision cost (energy)", "decision cost"),
)


BATCH_FUNCTION = "smca_experiments.ladder:run_seeds"
"""Several seeds of one ladder config as one batch (:func:`run_seeds`)."""


def run_one(spec: RunSpec) -> dict[str, Any]:
    """One robot with mind ``spec.config["mind"]`` in the classic world, one seed.

    A mind that learns (see :func:`smca.minds.learns`) first lives ``train_episodes``
    lives in other worlds (seeded from the run's seed), keeping what its learner and
    K-lines learned; a mind that keeps nothing between lives goes straight to the
    measured life, which is the same either way. In the measured life learners act on
    what they learned, without exploring (``explore_when_measured`` keeps their
    exploration on); they still learn from it. ``decision_costs`` (energy per consulted
    layer, by level) replaces the minds' defaults where given; ``charge_bypassed_layers``
    is the minds' charging rule (absent: the default); ``controller`` (``hold``, ``view``)
    changes the controller learners' settings."""
    return run_seeds([spec])[0]


def run_seeds(specs: Sequence[RunSpec]) -> list[dict[str, Any]]:
    """:func:`run_one` for each of ``specs`` (one config, any seeds), as one batch: each
    life of every seed's robot is lived in one stack of worlds (the seeds' worlds stepped
    and their minds decided together, :func:`fungus_world.classic.run_worlds`), which
    gives each seed exactly the record :func:`run_one` gives it."""
    minds, worlds = trained_minds(specs)
    return [measured(metrics) for metrics in live(worlds, minds, specs[0].config["cycles"])]


def trained_mind(spec: RunSpec, build: Callable[..., Any] | None = None) -> tuple[Any, Any]:
    """The mind of ``spec``, trained as :func:`run_one` says and reset for the measured
    life, and the measured life's fresh world. ``build(name, seed=, decision_costs=,
    charge_bypassed_layers=)`` makes the mind (default :func:`smca.minds.build_mind`)."""
    minds, worlds = trained_minds([spec], build)
    return minds[0], worlds[0]


def trained_minds(
    specs: Sequence[RunSpec], build: Callable[..., Any] | None = None
) -> tuple[list[Any], list[Any]]:
    """:func:`trained_mind` for several seeds of one config: their training lives lived
    side by side, one stack of worlds per life."""
    import numpy as np

    from fungus_world.classic import FungusWorld, WorldConfig
    from smca.minds import build_mind, learns

    config = specs[0].config
    if any(spec.config != config for spec in specs):
        raise ValueError("the runs of one batch share one config (only their seeds differ)")
    world_config = WorldConfig.from_mapping({**config.get("world", {}), "robots": 1})
    build = build or own_builder(config) or build_mind
    minds, mind_seeds, training = [], [], []
    for spec in specs:
        children = np.random.SeedSequence(spec.seed).spawn(1 + config["train_episodes"])
        mind_seed, *episodes = (int(child.generate_state(1)[0]) for child in children)
        mind = build(
            config["mind"],
            seed=mind_seed,
            decision_costs=config.get("decision_costs"),
            charge_bypassed_layers=config.get("charge_bypassed_layers"),
        )
        _override_controllers(mind, config.get("controller", {}))
        minds.append(mind)
        mind_seeds.append(mind_seed)
        training.append(episodes)
    if learns(minds[0]):
        for episodes in zip(*training, strict=True):
            worlds = [FungusWorld(world_config, seed=episode) for episode in episodes]
            for mind, episode in zip(minds, episodes, strict=True):
                mind.reset(seed=episode)
            live(worlds, minds, config["cycles"])
        if not config.get("explore_when_measured", False):
            for mind in minds:
                _stop_exploring(mind)
    worlds = [FungusWorld(world_config, seed=spec.seed) for spec in specs]
    for mind, mind_seed in zip(minds, mind_seeds, strict=True):
        mind.reset(seed=mind_seed)
    return minds, worlds


def live(worlds: Sequence[Any], minds: Sequence[Any], cycles: int) -> list[Any]:
    """One life of ``minds[w]`` (one robot) in each of ``worlds``, run as one batch; the
    metrics of each (one world: ``run_minds``, as a run of one seed always went)."""
    import warnings

    from fungus_world.classic import WorldsSimulation
    from fungus_world.hosting import run_minds
    from smca.batch import BatchWarning

    if len(worlds) == 1:
        return [run_minds(worlds[0], [minds[0]], cycles)]
    with warnings.catch_warnings():  # minds decided robot by robot make the same runs
        warnings.simplefilter("ignore", BatchWarning)
        simulation = WorldsSimulation(worlds, [[mind] for mind in minds], record=False)
    metrics = simulation.run(cycles)
    simulation.end()
    return metrics


def measured(metrics: Any) -> dict[str, Any]:
    """A measured life's record (one robot)."""
    robot = metrics.robots[0]
    return {
        "life_expectancy": robot.life_expectancy,
        "resources_collected": int(sum(robot.resources_collected.values())),
        "score": robot.score,
        "efficiency": metrics.efficiency,
        "decision_cost": robot.decision_cost,
        "mean_energy": robot.mean_energy,
        "bad_fungus_eaten": robot.bad_fungus_eaten,
        "cycles_diseased": robot.cycles_diseased,
        "fungus_eaten": int(sum(robot.fungus_eaten.values())),
        "survived": robot.alive,
    }


def _override_controllers(mind, changes: Mapping[str, Any]) -> None:
    """Set ``changes`` (``hold``, ``view``) on the mind's controller learners, to measure a
    mind with one of its defaults changed."""
    from smca.learning.controller import VIEW_CLASSES, ControllerLearner

    unknown = set(changes) - {"hold", "view"}
    if unknown:
        raise ValueError(f"controller settings must be hold or view, got {sorted(unknown)}")
    if changes.get("view", "desire") not in VIEW_CLASSES:
        raise ValueError(f"view must be one of {', '.join(VIEW_CLASSES)}")
    for agent in mind.agents():
        if isinstance(agent, ControllerLearner):
            for name, value in changes.items():
                setattr(agent, name, value)


def _stop_exploring(mind) -> None:
    from smca.learning.agent import LearningAgent

    for agent in mind.agents():
        if isinstance(agent, LearningAgent):
            agent.epsilon = 0.0


PAIRED: dict[str, str] = {"life_expectancy": "t", "efficiency": "t"}
"""The metrics each mind is paired on against the one below, and the method (interval and
p together, :mod:`smca_experiments.paired`) each takes."""

CHECK_RESULT = check_number_fields(tuple(dict.fromkeys([*(m.key for m in MEASURES), *PAIRED])))
"""What a stored result must hold for the summaries: every measure, a finite number."""


def ladder_specs(
    minds: Sequence[str],
    seeds: int,
    cycles: int,
    root_seed: int,
    train_episodes: int = 0,
    world: Mapping[str, Any] | None = None,
    extra: Mapping[str, Any] | None = None,
    experiment: str = "ladder",
    charge_bypassed_layers: bool = CHARGE_BYPASSED_LAYERS,
    own: Sequence[OwnMind] = (),
) -> list[RunSpec]:
    """One spec per mind and seed (``own``: mind configs of one's own, beside the standard
    ``minds``, on the same seeds); ``world`` (a world config mapping) is left out of the
    configs when empty, so the default world's runs keep their keys. The charging rule is
    always in the config, so a record says which rule made it and a resumed sweep never
    takes a record made under the other; own minds are charged by the same rule."""
    from smca_experiments.claims import check_development_root

    check_development_root(root_seed)
    base: dict[str, Any] = {
        "cycles": cycles,
        "train_episodes": train_episodes,
        "charge_bypassed_layers": charge_bypassed_layers,
        **(extra or {}),
    }
    if world:
        base["world"] = dict(world)
    configs = [{"mind": mind, **base} for mind in minds] + own_run_configs(own, base)
    return make_specs(experiment, configs, spawn_seeds(root_seed, seeds))


def paired_comparisons(
    by_mind: Mapping[str, Mapping[int, Mapping[str, Any]]], minds: Sequence[str]
) -> dict[str, dict[str, dict[str, Any]]]:
    """Each mind against the one below it: ``[upper][metric] = {diff, low, high, p, n, sd,
    d_z, method, interval}``, paired over the seeds both have (in seed order)."""
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for lower, upper in zip(minds[:-1], minds[1:], strict=True):
        seeds = sorted(set(by_mind[upper]) & set(by_mind[lower]))
        out[upper] = {}
        for metric, interval in PAIRED.items():
            a = [float(by_mind[upper][s][metric]) for s in seeds]
            b = [float(by_mind[lower][s][metric]) for s in seeds]
            out[upper][metric] = paired_difference(a, b, interval).as_dict()
    return out


def correct_family(comparisons: Mapping[str, Mapping[str, dict[str, Any]]]) -> None:
    """Holm's p and the BH q over every comparison of ``comparisons``, one family."""
    from smca_experiments.multiplicity import benjamini_hochberg, holm

    tests = [test for metrics in comparisons.values() for test in metrics.values()]
    p = [float("nan") if t["p"] is None else t["p"] for t in tests]
    for test, p_holm, q_bh in zip(tests, holm(p), benjamini_hochberg(p), strict=True):
        test["p_holm"], test["q_bh"] = p_holm, q_bh


def by_mind_and_seed(records: Sequence[Mapping[str, Any]]) -> dict[str, dict[int, Any]]:
    out: dict[str, dict[int, Any]] = {}
    for record in records:
        out.setdefault(record["config"]["mind"], {})[int(record["seed"])] = record["result"]
    return out


def run_ladder(
    out: Path,
    *,
    minds: Sequence[str] | None = None,
    seeds: int = 30,
    cycles: int = 500,
    train_episodes: int = 10,
    root_seed: int = 0,
    world: Mapping[str, Any] | None = None,
    decision_costs: Mapping[str, float] | None = None,
    own_minds: Sequence[OwnMind] = (),
    executor: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
    seed_batch: int = SEED_BATCH,
) -> dict[str, Any]:
    """Run (or resume) the ladder sweep into ``out`` and write its summary files.

    ``minds``: the standard minds (default: all six; ``[]`` for none, with ``own_minds``);
    ``own_minds``: mind configs of one's own, run on the same seeds and each paired
    against the standard mind of its top layer (:mod:`smca_experiments.own_minds`);
    ``world`` is a world config mapping (default: the default world); ``decision_costs``
    (energy per consulted layer, by level) replaces the minds' defaults where given;
    ``seed_batch`` seeds of one mind run as one batch (:func:`run_seeds`; 1: one at a
    time), which changes no record."""
    from smca.minds import LADDER

    minds = list(LADDER if minds is None else minds)
    if not minds and not own_minds:
        raise ValueError("the ladder needs at least one mind")
    out.mkdir(parents=True, exist_ok=True)
    extra = {"decision_costs": dict(decision_costs)} if decision_costs else None
    specs = ladder_specs(
        minds, seeds, cycles, root_seed, train_episodes, world, extra, own=own_minds
    )
    records = run_sweep(
        RUN_FUNCTION,
        specs,
        out / "ladder_runs.jsonl",
        executor=executor,
        workers=workers,
        address=address,
        progress=progress,
        check_result=CHECK_RESULT,
        seed_batch=seed_batch,
        batch_function=BATCH_FUNCTION,
    )
    names = [*minds, *(m.label for m in own_minds)]
    groups = {mind: [r["result"] for r in records if r["config"]["mind"] == mind] for mind in names}
    summary = summarise(groups, MEASURES)
    by_mind = by_mind_and_seed(records)
    comparisons = paired_comparisons(by_mind, minds) if seeds >= 2 and len(minds) > 1 else {}
    correct_family(comparisons)
    own = own_comparisons(by_mind, own_minds, PAIRED) if seeds >= 2 else {}
    meta = {
        "experiment": "ladder",
        "seeds": seeds,
        "cycles": cycles,
        "train_episodes": train_episodes,
        "root_seed": root_seed,
        "world": dict(world or {}),
        "decision_costs": dict(decision_costs or {}),
        "own_minds": {m.label: {"source": m.source, "against": m.counterpart} for m in own_minds},
        "intervals": {
            "minds": "95%: Student-t; efficiency: percentile bootstrap (10000 resamples)",
            "comparisons": "paired over seeds: 95% Student-t interval and two-sided paired "
            "t-test (one method for both); p_holm and q_bh over the ladder's family (every "
            "mind against the one below, both metrics)",
            **(
                {
                    "own_comparisons": "each own mind against its counterpart: the same paired "
                    "t, outside the family, p uncorrected"
                }
                if own_minds
                else {}
            ),
        },
    }
    results = {"minds": summary, "comparisons": comparisons, "own_comparisons": own}
    write_json(out / "ladder_summary.json", {**meta, **results})
    write_csv(out / "ladder_summary.csv", "mind", summary, MEASURES)
    from smca_experiments.plots import grouped_bars

    grouped_bars(
        out / "ladder.png",
        summary,
        MEASURES,
        title=f"SMCA ladder in the classic world, up to {cycles} cycles per life",
        caption=f"Mean and 95% interval over n = {seeds} seeds per mind, the same seeds for "
        "every mind (Student-t; efficiency: percentile bootstrap). No test is drawn, so no "
        "correction applies; the paired comparisons are in ladder_summary.json.",
    )
    return {**meta, **results, "out": str(out)}
