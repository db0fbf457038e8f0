"""Legible matrices for the terminal: aligned columns, a chosen precision, zeros dimmed."""

from __future__ import annotations

from rich.text import Text

MIN_DIGITS, MAX_DIGITS, DEFAULT_DIGITS = 2, 10, 4


def fmt(x: float, digits: int = DEFAULT_DIGITS) -> str:
    """``x`` to ``digits`` significant digits; an exact zero is ``0`` (and never ``-0``)."""
    if x == 0:
        return "0"
    s = f"{x:.{digits}g}"
    return "0" if s in ("0", "-0") else s


def matrix_text(M, digits: int = DEFAULT_DIGITS, label: str | None = None) -> Text:
    """A bracketed, column-aligned rendering of ``M`` (zeros dimmed); ``—`` for None."""
    t = Text()
    if label:
        t.append(label + "\n", style="bold")
    if M is None:
        t.append("—", style="dim")
        return t
    if getattr(M, "ndim", 2) == 1:
        M = M.reshape(1, -1)
    if M.size == 0:
        t.append(f"(empty, {M.shape[0]}x{M.shape[1]})", style="dim")
        return t
    cells = [[fmt(float(x), digits) for x in row] for row in M]
    widths = [max(len(cells[i][j]) for i in range(len(cells))) for j in range(len(cells[0]))]
    rows = len(cells)
    for i, row in enumerate(cells):
        left, right = ("[", "]") if rows == 1 else ("┌", "┐") if i == 0 else ("└", "┘") if i == rows - 1 else ("│", "│")
        t.append(left + " ")
        for j, c in enumerate(row):
            t.append(c.rjust(widths[j]), style="dim" if c == "0" else "")
            t.append(" ")
        t.append(right)
        if i < rows - 1:
            t.append("\n")
    return t


def vector_text(v, digits: int = DEFAULT_DIGITS) -> str:
    return "[" + ", ".join(fmt(float(x), digits) for x in v) + "]"
