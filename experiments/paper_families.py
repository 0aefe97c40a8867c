"""The paper summary's paired tests in families, each corrected by Holm (BH q beside).

Two families per summary: the paper's claims (MADQRL-SMCA against Q-Learning-SMCA on each
claim's metric at each reported iteration, cumulative: four nested looks at the same
runs, corrected together rather than read as four confirmations), and every other paired
test of the summary (each unordered pair of arms, metric, iteration, cumulative and last
window: exploratory). Each test gains ``p_holm``, ``q_bh`` and ``family``; a test and its
mirror (b against a) share them.
"""

from __future__ import annotations

from typing import Any

from smca_experiments.multiplicity import benjamini_hochberg, holm

CLAIMS = "paper claims"
PAIRWISE = "pairwise"


def add_corrections(summary: dict[str, Any], claim_metrics: list[str]) -> dict[str, Any]:
    """Correct ``summary["paired"]`` and ``summary["paired_window"]`` in place; return the
    families' sizes."""
    arms = summary["arms"]
    families: dict[str, list[tuple[dict, dict | None]]] = {CLAIMS: [], PAIRWISE: []}
    for table in ("paired", "paired_window"):
        tests = summary[table]
        for i, a in enumerate(arms):
            for b in arms[i + 1 :]:
                for metric, by_iteration in tests[a][b].items():
                    for k, test in by_iteration.items():
                        mirror = tests[b][a][metric][k]
                        claim = (
                            table == "paired"
                            and {a, b} == {"madqrl", "qlearning"}
                            and metric in claim_metrics
                        )
                        families[CLAIMS if claim else PAIRWISE].append((test, mirror))
    for name, members in families.items():
        p = [test["p"] for test, _ in members]
        for (test, mirror), p_holm, q_bh in zip(
            members, holm(p), benjamini_hochberg(p), strict=True
        ):
            for target in (test, mirror):
                target.update(p_holm=p_holm, q_bh=q_bh, family=name)
    return {
        name: {"tests": len(members), "correction": "Holm (BH q beside)", "alpha": 0.05}
        for name, members in families.items()
    }
