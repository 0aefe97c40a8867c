"""How every report, table and figure caption shows a number, an interval, a p-value and
a percentage, and what it marks significant: one format, one place.

- A number keeps three significant digits; from 10,000 on it takes an SI suffix
  (``12.3k``, ``1.23M``, ``4.5G``), so no number carries a thousands comma and an
  interval ``[a, b]`` never holds a comma but its own. Whole numbers under 10,000 are
  shown whole (``500``); trailing zeros are dropped (``10k``, ``0.5``).
- An interval is ``[low, high]``; an estimate ``mean [low, high]``, or the mean alone where
  the interval is undefined (one seed).
- A percentage change is shown only against a baseline that is positive and, when its
  interval is known, bounded away from zero (its low end above 0): a percentage of a
  baseline that may be 0 says nothing.
- Significance: :func:`significant` is the one rule every marker (a table's ``*``, bold
  in Markdown, a dot on a figure) asks. A quick run marks nothing; otherwise the
  family-corrected p decides where the summary holds one (:data:`CORRECTED_P`), else the
  raw p, and the caption says which (:func:`significance_note`).
- Rich tables come from :func:`table` and are printed by :func:`show`: the title and the
  caption (n, interval type, correction) wrap at the width, cells never do (each value on
  a line of its own, :func:`stacked`), and a table wider than the terminal is printed as
  one block per row instead, so no name, number or interval is ever split or cut.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

QUICK_NOTE = (
    "quick run: too few seeds and iterations to decide anything; these numbers make no claim"
)
"""The mark every output of a quick run carries (tables, reports, figure captions)."""

QUICK_VERDICT = "no claim (quick run)"
"""The verdict on a claim in a quick run."""

ALPHA = 0.05
"""The level markers test against."""

CORRECTED_P = ("p_holm",)
"""Keys of a family-corrected p in a comparison, first found wins; the raw ``p`` is used
only where none is present."""

_SUFFIXES = ((1e12, "T"), (1e9, "G"), (1e6, "M"), (1e3, "k"))


def _finite(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def number(value: Any, *, sign: bool = False) -> str:
    """``value`` in three significant digits (see the module docstring); ``sign`` puts a
    ``+`` before positive values (differences). ``n/a`` for NaN, None and infinities."""
    if not _finite(value):
        return "n/a"
    value = float(value)
    plus = "+" if sign and value > 0 else ""
    size = abs(value)
    if size >= 1e4:
        for scale, suffix in _SUFFIXES:
            if size >= scale * 0.9995:
                text = f"{value / scale:.3g}"
                if ("e" in text or abs(float(text)) >= 1000) and suffix != "T":
                    continue  # 999.95k reads 1M
                return f"{plus}{text}{suffix}"
    if value.is_integer():
        return f"{plus}{int(value)}"
    if size >= 1000:
        return f"{plus}{value:.0f}"
    return f"{plus}{value:.3g}"


def interval(low: Any, high: Any, *, sign: bool = False) -> str:
    """``[low, high]``, or "" where the interval is undefined."""
    if not (_finite(low) and _finite(high)):
        return ""
    return f"[{number(low, sign=sign)}, {number(high, sign=sign)}]"


def estimate(value: Mapping[str, Any], *, key: str = "mean", sign: bool = False) -> str:
    """``mean [low, high]`` of a summary entry (``key`` ``"diff"`` for a paired test)."""
    around = interval(value.get("low"), value.get("high"), sign=sign)
    centre = number(value.get(key), sign=sign)
    return f"{centre} {around}" if around else centre


def p_value(p: Any) -> str:
    """``0.012``, ``<0.001`` or ``n/a``."""
    if not _finite(p):
        return "n/a"
    return "<0.001" if p < 0.001 else f"{p:.3f}"


def percent_change(ours: Any, baseline: Any, baseline_low: Any = None) -> float | None:
    """``(ours - baseline) / baseline`` in %, or None where the baseline is not positive
    or its interval reaches 0 (``baseline_low`` at or below 0)."""
    if not (_finite(ours) and _finite(baseline)) or baseline <= 0:
        return None
    if baseline_low is not None and (not _finite(baseline_low) or baseline_low <= 0):
        return None
    return (float(ours) - float(baseline)) / float(baseline) * 100.0


def percent(value: Any) -> str:
    """A percentage already computed: ``+41.2%``, or ``n/a``."""
    if value is None or not _finite(value):
        return "n/a"
    return f"{value:+.1f}%"


def corrected_p(comparison: Mapping[str, Any]) -> tuple[float, str]:
    """The p a marker reads, and what it is: the family-corrected one where the
    comparison holds it, else the raw one."""
    for key in CORRECTED_P:
        if _finite(comparison.get(key)):
            return float(comparison[key]), key
    p = comparison.get("p")
    return (float(p) if _finite(p) else math.nan), "p"


def significant(comparison: Mapping[str, Any], *, quick: bool, alpha: float = ALPHA) -> bool:
    """Whether a comparison is marked significant: never in a quick run, else where its
    (corrected, if present) p is below ``alpha``."""
    if quick:
        return False
    p, _ = corrected_p(comparison)
    return p < alpha


def significance_note(quick: bool, corrected: bool = False, marker: str = "*") -> str:
    """What a caption says about the markers."""
    if quick:
        return "nothing is marked significant in a quick run"
    if corrected:
        return f"{marker} Holm-corrected p < {ALPHA:g} within the family"
    return f"{marker} p < {ALPHA:g}, uncorrected for the number of comparisons"


def table(title: str, caption: str = "", **kwargs: Any):
    """A rich table in the reports' style: light rules (no column borders, so numbers get
    the room), the title and the caption (n, interval type, correction) wrapping to the
    width. Add number columns with :func:`number_column`; a name column may fold."""
    from rich import box
    from rich.table import Table

    kwargs.setdefault("header_style", "bold")
    kwargs.setdefault("box", box.SIMPLE_HEAD)
    kwargs.setdefault("collapse_padding", True)
    kwargs.setdefault("pad_edge", False)
    return Table(title=title, caption=caption or None, caption_justify="left", **kwargs)


def name_column(table: Any, header: str, **kwargs: Any) -> None:
    """A column of names (arms, minds, conditions): never wrapped, never cut."""
    table.add_column(header, no_wrap=True, **kwargs)


def show(console: Any, table: Any) -> None:
    """Print ``table``; where it is wider than the console, print each row as a block
    instead (its first cell, then one ``header: value`` line per column), so nothing in it
    is split or cut at 80 columns."""
    from rich.text import Text

    if _whole_at(console.width, table):
        console.print(table)
        return
    if table.title:
        console.print(Text(str(table.title), style="bold"))
    columns = table.columns
    headers = [" ".join(str(c.header).split()) for c in columns]
    cells = [[str(cell) for cell in column.cells] for column in columns]
    for row in range(table.row_count):
        console.print(Text(cells[0][row], style="bold"), no_wrap=True, crop=False)
        for header, column in zip(headers[1:], cells[1:], strict=True):
            value = " ".join(column[row].split("\n"))
            console.print(f"  {header}: {value}", markup=False, highlight=False, crop=False)
    if table.caption:
        console.print(Text(str(table.caption), style="dim"))


def _whole_at(width: int, table: Any) -> bool:
    """Whether ``table`` drawn ``width`` columns wide shows every line of every cell of its
    never-wrapping columns whole (rich cuts such a cell where the columns cannot fit), and
    every word of every header (a header may wrap between words, never inside one)."""
    import io

    from rich.console import Console

    probe = Console(width=width, file=io.StringIO(), color_system=None, record=True)
    probe.print(table)
    lines = probe.export_text().splitlines()
    cells_whole = all(
        any(part in line for line in lines)
        for column in table.columns
        if column.no_wrap
        for cell in column.cells
        for part in str(cell).splitlines()
        if part.strip()
    )
    headers_whole = all(
        any(word in line for line in lines)
        for column in table.columns
        for word in str(column.header).split()
    )
    return cells_whole and headers_whole


def number_column(table: Any, header: str, **kwargs: Any) -> None:
    """A column of numbers and intervals: right-aligned and never wrapped inside a value
    (a cell may hold several values on lines of their own)."""
    kwargs.setdefault("justify", "right")
    table.add_column(header, no_wrap=True, **kwargs)


def stacked(*parts: str) -> str:
    """Cell text with each part (an estimate's mean, its interval, a p) on its own line, so
    a column is as wide as its widest part, not their sum."""
    return "\n".join(part for part in parts if part)
