"""The comparison of results (the paper's III.D / IV.D) as Rich cells, shared by the command-line
table (tui/table.py) and the terminal UI's summary (tui/widgets/verdicts.py).  Rich only: the
command line must not import Textual."""

from __future__ import annotations

from typing import Callable

from rich.text import Text

from .widgets.matrix import fmt

SHORT = {"linearization": "linearization", "linear": "linear", "modified_linear": "modified linear",
         "reference": "reference (exact)"}
ROWS = ("applicable", "rank C0", "controllable", "rank O0", "observable", "decided by", "max|A0-ref|", "max|B0-ref|")


def short(tid: str) -> str:
    return SHORT.get(tid, tid.replace("_", " "))


def order(analysis) -> list[str]:
    """The techniques in the paper's order, then any later columns the core adds."""
    from armrank.core.analysis import ORDER

    return [t for t in ORDER if t in analysis.techniques] + [t for t in analysis.techniques if t not in ORDER]


def comparison_rows(a, mark: Callable[[bool, str, str], Text]) -> dict[str, list[Text]]:
    """One list of cells per row of :data:`ROWS`, one cell per technique of :func:`order`;
    ``mark(ok, yes, no)`` draws a verdict."""
    comps = {c.technique: c for c in a.comparisons}
    rows: dict[str, list[Text]] = {k: [] for k in ROWS}
    for tid in order(a):
        r = a.techniques[tid]
        rows["applicable"].append(Text("yes") if r.applicable else Text("no", style="bold yellow"))
        if not r.applicable:
            for k in ROWS[1:]:
                rows[k].append(Text("—", style="dim"))
            continue
        c, o = r.controllability, r.observability
        rows["rank C0"].append(Text(f"{c.rank} / {c.required}"))
        rows["controllable"].append(mark(c.full, "controllable", "uncontrollable"))
        rows["rank O0"].append(Text(f"{o.rank} / {o.required}"))
        rows["observable"].append(mark(o.full, "observable", "unobservable"))
        rows["decided by"].append(Text(c.method if c.method == o.method else f"{c.method} / {o.method}"))
        cp = comps.get(tid)
        for k, attr in (("max|A0-ref|", "max_abs_diff_A0"), ("max|B0-ref|", "max_abs_diff_B0")):
            v = getattr(cp, attr) if cp else None
            rows[k].append(Text("(ref)", style="dim") if cp is None else Text("—", style="dim") if v is None
                           else Text(fmt(v, 4), style="dim" if v == 0 else ""))
    return rows


def all_warnings(a) -> list[str]:
    """The analysis's warnings, then each technique's and its rank tests', tagged with the technique."""
    out = list(a.warnings)
    for tid in order(a):
        r = a.techniques[tid]
        out += [f"[{short(tid)}] {w}" for w in r.warnings]
        if r.applicable:
            out += [f"[{short(tid)}] {w}" for w in r.controllability.warnings + r.observability.warnings]
    return out
