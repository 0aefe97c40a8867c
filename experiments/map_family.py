"""The ladder map's tests read as one family: duplicates collapsed, unchanged minds flagged,
Holm's correction (and the Benjamini-Hochberg q) over what is left.

Ten conditions x five layers x two metrics is a hundred tests; read one by one at 0.05,
some five of them "win" by chance. So:

- a condition declared ``robustness_of`` another is a near-duplicate of it: its tests form
  a family of their own, reported beside the map and never counted as a separate win;
- a comparison whose two minds ran exactly as in the default condition, seed for seed, is
  the default's test again: it is marked ``duplicate_of_default`` and takes the default's
  corrected values instead of counting twice;
- a comparison whose upper mind ran as in the default condition on every seed while the
  mind below changed measures only the lower mind's change: it is flagged;
- Holm's adjusted p (``p_holm``) and the BH q (``q_bh``) are computed over the family
  (the primary conditions' distinct tests), and a layer "wins" only where Holm's p < alpha.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from smca_experiments.multiplicity import benjamini_hochberg, holm

PRIMARY = "primary"
ROBUSTNESS = "robustness"


def runs_equal_to_default(
    records: Sequence[Mapping[str, Any]], default: str, minds: Sequence[str]
) -> dict[str, dict[str, int]]:
    """condition -> mind -> seeds on which the mind's result equals its result in the
    default condition (every field)."""
    by: dict[tuple[str, str], dict[int, Any]] = {}
    for record in records:
        config = record["config"]
        key = (config.get("condition", default), config["mind"])
        by.setdefault(key, {})[int(record["seed"])] = record["result"]
    out: dict[str, dict[str, int]] = {}
    for condition, mind in by:
        base = by.get((default, mind), {})
        mine = by[(condition, mind)]
        out.setdefault(condition, {})[mind] = sum(
            1 for seed, result in mine.items() if base.get(seed) == result
        )
    return {condition: {m: out[condition].get(m, 0) for m in minds} for condition in out}


def correct_map(
    conditions: list[dict[str, Any]],
    records: Sequence[Mapping[str, Any]],
    minds: Sequence[str],
    seeds: int,
    alpha: float = 0.05,
) -> dict[str, Any]:
    """Add to each condition its equal-run counts and flags, and to each comparison its
    family, ``p_holm``, ``q_bh`` and duplicate mark; return the families' sizes."""
    default = next(c["name"] for c in conditions if c["default"])
    equal = runs_equal_to_default(records, default, minds)
    families: dict[str, list[dict[str, Any]]] = {PRIMARY: [], ROBUSTNESS: []}
    duplicates: list[tuple[dict[str, Any], dict[str, Any]]] = []
    defaults = next(c for c in conditions if c["default"])["comparisons"]
    for condition in conditions:
        counts = equal.get(condition["name"], {m: 0 for m in minds})
        condition["runs_equal_to_default"] = counts
        condition["flags"] = []
        family = ROBUSTNESS if condition.get("robustness_of") else PRIMARY
        for upper, metrics in condition["comparisons"].items():
            lower = minds[minds.index(upper) - 1]
            same_upper = not condition["default"] and counts[upper] == seeds
            same_lower = not condition["default"] and counts[lower] == seeds
            if same_upper and not same_lower:
                condition["flags"].append(
                    f"{upper}'s runs equal its default-condition runs on all {seeds} seeds: "
                    f"{upper} - {lower} here measures only how {lower} changed"
                )
            for metric, test in metrics.items():
                test["family"] = family
                test["duplicate_of_default"] = same_upper and same_lower
                if test["duplicate_of_default"]:
                    duplicates.append((test, defaults[upper][metric]))
                else:
                    families[family].append(test)
    for tests in families.values():
        p = [t["p"] if t["p"] is not None else float("nan") for t in tests]
        for test, p_holm, q_bh in zip(tests, holm(p), benjamini_hochberg(p), strict=True):
            test["p_holm"], test["q_bh"] = p_holm, q_bh
            test["survives"] = bool(p_holm < alpha)
    for test, original in duplicates:
        test["p_holm"], test["q_bh"] = original["p_holm"], original["q_bh"]
        test["survives"] = original["survives"]
    return {
        name: {"tests": len(tests), "correction": "Holm (BH q beside)", "alpha": alpha}
        for name, tests in families.items()
    }
