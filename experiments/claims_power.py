"""The power calculation behind each family's n, on the development records.

For every registered claim: its paired differences on the committed development records
(the ladder on root 0, the ladder map on root 2, the paper's link and field runs on root
0; never the confirmation root), their mean and standard deviation (for the link the
larger of that and the sd pooled with the tuning sweep's picked configurations,
:data:`TUNING`), the n the paired
t-test needs for the family's power at Holm's first level (alpha / m), and the minimal
detectable effect at the family's declared n. A family's n is at least the largest n its
claims need, where the budget allows; where it does not, the detectable effect says what
the declared n can see.

    python -m smca_experiments.claims_power [OUT]   # default experiments/results/confirm
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

from smca_experiments.claims import REGISTRY, Claim, Registry, load_registry
from smca_experiments.records import load_records

RESULTS = Path(__file__).with_name("results")
SOURCES: dict[str, Path] = {
    "ladder": RESULTS / "ladder" / "ladder_runs.jsonl",
    "ladder-map": RESULTS / "ladder_map" / "ladder_map_runs.jsonl",
    "paper-link": RESULTS / "paper" / "link" / "paper_runs.jsonl",
    "paper-field": RESULTS / "paper" / "field" / "paper_runs.jsonl",
}
"""The development records each experiment's claims are sized on."""
TUNING: dict[str, Path] = {
    "paper-link": RESULTS / "pilots" / "link-tuning-100",
}
"""Tuning sweeps whose picked configurations add development variance (their seeds are
other roots' than the default run's): each learner arm's chosen try, and the references."""


def picked_records(folder: Path) -> list[dict[str, Any]]:
    """The tuning sweep's runs of each learner arm's chosen try and of the references,
    read as if they were one default run (empty where the sweep is not there)."""
    import json

    from smca.files import read_bounded

    summary = folder / "tuning.json"
    if not summary.is_file():
        return []
    chosen = json.loads(read_bounded(summary, "max_config_bytes", "tuning summary"))["chosen"]
    return [
        record
        for record in load_records(folder / "tuning_runs.jsonl").values()
        if record["config"]["try"] in (chosen.get(record["config"]["arm"]), "reference")
    ]


def pooled_sd(parts: list[tuple[int, float]]) -> float:
    """The standard deviation pooled over samples of (n, sd), weighted by n - 1."""
    dof = sum(n - 1 for n, _ in parts)
    return math.sqrt(sum((n - 1) * sd * sd for n, sd in parts) / dof)


def development_differences(claim: Claim, records: list[dict[str, Any]]) -> tuple[list, list]:
    """The claim's a values and what a is compared with (b, or b + share (bound - b)) on
    the development records, paired by seed."""
    from smca_experiments.confirm import claim_values

    def side(name: str) -> dict[int, float]:
        out = {}
        for record in records:
            config = record["config"]
            if claim.experiment.startswith("paper"):
                if config["arm"] != name:
                    continue
            elif config["mind"] != name or config.get("condition", "default") != claim.condition:
                continue
            out[int(record["seed"])] = claim_values(claim, record)
        return out

    sides = [side(name) for name in claim.arms]
    seeds = sorted(set.intersection(*(set(values) for values in sides)))
    a, b, *bound = ([values[s] for s in seeds] for values in sides)
    return a, claim.reference(b, bound[0] if bound else None)


def power_table(registry: Registry) -> list[dict[str, Any]]:
    from smca_experiments.power import (
        minimal_detectable_effect,
        required_equivalence_n,
        required_n,
        smallest_equivalence_margin,
    )
    from smca_experiments.stats import paired_t

    loaded: dict[str, list[dict[str, Any]]] = {}
    rows = []
    for claim in registry.claims:
        family = registry.families[claim.family]
        m = len(registry.family_claims(claim.family))
        level = family.alpha / m
        source = SOURCES[claim.experiment]
        if claim.experiment not in loaded:
            loaded[claim.experiment] = list(load_records(source).values())
        a, b = development_differences(claim, loaded[claim.experiment])
        try:
            shown = source.relative_to(RESULTS.parent.parent)
        except ValueError:
            shown = source
        row: dict[str, Any] = {"id": claim.id, "family": claim.family, "source": str(shown)}
        row["dev_n"] = len(a)
        if len(a) < 2:
            rows.append(row)
            continue
        test = paired_t(a, b)
        baseline = sum(b) / len(b)
        row.update(
            dev_mean_diff=test.diff,
            dev_sd=test.sd,
            dev_mean_b=baseline,
            dev_p=test.p,
            level=level,
            declared_n=family.n,
        )
        sd, parts = test.sd, [(len(a), test.sd)]
        if claim.experiment in TUNING:
            key = f"tuning:{claim.experiment}"
            if key not in loaded:
                loaded[key] = picked_records(TUNING[claim.experiment])
            ta, tb = development_differences(claim, loaded[key])
            if len(ta) >= 2:
                tuned = paired_t(ta, tb)
                row.update(tune_n=len(ta), tune_mean_diff=tuned.diff, tune_sd=tuned.sd)
                parts.append((len(ta), tuned.sd))
                row["pooled_sd"] = pooled_sd(parts)
                sd = max(test.sd, row["pooled_sd"])
        row["sd_used"] = sd
        if test.method == "deterministic":
            row["needed_n"] = 2
            row["mde"] = 0.0
        elif claim.margin is not None:  # equivalence: the n and the narrowest margin
            margin = claim.margin
            row["margin"] = margin
            row["needed_n"] = (
                required_equivalence_n(test.diff, test.sd, margin, level, family.power)
                if abs(test.diff) < margin
                else None  # the development difference lies beyond the margin
            )
            row["mde"] = smallest_equivalence_margin(family.n, test.sd, level, family.power)
        else:
            agrees = test.diff > 0 if claim.direction == "greater" else test.diff < 0
            row["needed_n"] = (
                required_n(test.diff, sd, level, family.power)
                if agrees and test.diff
                else None  # the development runs point the other way: no n is enough
            )
            row["mde"] = minimal_detectable_effect(family.n, sd, level, family.power)
            row["mde_by_n"] = {
                str(n): minimal_detectable_effect(n, sd, level, family.power) for n in (20, 30)
            }
        row["mde_percent_of_b"] = row["mde"] / abs(baseline) * 100.0 if baseline else None
        rows.append(row)
    return rows


def markdown(rows: list[dict[str, Any]], registry: Registry) -> str:
    lines = [
        "# Power behind the registry's n",
        "",
        "Development records only (the confirmation root is not read). Per claim: the "
        "paired differences a - b on those records, the n the two-sided paired t-test "
        "needs for the family's power at Holm's first level alpha / m, and the minimal "
        "detectable effect (MDE) at the family's declared n and that level. Where a tuning "
        "sweep's picked configurations ran the claim's two arms on other development seeds "
        "(the link: `experiments/results/pilots/link-tuning-100`, each learner arm's chosen "
        "try and full power), the sd used is the larger of the default run's and the two "
        "samples' sd pooled (weighted by n - 1; the larger, since the choice may have "
        "picked a try whose spread is low on its seeds), and the mean difference stays the "
        "default run's (the tuning's is inflated by the choice); the tuning's columns are "
        "empty where it did not run both arms. For an equivalence claim (a - b within "
        "+-margin, two one-sided tests), the n the TOST needs at the development "
        "difference, and as MDE the narrowest margin the declared n shows a true difference "
        "of 0 to lie within.",
        "",
        "| claim | development source | dev n | dev a - b | dev sd | tuning n | tuning a - b "
        "| tuning sd | sd used | level | n needed | declared n | MDE at declared n | "
        "MDE % of b |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        if "dev_sd" not in row:
            lines.append(
                f"| `{row['id']}` | {row['source']} | {row['dev_n']} | no records ||||||||||"
            )
            continue
        needed = row["needed_n"]
        if needed is None:
            needed = (
                "none (beyond the margin)" if "margin" in row else "none (points the other way)"
            )
        share = row["mde_percent_of_b"]
        tuning = (
            f"{row['tune_n']} | {row['tune_mean_diff']:+.4g} | {row['tune_sd']:.4g}"
            if "tune_n" in row
            else " | | "
        )
        lines.append(
            f"| `{row['id']}` | {Path(row['source']).parent.name} | {row['dev_n']} | "
            f"{row['dev_mean_diff']:+.4g} | {row['dev_sd']:.4g} | {tuning} | "
            f"{row['sd_used']:.4g} | {row['level']:.3g} | {needed} | "
            f"{row['declared_n']} | {row['mde']:.4g} | "
            f"{'n/a' if share is None or math.isnan(share) else f'{share:.1f}%'} |"
        )
    lines.append("")
    for name, family in registry.families.items():
        lines.append(f"- {name}: n = {family.n}. {family.power_basis}")
    return "\n".join(lines) + "\n"


def main(out: Path, registry_path: Path = REGISTRY) -> list[dict[str, Any]]:
    from smca_experiments.report import write_json

    from smca.files import atomic_write_text

    registry = load_registry(registry_path)
    rows = power_table(registry)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "power.json", {"registry": str(registry_path), "claims": rows})
    atomic_write_text(out / "power.md", markdown(rows, registry))
    return rows


if __name__ == "__main__":
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else RESULTS / "confirm"
    for row in main(folder):
        print({k: (round(v, 4) if isinstance(v, float) else v) for k, v in row.items()})
