"""Confirm the registered claims on the confirmation root: runs, tests, corrections, verdicts.

Every claim selected runs its two minds or arms on the first n seeds of the confirmation
root (n its family's), through the same run functions as the ladder and the paper
experiments; the runs go to one resumable, locked sweep (``confirm_runs.jsonl``), every
record carrying its family's name and the hash of the family's definition
(:func:`~smca_experiments.claims.family_hash`). Records of a family whose definition is
unchanged are reused, whatever else in the registry changed (and its claims are reported
again, whether selected or not); a folder holding records of a family whose definition
changed is refused. Per claim: the paired difference a - b with the
family's method (interval and p together), the difference as % of b's mean, d_z, and,
within its family, Holm's adjusted p and the Benjamini-Hochberg q. A claim of the family
that was not run this time counts as p = 1, so a partial run never corrects over fewer
claims than were declared. The verdict follows from the registry alone:

- ``confirmed``: Holm's p below the family's alpha, and a - b in the declared direction;
- ``reversed``: Holm's p below alpha, and a - b the other way;
- ``not confirmed``: anything else.

An equivalence claim (a - b within +-margin) takes its p from two one-sided tests
(:func:`~smca_experiments.paired.equivalence_p`) and is confirmed where Holm's p is
below alpha; it is never reversed.

A difference that is the same nonzero value on every seed (a learner's bytes, say) is
reported as deterministic: no test, no p; its sign decides, and the family's correction
leaves it out, as it would a p of 0.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from smca_experiments.claims import (
    Claim,
    Registry,
    family_hashes,
    load_registry,
    registry_identity,
)
from smca_experiments.specs import RunSpec, spawn_seeds

from smca.core.errors import SmcaError

RUN_FUNCTION = "smca_experiments.confirm:run_one"
BATCH_FUNCTION = "smca_experiments.confirm:run_seeds"
RUNS = "confirm_runs.jsonl"


class RegistryMismatchError(SmcaError, ValueError):
    """The results folder holds records made under another registry."""


def run_one(spec: RunSpec) -> dict[str, Any]:
    """One mind or arm of one claim's experiment on one confirmation seed."""
    if spec.config["experiment"].startswith("paper"):
        from smca_experiments.paper import run_one as paper_run

        return paper_run(spec)
    from smca_experiments.ladder import run_one as ladder_run

    return ladder_run(spec)


def run_seeds(specs: Sequence[RunSpec]) -> list[dict[str, Any]]:
    """:func:`run_one` for several seeds of one config, as one batch: a ladder claim's
    (:func:`smca_experiments.ladder.run_seeds`) and a paper claim's
    (:func:`smca_experiments.paper.run_seeds`: the link's and the field's seeds batched)."""
    if specs[0].config["experiment"].startswith("paper"):
        from smca_experiments.paper import run_seeds as paper_seeds

        return paper_seeds(list(specs))
    from smca_experiments.ladder import run_seeds as ladder_seeds

    return ladder_seeds(specs)


# -- the runs a claim needs -----------------------------------------------------------


def _ladder_configs(claim: Claim, registry: Registry, folder: Path) -> list[dict[str, Any]]:
    from smca_experiments.ladder_map import load_grid

    settings = registry.settings(claim.experiment)
    grid = load_grid(folder / settings.grid)
    conditions = {c.name: c for c in grid.conditions}
    if claim.condition not in conditions:
        raise ValueError(f"claims.{claim.id}: no condition {claim.condition!r} in {settings.grid}")
    condition = conditions[claim.condition]
    from smca.core.mind import CHARGE_BYPASSED_LAYERS

    base: dict[str, Any] = {
        "experiment": "ladder",
        "condition": condition.name,
        "cycles": settings.cycles,
        "train_episodes": settings.train_episodes,
        "charge_bypassed_layers": CHARGE_BYPASSED_LAYERS,
    }
    if condition.world:
        base["world"] = dict(condition.world)
    if condition.decision_costs:
        base["decision_costs"] = dict(condition.decision_costs)
    if condition.explore_when_measured:
        base["explore_when_measured"] = True
    return [{**base, "mind": mind} for mind in claim.arms]


def _paper_configs(claim: Claim, registry: Registry, folder: Path) -> list[dict[str, Any]]:
    from smca_experiments.paper_config import PaperExperiment

    settings = registry.settings(claim.experiment)
    config = str(folder / settings.config) if settings.config else None
    experiment = PaperExperiment.load(
        config,
        {
            "scenario": claim.scenario,
            "preset": settings.preset,
            "iterations": [claim.iteration],
            "arms": list(claim.arms),
        },
    )
    scenario = experiment.scenario_config().model_dump(mode="json")
    return [
        {
            "experiment": claim.experiment,
            "scenario": claim.scenario,
            "preset": experiment.preset,
            "arm": arm,
            "iterations": claim.iteration,
            "settings": scenario,
        }
        for arm in claim.arms
    ]


def claim_configs(claim: Claim, registry: Registry, folder: Path) -> list[dict[str, Any]]:
    """The run configs of a claim's a, b and any bound (without seed and family hash)."""
    if claim.experiment.startswith("paper"):
        return _paper_configs(claim, registry, folder)
    return _ladder_configs(claim, registry, folder)


def confirmation_specs(
    claims: Sequence[Claim], registry: Registry, folder: Path, hashes: Mapping[str, str]
) -> tuple[list[RunSpec], dict[str, tuple[RunSpec, ...]]]:
    """Every distinct run the claims need, and each claim's runs, arm after arm in the
    order of ``claim.arms`` (a's seeds, then b's, then any bound's); each run's config
    names its family and the family's hash (``hashes``)."""
    specs: dict[str, RunSpec] = {}
    by_claim: dict[str, tuple[RunSpec, ...]] = {}
    root = registry.seeds.confirmation_root
    for claim in claims:
        n = registry.families[claim.family].n
        seeds = spawn_seeds(root, n)
        tag = {"family": claim.family, "family_hash": hashes[claim.family]}
        mine = []
        for config in claim_configs(claim, registry, folder):
            for seed in seeds:
                spec = RunSpec("confirm", {**config, **tag}, seed)
                spec = specs.setdefault(spec.key, spec)
                mine.append(spec)
        by_claim[claim.id] = tuple(mine)
    return list(specs.values()), by_claim


# -- the analysis ---------------------------------------------------------------------


def claim_values(claim: Claim, record: Mapping[str, Any]) -> float:
    """A claim's endpoint in one run's result."""
    result = record["result"]
    if claim.experiment.startswith("paper"):
        from smca_experiments.paper_summary import metric_value

        start = claim.first_iteration - 1
        return metric_value(result["per_iteration"], claim.metric, start, claim.iteration)
    return float(result[claim.metric])


def verdict(
    diff: float,
    p_holm: float | None,
    direction: str,
    alpha: float,
    deterministic: bool = False,
    margin: float | None = None,
) -> str:
    """The registry's rule: see the module docstring. A deterministic difference (the
    same value on every seed) has no test: its sign decides, or for an equivalence claim
    whether it lies within the margin."""
    if direction == "equivalent":
        if margin is None:
            raise ValueError("an equivalence verdict needs the claim's margin")
        if deterministic:
            return "confirmed" if abs(diff) < margin else "not confirmed"
        return "confirmed" if p_holm is not None and p_holm < alpha else "not confirmed"
    if deterministic:
        if diff == 0:
            return "not confirmed"
    elif p_holm is None or not p_holm < alpha:
        return "not confirmed"
    agrees = diff > 0 if direction == "greater" else diff < 0
    return "confirmed" if agrees else "reversed"


def analyse_claim(
    claim: Claim,
    registry: Registry,
    a: Sequence[float],
    b: Sequence[float],
    bound: Sequence[float] | None = None,
) -> dict[str, Any]:
    """The paired test of a against the claim's reference (b, or b + share (bound - b)
    where the claim names a bound), with the family's method."""
    from smca_experiments.paired import equivalence_p, paired_difference

    family = registry.families[claim.family]
    reference = claim.reference(b, bound)
    test = paired_difference(a, reference, family.method).as_dict()
    extra: dict[str, Any] = {}
    if claim.margin is not None and test["method"] != "deterministic":
        extra = {"margin": claim.margin, "p_difference": test["p"]}
        test["p"] = equivalence_p(a, reference, claim.margin, family.method)
    elif claim.margin is not None:
        extra = {"margin": claim.margin}
    baseline = math.fsum(reference) / len(reference)
    percent = test["diff"] / abs(baseline) * 100.0 if baseline else None
    if bound is not None and claim.bound is not None:
        gained = math.fsum(a) / len(a) - math.fsum(b) / len(b)
        headroom = (math.fsum(bound) - math.fsum(b)) / len(b)
        extra |= {
            "mean_bound": math.fsum(bound) / len(bound),
            "headroom": headroom,
            "share_of_headroom": gained / headroom if headroom else None,
        }
    return {
        "id": claim.id,
        "statement": claim.statement,
        "family": claim.family,
        "experiment": claim.experiment,
        "endpoint": claim.endpoint(),
        "comparison": claim.comparison(),
        "direction": claim.direction,
        "n": test["n"],
        "mean_a": math.fsum(a) / len(a),
        "mean_b": baseline,
        "diff": test["diff"],
        "low": test["low"],
        "high": test["high"],
        "percent_of_baseline": percent,
        "sd": test["sd"],
        "d_z": test["d_z"],
        "p": test["p"],
        "method": test["method"],
        **extra,
    }


def correct(rows: list[dict[str, Any]], registry: Registry) -> None:
    """Holm's p and the BH q within each family, unrun claims counting as p = 1; then the
    verdicts."""
    from smca_experiments.multiplicity import benjamini_hochberg, holm

    by_id = {row["id"]: row for row in rows}
    for name, family in registry.families.items():
        declared = registry.family_claims(name)
        p = [by_id[c.id]["p"] if c.id in by_id else 1.0 for c in declared]
        p = [math.nan if v is None else v for v in p]  # deterministic: no test
        for claim, p_holm, q_bh in zip(declared, holm(p), benjamini_hochberg(p), strict=True):
            row = by_id.get(claim.id)
            if row is None:
                continue
            row["p_holm"], row["q_bh"] = p_holm, q_bh
            row["m"] = len(declared)
            row["not_run_in_family"] = [c.id for c in declared if c.id not in by_id]
            deterministic = row["method"] == "deterministic"
            row["verdict"] = verdict(
                row["diff"], p_holm, claim.direction, family.alpha, deterministic, claim.margin
            )


def confirm(
    out: Path,
    registry_path: str | Path | None = None,
    only: list[str] | None = None,
    *,
    executor: str = "local",
    workers: int | None = None,
    address: str | None = None,
    progress: bool = True,
    seed_batch: int | None = None,
) -> dict[str, Any]:
    """Run (or resume) the selected claims into ``out`` and write ``confirmation.json``
    and ``confirmation.md``; ``seed_batch`` seeds of one mind or arm run as one batch
    (default: the ladder's :data:`~smca_experiments.ladder.SEED_BATCH`; 1: one at a
    time), which changes no record."""
    from smca_experiments.claims import REGISTRY
    from smca_experiments.ladder import SEED_BATCH
    from smca_experiments.lock import folder_lock
    from smca_experiments.records import load_records
    from smca_experiments.report import write_json
    from smca_experiments.runner import run_sweep

    path = Path(registry_path or REGISTRY)
    registry = load_registry(path)
    claims = registry.select(only)
    identity = registry_identity(path)
    identity["path"] = _shown(path)
    hashes = family_hashes(registry)
    specs, by_claim = confirmation_specs(claims, registry, path.parent, hashes)
    out.mkdir(parents=True, exist_ok=True)
    with folder_lock(out):
        check_same_families(out, hashes)
        records = run_sweep(
            RUN_FUNCTION,
            specs,
            out / RUNS,
            executor=executor,
            workers=workers,
            address=address,
            progress=progress,
            seed_batch=SEED_BATCH if seed_batch is None else seed_batch,
            batch_function=BATCH_FUNCTION,
        )
        del records
        stored = load_records(out / RUNS)
        reused = _reused(stored, claims, registry, path.parent, hashes)
        by_claim.update(reused)
        rows = []
        for claim in [*claims, *(c for c in registry.claims if c.id in reused)]:
            runs = by_claim[claim.id]
            n = len(runs) // len(claim.arms)
            values = [
                [claim_values(claim, stored[s.key]) for s in runs[k * n : (k + 1) * n]]
                for k in range(len(claim.arms))
            ]
            rows.append(analyse_claim(claim, registry, *values))
        correct(rows, registry)
        reported = {row["id"] for row in rows}
        summary = {
            "registry": identity,
            "confirmation_root": registry.seeds.confirmation_root,
            "families": {
                name: {
                    **family.model_dump(),
                    "hash": hashes[name],
                    "claims": [c.id for c in registry.family_claims(name)],
                }
                for name, family in registry.families.items()
            },
            "selected": [c.id for c in claims],
            "reused": [c.id for c in registry.claims if c.id in reused],
            "declared_not_run": [c.id for c in registry.claims if c.id not in reported],
            "claims": rows,
            "run_seconds": _run_seconds(stored.values()),
        }
        write_json(out / "confirmation.json", _finite(summary))
        from smca_experiments.confirm_report import markdown

        from smca.files import atomic_write_text

        atomic_write_text(out / "confirmation.md", markdown(summary))
    return summary


def _reused(
    stored: Mapping[str, Any],
    selected: Sequence[Claim],
    registry: Registry,
    folder: Path,
    hashes: Mapping[str, str],
) -> dict[str, tuple[RunSpec, ...]]:
    """The claims not selected this time whose every run is already in the folder (their
    family's definition unchanged: :func:`check_same_families` saw to that)."""
    present = {record["config"].get("family") for record in stored.values()}
    chosen = {claim.id for claim in selected}
    others = [c for c in registry.claims if c.family in present and c.id not in chosen]
    if not others:
        return {}
    _, by_claim = confirmation_specs(others, registry, folder, hashes)
    return {
        claim_id: runs
        for claim_id, runs in by_claim.items()
        if all(spec.key in stored for spec in runs)
    }


UPGRADE = "python -m smca_experiments.confirm_upgrade"


def check_same_families(out: Path, hashes: Mapping[str, str]) -> None:
    """Refuse a folder holding records (or a report) of a family whose definition is not
    the registry's now (``hashes``: each family's hash), or records made before records
    carried their family."""
    import json

    from smca_experiments.records import load_records

    def mismatch(name: Any, made: Any, what: str) -> RegistryMismatchError | None:
        if name not in hashes:
            return RegistryMismatchError(
                f"{out} holds {what} of family {name!r}, which this claims registry does not "
                "declare; confirm into another --out"
            )
        if made != hashes[name]:
            return RegistryMismatchError(
                f"{out} holds {what} of family {name!r} made under another definition of it "
                f"in the claims registry (hash {str(made)[:12]}, this registry's is "
                f"{hashes[name][:12]}); confirm into another --out"
            )
        return None

    for record in load_records(out / RUNS).values():
        config = record["config"]
        if "family_hash" not in config:
            raise RegistryMismatchError(
                f"{out} holds confirmation records made under a whole-registry hash (blob "
                f"{str(config.get('registry'))[:12]}); give them their family's hash with "
                f"{UPGRADE} {out} --made-under FILE, or confirm into another --out"
            )
        problem = mismatch(config.get("family"), config["family_hash"], "confirmation records")
        if problem is not None:
            raise problem
    report = out / "confirmation.json"
    if report.is_file():
        from smca.files import read_bounded

        try:
            summary = json.loads(read_bounded(report, "max_config_bytes", "report"))
            families = summary["families"]
            shown = {row["family"] for row in summary["claims"]}
            made = {name: families[name].get("hash") for name in shown}
        except (ValueError, KeyError, TypeError, AttributeError):
            raise RegistryMismatchError(
                f"{report} is not a confirmation report of this registry's format; confirm "
                "into another --out"
            ) from None
        for name, made_hash in made.items():
            problem = mismatch(name, made_hash, "a report")
            if problem is not None:
                raise problem


def _shown(path: Path) -> str:
    """``path`` relative to the working directory where it lies inside it, so a committed
    report names the repository's file rather than one machine's folders."""
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def _run_seconds(records: Any) -> float:
    total = 0.0
    for record in records:
        result = record["result"]
        total += float(result.get("cpu_seconds", record.get("wall_seconds", 0.0)))
    return round(total, 1)


def _finite(value: Any) -> Any:
    """Strict JSON: infinite or undefined numbers become None."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value
