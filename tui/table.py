"""The terminal view of an analysis (Rich): the techniques side by side, like III.D / IV.D."""

from __future__ import annotations

import numpy as np
from rich.console import Console, Group
from rich.panel import Panel
from rich.table import Table
from rich.text import Text

from .comparison import all_warnings, comparison_rows, order, short
from .widgets.matrix import fmt, matrix_text


def verdict_text(ok: bool, yes: str, no: str) -> Text:
    return Text(yes if ok else no, style="bold green" if ok else "bold red")


def summary_table(a) -> Table:
    tab = Table(title=f"{a.model.name}: comparison of results at {a.point.label}", show_lines=False)
    tab.add_column("")
    for tid in order(a):
        tab.add_column(short(tid), justify="center")
    for k, cells in comparison_rows(a, verdict_text).items():
        tab.add_row(k, *cells)
    return tab


def render(a, console: Console, matrices: bool = True) -> None:
    m = a.model
    console.print(Text(f"{m.name} — {m.source} [{m.kind}]", style="bold"))
    console.print(Text(f"engine: {getattr(m, 'engine', 'symbolic')}"
                       + (f" ({m.engine_reason})" if getattr(m, "engine_reason", "") else ""), style="dim"))
    console.print(f"joints {'-'.join(m.joint_types)}; actuated {', '.join(str(j + 1) for j in a.io.actuated) or 'none'}; "
                  f"outputs {', '.join(a.io.sensed) or 'none'}; point {a.point.label}, u0 = {np.array2string(a.point.u, precision=5)}")
    console.print(summary_table(a))
    if matrices:
        tab = Table(show_header=True, title="A0, B0 per technique")
        tab.add_column("")
        for tid in order(a):
            tab.add_column(short(tid))
        for name in ("A0", "B0"):
            cells = []
            for tid in order(a):
                r = a.techniques[tid]
                cells.append(matrix_text(getattr(r, name)) if r.applicable else Text(r.reason, style="yellow"))
            tab.add_row(name, *cells)
        console.print(tab)
    from armrank.core.analysis import nonlinear_summary

    nl = nonlinear_summary(a)
    if nl:
        tab = Table(show_header=True, title="nonlinear tests (beside the linear ones)")
        tab.add_column("test", style="bold")
        tab.add_column("result")
        for name, text, ok in nl:
            tab.add_row(name, Text(text, style="" if ok is None else "green" if ok else "red"))
        console.print(tab)
    warns = all_warnings(a)
    if warns:
        console.print(Panel(Group(*[Text("• " + w) for w in warns]), title="warnings", border_style="yellow"))
    if a.audit:
        t = Table(title="reproduction audit: printed vs computed")
        for c in ("eq.", "technique", "matrix", "max |diff|", "matches", "note"):
            t.add_column(c)
        for r in a.audit:
            t.add_row(r.equation, r.technique, r.matrix, fmt(r.max_abs_diff, 4) if r.max_abs_diff is not None else "—",
                      verdict_text(r.matches, "yes", "no"), r.note)
        console.print(t)
