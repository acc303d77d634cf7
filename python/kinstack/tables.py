"""The Markdown tables of the experiments' figures (the docs' tables come from here)."""

from __future__ import annotations


def cell(v, digits=3, column="") -> str:
    """One figure as a table cell: ``n/a`` (or ``not reached`` for a time) for None, yes/no, and
    numbers to ``digits`` significant digits."""
    if v is None:
        return "not reached" if "time" in column else "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.{digits}g}" if abs(v) < 1e4 else f"{v:.3g}"
    return str(v)


def rows_table(head: str, results: dict, cols: list) -> str:
    """``head`` (the header row), its separator, and one row per entry of ``results``: the key,
    then the ``cols`` figures."""
    lines = [head, "|" + "---|" * (len(cols) + 1)]
    for key, r in results.items():
        lines.append(f"| {key} | " + " | ".join(cell(r[c], column=c) for c in cols) + " |")
    return "\n".join(lines)
