"""The power calculation behind each family's n, on the development records.

For every registered claim: its paired differences on the committed development records
(the ladder on root 0, the ladder map on root 2, the paper's link and field runs on root
0; never the confirmation root), their mean and standard deviation, the n the paired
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
                required_n(test.diff, test.sd, level, family.power)
                if agrees and test.diff
                else None  # the development runs point the other way: no n is enough
            )
            row["mde"] = minimal_detectable_effect(family.n, test.sd, level, family.power)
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
        "detectable effect (MDE) at the family's declared n and that level; for an "
        "equivalence claim (a - b within +-margin, two one-sided tests), the n the TOST "
        "needs at the development difference, and as MDE the narrowest margin the declared "
        "n shows a true difference of 0 to lie within.",
        "",
        "| claim | development source | dev n | dev a - b | dev sd | level | n needed | "
        "declared n | MDE at declared n | MDE % of b |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        if "dev_sd" not in row:
            lines.append(f"| `{row['id']}` | {row['source']} | {row['dev_n']} | no records |||||||")
            continue
        needed = row["needed_n"]
        if needed is None:
            needed = (
                "none (beyond the margin)" if "margin" in row else "none (points the other way)"
            )
        share = row["mde_percent_of_b"]
        lines.append(
            f"| `{row['id']}` | {Path(row['source']).parent.name} | {row['dev_n']} | "
            f"{row['dev_mean_diff']:+.4g} | {row['dev_sd']:.4g} | {row['level']:.3g} | {needed} | "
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
