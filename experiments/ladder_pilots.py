"""The pilots behind the ladder map's grid: short runs on seeds the map does not use.

Before the committed map ran, these pilots asked why the learning and metacontrol layers
won nowhere: how often the controller learner overrules its BDI layer, how often each
affect norm fires and whether the BDI layer's own dominant desire already picks the
same agent, and what the value learner and a learner that keeps exploring change. Every
pilot is reported (EXPERIMENTS.md, the ladder map's pilots), whether or not its
condition went into the grid.

    python -m smca_experiments.ladder_pilots [OUT]   # default experiments/results/ladder_pilots

Each record is a measured life as :func:`smca_experiments.ladder.run_one` gives it, plus
``training_choices`` and ``epsilon_after_training`` (see :func:`_training`), ``choices``
(the controller's defer / override choices) and ``norms`` (cycles each norm fired;
``agrees``: cycles a firing norm picked the agent of the BDI layer's own desire).
"""

from __future__ import annotations

import sys
from collections import Counter
from pathlib import Path
from typing import Any

from smca_experiments.ladder import PAIRED, by_mind_and_seed, measured, trained_mind
from smca_experiments.paired import paired_difference
from smca_experiments.report import write_json
from smca_experiments.runner import run_sweep
from smca_experiments.specs import RunSpec, make_specs

SEEDS: tuple[int, ...] = tuple(range(9000, 9008))
"""Eight seeds outside the map's (which are split from root seed 0)."""

REVALUED = {"kinds": {"ore": {"score": 5.0}, "golden_ore": {"score": 1.0}}}
FAMINE_HAZARD = {"hazard_density": 4.0, "shifts": [{"cycle": 80, "food_regrowth": 0.0}]}

PILOTS: dict[str, dict[str, Any]] = {
    "default": {"minds": ["deliberative", "learning", "metacontrol"]},
    "revalued": {
        "world": REVALUED,
        "minds": ["deliberative", "deliberative+values", "learning", "metacontrol"],
    },
    "revalued_hunger_0.5": {
        "world": REVALUED,
        "minds": ["learning", "metacontrol"],
        "norms": {"hunger_threshold": 0.5},
    },
    "famine_hazard": {"world": FAMINE_HAZARD, "minds": ["learning", "metacontrol"]},
    "exploring": {
        "minds": ["deliberative", "learning", "metacontrol"],
        "explore_when_measured": True,
    },
}
"""Each pilot: its world, the minds compared (each against the one before it in the
list), and run settings. ``deliberative+values`` is the deliberative mind with only the
value learner above it; ``norms`` sets affect-norm thresholds."""


def build_pilot_mind(
    name: str, *, seed: int, decision_costs=None, charge_bypassed_layers=None, norms=None
):
    from smca.core import Layer, Mind
    from smca.learning import ValueLearner
    from smca.metacontrol import AffectNorms
    from smca.minds import build_mind, standard_layer

    if name == "deliberative+values":
        layers = [standard_layer(level) for level in ("reflexive", "reactive", "deliberative")]
        mind = Mind([*layers, Layer("learning", [ValueLearner()])], name=name, seed=seed)
    else:
        mind = build_mind(
            name,
            seed=seed,
            decision_costs=decision_costs,
            charge_bypassed_layers=charge_bypassed_layers,
        )
    for agent in mind.agents():
        if isinstance(agent, AffectNorms):
            for key, value in (norms or {}).items():
                setattr(agent, key, value)
    return mind


def pilot_one(spec: RunSpec) -> dict[str, Any]:
    """One measured life of a pilot, with the controller's and the norms' counts."""
    from fungus_world.hosting import run_minds

    norms = spec.config.get("norms")
    mind, world = trained_mind(spec, lambda name, **kw: build_pilot_mind(name, norms=norms, **kw))
    trained = _training(mind)
    choices: Counter[str] = Counter()
    fired: Counter[str] = Counter()
    _count(mind, choices, fired)
    result = measured(run_minds(world, [mind], spec.config["cycles"]))
    return {**result, **trained, "choices": dict(choices), "norms": dict(fired)}


def _training(mind) -> dict[str, Any]:
    """How many choices the controller learned from in training, and the epsilon the
    measured life starts with (0 unless ``explore_when_measured``; then the epsilon the
    training lives left it)."""
    from smca.learning.controller import ControllerLearner

    for agent in mind.agents():
        if isinstance(agent, ControllerLearner):
            learner = agent.learner
            return {
                "training_choices": getattr(learner, "steps", None),
                "epsilon_after_training": getattr(learner, "current_epsilon", None),
            }
    return {}


def _count(mind, choices: Counter[str], fired: Counter[str]) -> None:
    """Wrap the mind's controller and norms so that the measured life counts their work."""
    from smca.deliberative.deliberation import deliberate
    from smca.learning.controller import DEFER, ControllerLearner
    from smca.learning.values import bdi_parameters
    from smca.metacontrol import AffectNorms
    from smca.metacontrol.affect import update_affect

    for agent in mind.agents():
        if isinstance(agent, ControllerLearner):
            choose = agent.choose

            def counted_choice(observation, percept, state, choose=choose, agent=agent):
                action = choose(observation, percept, state)
                choices["defer" if agent.options[action] == DEFER else "override"] += 1
                return action

            agent.choose = counted_choice
        if isinstance(agent, AffectNorms):
            propose = agent.propose

            def counted_norm(percept, state, propose=propose, agent=agent):
                affect = state.memory.get("affect") or update_affect(percept, state)
                controller, why = agent.norm(affect)
                label = why.split(" ", 1)[0]
                fired[label] += 1
                if label != "content":
                    desire = deliberate(percept, state, bdi_parameters(state)).choice.desire
                    fired["agrees"] += controller == f"bdi_{desire}"
                return propose(percept, state)

            agent.propose = counted_norm


def run_pilots(out: Path) -> dict[str, Any]:
    specs = []
    for name, pilot in PILOTS.items():
        base = {"pilot": name, "cycles": 500, "train_episodes": 10}
        base |= {k: v for k, v in pilot.items() if k != "minds"}
        specs += make_specs("ladder_pilot", [{"mind": m, **base} for m in pilot["minds"]], SEEDS)
    records = run_sweep(
        "smca_experiments.ladder_pilots:pilot_one", specs, out / "pilots_runs.jsonl", progress=False
    )
    summary: dict[str, Any] = {
        "seeds": list(SEEDS),
        "intervals": "mean over seeds; paired: 95% Student-t interval and two-sided paired t-test",
        "pilots": {},
    }
    for name, pilot in PILOTS.items():
        mine = [r for r in records if r["config"]["pilot"] == name]
        by_mind = by_mind_and_seed(mine)
        minds = pilot["minds"]
        entry: dict[str, Any] = {k: v for k, v in pilot.items() if k != "minds"}
        entry["minds"] = {m: _mean_counts(list(by_mind[m].values())) for m in minds}
        entry["paired"] = {
            f"{upper} - {lower}": {
                metric: paired_difference(
                    [float(by_mind[upper][s][metric]) for s in SEEDS],
                    [float(by_mind[lower][s][metric]) for s in SEEDS],
                    interval,
                ).as_dict()
                for metric, interval in PAIRED.items()
            }
            for lower, upper in zip(minds[:-1], minds[1:], strict=True)
        }
        summary["pilots"][name] = entry
    write_json(out / "pilots.json", summary)
    return summary


def _mean_counts(results: list[dict[str, Any]]) -> dict[str, Any]:
    n = len(results)
    out: dict[str, Any] = {"n": n}
    for key in ("life_expectancy", "efficiency", "decision_cost", "training_choices",
                "epsilon_after_training"):  # fmt: skip
        if all(r.get(key) is not None for r in results):
            out[key] = round(sum(float(r[key]) for r in results) / n, 4)
    for key in ("choices", "norms"):
        total: Counter[str] = Counter()
        for r in results:
            total.update(r[key])
        out[key] = dict(total)
    return out


if __name__ == "__main__":
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("experiments/results/ladder_pilots")
    folder.mkdir(parents=True, exist_ok=True)
    run_pilots(folder)
