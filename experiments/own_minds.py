"""A researcher's own minds (mind configs) in the ladder and the ladder map, beside the six
standard minds or instead of them, on the same seeds.

Each mind config becomes one more mind of the sweep, named by its ``name`` (or its file's
stem): its run configs carry the whole validated config, so a run's key changes when the
file does and an unchanged file resumes. Each is paired, seed by seed, against its
counterpart: the standard mind of its top layer (a config whose top layer is learning
against the standard learning mind), where that mind is in the sweep.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from smca_experiments.paired import paired_difference


@dataclass(frozen=True)
class OwnMind:
    """One mind config of the sweep."""

    label: str
    """Its name in the sweep's records and tables."""
    config: dict[str, Any]
    """The validated mind config (what its runs carry)."""
    counterpart: str
    """The standard mind of its top layer, which it is paired against."""
    source: str
    """The file it came from."""


def load_own_minds(paths: Sequence[str | Path], taken: Sequence[str] = ()) -> list[OwnMind]:
    """Read and check each mind config (every agent class found, the mind built once, its
    kinds known to the default world) before anything runs; labels must be distinct and
    not those of ``taken`` (the standard minds)."""
    from fungus_world.classic import FungusWorld, WorldConfig
    from smca.core import MindError
    from smca.core.agent import check_kind_names
    from smca.mindconfig import check_agent_types, load_mind_spec

    legend = FungusWorld(WorldConfig(robots=1), seed=0).legend
    out: list[OwnMind] = []
    used = set(taken)
    for path in paths:
        spec = load_mind_spec(path)
        try:
            check_agent_types(spec)
            mind = spec.build(seed=0)
            check_kind_names(mind.agents(), legend)
        except MindError as error:
            raise MindError(f"{path}: {error}") from None
        label = spec.name if spec.name != "custom" else Path(path).stem
        if label in used:
            raise MindError(
                f"{path}: the mind name {label!r} is taken (a standard mind or another "
                "--mind-config); give the config another name = ..."
            )
        used.add(label)
        out.append(OwnMind(label, spec.model_dump(mode="json"), mind.levels[-1], str(path)))
    return out


def own_run_configs(own: Sequence[OwnMind], base: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The run configs of the own minds (before seeds), beside the standard ones."""
    return [{"mind": m.label, "mind_config": m.config, **base} for m in own]


def builder(config: Mapping[str, Any]) -> Callable[..., Any] | None:
    """The mind builder of a run config that carries a ``mind_config`` (None otherwise):
    ``build(name, seed=, decision_costs=, charge_bypassed_layers=)``, the run's decision
    costs laid over the config's own and the run's charging rule (where it names one) in
    place of the config's, so an own mind pays by the rule its counterpart pays by."""
    if "mind_config" not in config:
        return None
    from smca.mindconfig import mind_spec_from_mapping

    spec = mind_spec_from_mapping(config["mind_config"], str(config["mind"]))

    def build(
        name: str,
        *,
        seed: Any = None,
        decision_costs: Mapping[str, float] | None = None,
        charge_bypassed_layers: bool | None = None,
    ):
        update: dict[str, Any] = {}
        if decision_costs:
            update["decision_costs"] = {**spec.decision_costs, **decision_costs}
        if charge_bypassed_layers is not None:
            update["charge_bypassed_layers"] = charge_bypassed_layers
        return spec.model_copy(update=update).build(seed=seed) if update else spec.build(seed=seed)

    return build


def own_comparisons(
    by_mind: Mapping[str, Mapping[int, Mapping[str, Any]]],
    own: Sequence[OwnMind],
    paired: Mapping[str, str],
) -> dict[str, dict[str, Any]]:
    """Each own mind against its counterpart over the seeds both ran: ``[label] =
    {against, metric: {diff, low, high, p, n, interval}}``; a mind whose counterpart is
    not in the sweep is left out."""
    out: dict[str, dict[str, Any]] = {}
    for mind in own:
        if mind.counterpart not in by_mind or mind.label not in by_mind:
            continue
        seeds = sorted(set(by_mind[mind.label]) & set(by_mind[mind.counterpart]))
        entry: dict[str, Any] = {"against": mind.counterpart, "source": mind.source}
        for metric, interval in paired.items():
            a = [float(by_mind[mind.label][s][metric]) for s in seeds]
            b = [float(by_mind[mind.counterpart][s][metric]) for s in seeds]
            entry[metric] = paired_difference(a, b, interval).as_dict()
        out[mind.label] = entry
    return out
