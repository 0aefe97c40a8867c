"""Every rich table of the CLI and the reports fits 80 columns without splitting a number
or an interval: each is rendered at width 80 with numbers as wide as the reports make
them (negative, millions, long intervals), and every value of every number column must
come out whole on one line."""

from __future__ import annotations

import io
import re

import pytest
from rich.console import Console
from smca_experiments.formatting import QUICK_NOTE, number, show
from smca_experiments.ladder import MEASURES
from smca_experiments.report import summary_table as interval_table

from smca.cli.ladder import comparison_table
from smca.cli.ladder_map import gain_tables
from smca.cli.paper import results_tables
from smca.cli.summary import summary_table
from smca.minds import LADDER

WIDE = [-1234567.0, 987654.3, -0.0123456, 0.987654, -99999.0, 123.456]
"""Values that make wide cells, cycled through every table."""


def value(i: int) -> float:
    return WIDE[i % len(WIDE)]


def estimate(i: int) -> dict[str, float]:
    centre = value(i)
    return {"mean": centre, "low": centre - 3 * abs(centre), "high": centre + 2 * abs(centre)}


def comparison(i: int) -> dict[str, float]:
    c = estimate(i)
    return {"diff": c["mean"], "low": c["low"], "high": c["high"], "p": 0.0123 * (i % 5)}


def rendered(table) -> str:
    console = Console(width=80, record=True, color_system=None, file=io.StringIO())
    show(console, table)
    return console.export_text()


def number_cells(table) -> list[str]:
    """The text of every cell of the columns that hold names and numbers (the columns
    that never wrap)."""
    out = []
    for column in table.columns:
        if column.no_wrap:
            for cell in column._cells:
                out += [line for line in str(cell).splitlines() if line.strip()]
    return out


def check_fits(table) -> str:
    text = rendered(table)
    lines = text.splitlines()
    assert max(len(line) for line in lines) <= 80
    assert "…" not in text
    cells = number_cells(table)
    assert cells, "the table has no number column"
    for cell in cells:
        assert any(cell in line for line in lines), f"{cell!r} is split or cut"
    return text


def ladder_summary() -> dict:
    return {
        mind: {m.key: estimate(i + j) for j, m in enumerate(MEASURES)}
        for i, mind in enumerate(LADDER)
    }


def test_the_run_summary_fits():
    summary = {"robots": 1000, "cycles": 500, "delivered_bits": 123456789, "energy_j": -98765.4321}
    summary |= {
        f"collected_{k}_mean": value(i) for i, k in enumerate(("ore", "golden_ore", "crystal"))
    }
    summary |= {"arm": "qlearning-compact", "learner": None, "wall_seconds": 12.3456}
    text = check_fits(
        summary_table("link scenario, qlearning-compact, preset tuned, seed 123", summary)
    )
    assert "123M" in text and "none" in text


def test_the_ladder_tables_fit():
    check_fits(
        interval_table("SMCA ladder, classic world", "mind", ladder_summary(), MEASURES, "n = 30")
    )
    comparisons = {
        upper: {"life_expectancy": comparison(i), "efficiency": comparison(i + 1)}
        for i, upper in enumerate(LADDER[1:])
    }
    text = check_fits(comparison_table(comparisons, 30, list(LADDER)))
    assert "metacognition - metacontrol" in text


def ladder_map_result(quick: bool) -> dict:
    names = ["default", "scarce", "hazardous_and_famine_with_moving_food", "free_thinking"]
    conditions = []
    for i, name in enumerate(names):
        comparisons = {
            layer: {"life_expectancy": comparison(i + j), "efficiency": comparison(i + j + 1)}
            for j, layer in enumerate(LADDER[1:])
        }
        conditions.append({"name": name, "default": i == 0, "comparisons": comparisons})
    return {"seeds": 2 if quick else 30, "quick": quick, "conditions": conditions}


@pytest.mark.parametrize("quick", [False, True])
def test_the_ladder_map_tables_fit_and_a_quick_one_marks_nothing(quick):
    tables = gain_tables(ladder_map_result(quick))
    assert len(tables) == 2
    for table in tables:
        text = check_fits(table)
        assert ("QUICK RUN" in text) is quick
        assert ("*" in "".join(number_cells(table))) is not quick  # p = 0.0123 marks when not quick
        assert "default (default)" not in text


def paper_summary(quick: bool) -> dict:
    from smca_experiments.paper_summary import LABELS, METRICS

    arms = ["madqrl", "qlearning", "qlearning-compact", "full-power", "random"]
    stats = {
        arm: {m.key: {"10": estimate(i + j)} for j, m in enumerate(METRICS)}
        for i, arm in enumerate(arms)
    }
    claims = {
        name: {
            "label": label,
            "at": {"10": {**comparison(i), "ours_percent": -14800.25, "paper_percent": 41.25}},
            "overall": QUICK_NOTE if quick else "not reproduced",
        }
        for i, (name, label) in enumerate(
            [
                ("energy", "energy efficiency"),
                ("learning", "learning efficiency (successful transmissions)"),
            ]
        )
    }
    return {
        "scenario": "field",
        "preset": "tuned",
        "iterations": [2, 5, 10],
        "n": 10,
        "arms": arms,
        "labels": LABELS,
        "metrics": {m.key: {"label": m.label, "unit": m.unit} for m in METRICS},
        "stats": stats,
        "claims": claims,
        "meta": {"quick": quick},
    }


@pytest.mark.parametrize("quick", [False, True])
def test_the_paper_tables_fit(quick):
    arms, claims = results_tables(paper_summary(quick))
    text = check_fits(arms)
    assert ("QUICK RUN" in text) is quick
    for arm in ("madqrl", "qlearning-compact", "full-power"):
        assert re.search(rf"^\s*{arm}\s", text, re.M), arm
    text = check_fits(claims)
    assert "-14800.2%" in text and "+41.2%" in text  # the claim cells sit under their headers
    header = next(line for line in text.splitlines() if "ours" in line and "paper" in line)
    assert (
        header.index("ours")
        < header.index("paper")
        < header.index("diff")
        < header.index("verdict")
    )


def test_the_number_format_has_no_commas_inside_intervals():
    for v in WIDE:
        assert "," not in number(v)


def test_a_table_too_wide_for_the_terminal_is_printed_a_block_per_row():
    long = {f"{mind}_with_a_long_name_of_its_own": v for mind, v in ladder_summary().items()}
    table = interval_table("a user's minds", "mind", long, MEASURES, "n = 30")
    text = check_fits(table)
    assert "reflexive_with_a_long_name_of_its_own\n" in text
    assert "  life (cycles): " in text


def test_a_header_that_would_be_cut_sends_the_table_to_the_block_layout():
    from rich.table import Table

    table = Table(title="long headers")
    for i in range(6):
        table.add_column(f"a_header_word_of_twenty_{i}", no_wrap=True)
    table.add_row(*["1.2" for _ in range(6)])
    text = rendered(table)
    assert "…" not in text
    for i in range(1, 6):  # the first column names the block
        assert f"a_header_word_of_twenty_{i}: 1.2" in text
    assert max(len(line) for line in text.splitlines()) <= 80
