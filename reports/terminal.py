"""The terminal format (Rich): matrices as aligned text, the comparison of results (the paper's
III.D / IV.D) as cells, and the whole analysis as the command line prints it.

The command line and the terminal UI's summary both read their cells from here; Rich only, so the
command line never imports Textual."""

from __future__ import annotations

from collections.abc import Callable

from rich.console import Console, Group
from rich.panel import Panel
from rich.table import Table
from rich.text import Text

from armrank.core.text import number, vector
from armrank.reports.escape import rich_text, visible
from armrank.reports.view import TestView, agreement, order, short, summaries, test_view, title  # noqa: F401 - re-exported
from armrank.reports.view import warnings as view_warnings

MIN_DIGITS, MAX_DIGITS, DEFAULT_DIGITS = 2, 10, 4


def fmt(x: float, digits: int = DEFAULT_DIGITS) -> str:
    """``x`` to ``digits`` significant digits (the one formatter, :func:`armrank.core.text.number`)."""
    return number(x, digits)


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
    return vector(v, digits)


ROWS = ("applicable", "rank C0", "controllable", "rank O0", "observable", "decided by", "dist. uncontr.", "dist. unobs.",
        "uncontr. modes", "unobs. modes", "max|A0-ref|", "max|B0-ref|", "vs reference")


COMPACT_DROPS = ("dist. uncontr.", "dist. unobs.", "uncontr. modes", "unobs. modes", "vs reference")


def comparison_rows(a, mark: Callable[[bool | None, str, str], Text], compact: bool = False) -> dict[str, list[Text]]:
    """One list of cells per row of :data:`ROWS` (the modes rows only when some technique has a mode),
    one cell per technique of :func:`order`, from the view model (reports/view.py); ``mark(ok, yes, no)`` draws a
    verdict (``ok`` None: undecided).  ``compact`` (the terminal UI's summary, which must fit 80x24) leaves out
    the distances, the modes and the blocks dropped: the UI shows them in each technique's rank tests (``rank_text``)."""
    rows: dict[str, list[Text]] = {k: [] for k in ROWS}
    for s in summaries(a):
        rows["applicable"].append(Text("yes") if s.applicable else Text("no", style="bold yellow"))
        if not s.applicable or s.controllability is None or s.observability is None:
            for k in ROWS[1:]:
                rows[k].append(Text("—", style="dim"))
            continue
        c, o = s.controllability, s.observability
        rows["rank C0"].append(Text(f"{c.rank} / {c.required}"))
        rows["controllable"].append(mark(c.verdict, "controllable", "uncontrollable"))
        rows["rank O0"].append(Text(f"{o.rank} / {o.required}"))
        rows["observable"].append(mark(o.verdict, "observable", "unobservable"))
        dc, do = (c.decided_by_short, o.decided_by_short) if compact else (c.decided_by, o.decided_by)
        rows["decided by"].append(Text(dc if dc == do else f"{dc} / {do}"))
        rows["dist. uncontr."].append(_distance(c))
        rows["dist. unobs."].append(_distance(o))
        rows["uncontr. modes"].append(Text(c.modes, style="" if c.modes != "none" else "dim"))
        rows["unobs. modes"].append(Text(o.modes, style="" if o.modes != "none" else "dim"))
        for k, v in (("max|A0-ref|", s.max_abs_diff_A0), ("max|B0-ref|", s.max_abs_diff_B0)):
            rows[k].append(Text("(ref)", style="dim") if s.is_reference else Text("—", style="dim") if v is None
                           else Text(fmt(v, 4), style="dim" if v == 0 else ""))
        rows["vs reference"].append(Text("(ref)", style="dim") if s.is_reference else
                                    Text("; ".join(s.dropped) or "same A0, B0", style="" if s.dropped else "dim"))
    for k in ("uncontr. modes", "unobs. modes"):  # shown only where some technique has such a mode
        if all(c.plain in ("none", "—") for c in rows[k]):
            del rows[k]
    if compact:  # a small screen (the terminal UI's summary): the paper's rows only
        rows = {k: v for k, v in rows.items() if k not in COMPACT_DROPS}
    return rows


def _distance(t: TestView) -> Text:
    if t.distance is None:
        return Text("—", style="dim")
    return Text(t.distance, style="" if t.distance_certified else "yellow")


def distance_cell(rt) -> Text:
    """A rank test's distance to losing its rank (uncontrollability, unobservability) as its bracket."""
    return _distance(test_view(rt))


def modes_cell(rt, n: int) -> Text:
    """The uncontrollable (unobservable) modes of a rank test and the states they move: ``s = 0: moves q2, dq2``."""
    modes = test_view(rt).modes
    return Text(modes, style="" if modes != "none" else "dim")


def why_text(a) -> Text:
    """Why the techniques disagree, one entry per technique (the reference last): what it says, whether the
    reference says the same, the modes it loses and the states they move, and the blocks of ``A0, B0`` it
    changed (the comparison rows "uncontr. modes", "unobs. modes", "vs reference" as lines, for the terminal
    UI's summary, where a table of them would not fit 80 columns); a technique that does not apply says so
    and why (its own reason: the linear technique's Remark 2 for a prismatic joint)."""
    t = Text()
    t.append("why the techniques disagree\n", style="bold")
    for s in summaries(a):
        if not s.applicable or s.controllability is None or s.observability is None:
            t.append(f"• {s.short}", style="bold")
            t.append(": not applicable", style="yellow")
            t.append(f": {s.reason}\n" if s.reason else "\n")
            continue
        t.append(f"• {s.short}", style="bold")
        t.append(f": {s.verdict}")
        if s.agrees is not None:
            t.append({True: " (agrees)", False: " (disagrees with the reference)", "undecided": " (undecided)"}[s.agrees],
                     style={True: "green", False: "bold red", "undecided": "yellow"}[s.agrees])
        t.append("\n")
        for label, tv in (("uncontrollable", s.controllability), ("unobservable", s.observability)):
            if tv.modes != "none":
                t.append(f"  {label} mode{'s' if ';' in tv.modes else ''} {tv.modes}\n")
        if not s.is_reference:
            t.append("  changed: " + ("; ".join(s.dropped) or "same A0, B0") + "\n", style="" if s.dropped else "dim")
    return t


def decided_by(rt, compact: bool = False) -> str:
    """How a rank test's verdict was decided: the method (float64 staircase) or its ``decision``
    when extended precision or the input's precision took part (``confirmed at 50 digits``, ``decided at ...``,
    ``undecided``, ``input precision``); ``compact`` shortens ``confirmed at 50 digits`` to ``50 digits``, so the
    summary keeps every column on 80 columns."""
    v = test_view(rt)
    return v.decided_by_short if compact else v.decided_by


def all_warnings(a) -> list[str]:
    """The analysis's warnings, then each technique's and its rank tests', tagged with the technique."""
    return [w.tagged() for w in view_warnings(a)]


def verdict_text(ok: bool | None, yes: str, no: str) -> Text:
    if ok is None:
        return Text("undecided", style="bold yellow")
    return Text(yes if ok else no, style="bold green" if ok else "bold red")


def summary_table(a) -> Table:
    tab = Table(title=rich_text(f"{a.model.name}: comparison of results at {a.point.label}"), show_lines=False)
    tab.add_column("")
    for tid in order(a):
        tab.add_column(short(tid), justify="center")
    for k, cells in comparison_rows(a, verdict_text).items():
        tab.add_row(k, *cells)
    return tab


def matrices_table(a, width: int) -> Table:
    """``A0``, ``B0`` with one column per technique when every matrix fits unwrapped in ``width``
    columns, else one row per technique (a matrix row is never broken)."""
    cells = {tid: {name: matrix_text(getattr(a.techniques[tid], name)) if a.techniques[tid].applicable
                   else rich_text(a.techniques[tid].reason, style="yellow") for name in ("A0", "B0")} for tid in order(a)}
    widest = {tid: max(max((len(x) for x in c.plain.splitlines()), default=0) for name, c in d.items()
                       if a.techniques[tid].applicable) if a.techniques[tid].applicable else 0 for tid, d in cells.items()}
    side_by_side = 4 + sum(w + 3 for w in widest.values()) <= width
    tab = Table(show_header=True, title="A0, B0 per technique")
    if side_by_side:
        tab.add_column("")
        for tid in order(a):
            tab.add_column(short(tid), no_wrap=a.techniques[tid].applicable)
        for name in ("A0", "B0"):
            tab.add_row(name, *[cells[tid][name] for tid in order(a)])
        return tab
    tab.add_column("technique")
    tab.add_column("A0", no_wrap=True)
    tab.add_column("B0", no_wrap=True)
    for tid in order(a):
        if a.techniques[tid].applicable:
            tab.add_row(short(tid), cells[tid]["A0"], cells[tid]["B0"])
        else:
            tab.add_row(Text.assemble(short(tid) + "\n", ("not applicable: " + visible(a.techniques[tid].reason), "yellow")), "", "")
    return tab


def render(a, console: Console, matrices: bool = True) -> None:
    m = a.model
    console.print(rich_text(f"{m.name} — {m.source} [{m.kind}]", style="bold"))
    console.print(rich_text(f"engine: {m.engine}" + (f" ({m.engine_reason})" if m.engine_reason else ""), style="dim"))
    console.print(rich_text(f"joints {'-'.join(m.joint_types)}; actuated {', '.join(str(j + 1) for j in a.io.actuated) or 'none'}; "
                            f"outputs {', '.join(a.io.sensed) or 'none'}; point {a.point.label}, u0 = {vector(a.point.u, 5)}"))
    console.print(summary_table(a))
    if matrices:
        console.print(matrices_table(a, console.width))
    from armrank.core.analysis.analyze import nonlinear_summary

    nl = nonlinear_summary(a)
    if nl:
        tab = Table(show_header=True, title="nonlinear tests (beside the linear ones)")
        tab.add_column("test", style="bold")
        tab.add_column("result")
        for name, text, ok in nl:
            tab.add_row(rich_text(name), rich_text(text, style="" if ok is None else "green" if ok else "red"))
        console.print(tab)
    warns = all_warnings(a)
    if warns:
        console.print(Panel(Group(*[rich_text("• " + w) for w in warns]), title="warnings", border_style="yellow"))
    if a.audit:
        t = Table(title="reproduction audit: printed vs computed")
        for c in ("eq.", "technique", "matrix", "max |diff|", "matches", "note"):
            t.add_column(c)
        for r in a.audit:
            t.add_row(rich_text(r.equation), rich_text(title(r.technique)), rich_text(r.matrix),
                      fmt(r.max_abs_diff, 4) if r.max_abs_diff is not None else "—", verdict_text(r.matches, "yes", "no"), rich_text(r.note))
        console.print(t)
