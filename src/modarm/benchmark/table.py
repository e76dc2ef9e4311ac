"""The Markdown table of every report: :class:`Table` written by :func:`markdown_table`,
numbers by :func:`sig` (the suite report, ``modarm sweep --report``, the studies' tables)."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Table:
    """A Markdown table: a header (each column with its unit) and rows of texts."""

    head: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    align: str = ""  # one of "l", "r" per column ("" = left for the first, right after)


def markdown_table(table: Table) -> str:
    """The table as GitHub Markdown."""
    align = table.align or "l" + "r" * (len(table.head) - 1)
    rule = "|" + "|".join("---:" if a == "r" else "---" for a in align) + "|"
    lines = ["| " + " | ".join(table.head) + " |", rule]
    lines += ["| " + " | ".join(r) + " |" for r in table.rows]
    return "\n".join(lines) + "\n"


def sig(x: float | None, digits: int = 3) -> str:
    """``x`` to ``digits`` significant digits ("-" for None, "0" for 0)."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if x == 0:
        return "0"
    return f"{x:.{digits}g}"
