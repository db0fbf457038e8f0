"""The terminal view of an analysis (Rich): the techniques side by side, like III.D / IV.D."""

from __future__ import annotations

import numpy as np
from rich.console import Console, Group
from rich.panel import Panel
from rich.table import Table
from rich.text import Text

from armrank.core.analysis import ORDER


SHORT = {"linearization": "linearization", "linear": "linear", "modified_linear": "modified linear", "reference": "reference (exact)"}


def fmt(x: float, digits: int = 5) -> str:
    return "0" if x == 0 else f"{x:.{digits}g}"


def matrix_text(M: np.ndarray, digits: int = 5) -> Text:
    if M is None:
        return Text("—")
    if M.size == 0:
        return Text("(empty)")
    cells = [[fmt(x, digits) for x in row] for row in M]
    w = max(len(c) for row in cells for c in row)
    t = Text()
    for i, row in enumerate(cells):
        t.append("[ ")
        for c in row:
            t.append(c.rjust(w) + " ", style="dim" if c == "0" else "")
        t.append("]")
        if i < len(cells) - 1:
            t.append("\n")
    return t


def verdict_text(ok: bool, yes: str, no: str) -> Text:
    return Text(yes if ok else no, style="bold green" if ok else "bold red")


def summary_table(a) -> Table:
    tab = Table(title=f"{a.model.name}: comparison of results at {a.point.label}", show_lines=False)
    tab.add_column("")
    for tid in ORDER:
        tab.add_column(SHORT[tid], justify="center")
    rows = {
        "applicable": [], "rank C0": [], "controllable": [], "rank O0": [], "observable": [],
        "decided by": [], "|A0 - A0ref|": [], "|B0 - B0ref|": [],
    }
    comps = {c.technique: c for c in a.comparisons}
    for tid in ORDER:
        r = a.techniques[tid]
        rows["applicable"].append(Text("yes") if r.applicable else Text("no", style="yellow"))
        if not r.applicable:
            for k in list(rows)[1:]:
                rows[k].append(Text("—", style="dim"))
            continue
        c, o = r.controllability, r.observability
        rows["rank C0"].append(Text(f"{c.rank} / {c.required}"))
        rows["controllable"].append(verdict_text(c.full, "controllable", "uncontrollable"))
        rows["rank O0"].append(Text(f"{o.rank} / {o.required}"))
        rows["observable"].append(verdict_text(o.full, "observable", "unobservable"))
        rows["decided by"].append(Text(f"{c.method} / {o.method}"))
        cp = comps.get(tid)
        rows["|A0 - A0ref|"].append(Text(fmt(cp.max_abs_diff_A0, 4) if cp else "(ref)"))
        rows["|B0 - B0ref|"].append(Text(fmt(cp.max_abs_diff_B0, 4) if cp else "(ref)"))
    for k, cells in rows.items():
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
        for tid in ORDER:
            tab.add_column(SHORT[tid])
        for name in ("A0", "B0"):
            cells = []
            for tid in ORDER:
                r = a.techniques[tid]
                cells.append(matrix_text(getattr(r, name)) if r.applicable else Text(r.reason, style="yellow"))
            tab.add_row(name, *cells)
        console.print(tab)
    warns = list(a.warnings)
    for tid in ORDER:
        r = a.techniques[tid]
        warns += [f"[{tid}] {w}" for w in r.warnings]
        if r.applicable:
            warns += [f"[{tid}] {w}" for w in r.controllability.warnings + r.observability.warnings]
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
