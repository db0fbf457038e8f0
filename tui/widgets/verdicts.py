"""Verdict badges, the comparison table and one column per technique."""

from __future__ import annotations

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import VerticalScroll
from textual.widgets import DataTable, Static

from armrank.reports.terminal import (  # noqa: F401 - all_warnings, why_text: for the screens
    all_warnings,
    comparison_rows,
    decided_by,
    distance_cell,
    fmt,
    matrix_text,
    modes_cell,
    order,
    short,
    vector_text,
    why_text,
)


def badge(ok: bool | None, yes: str, no: str, unknown: str = "n/a") -> Text:
    """A verdict badge that reads without colour too (NO_COLOR): a mark and a word (``? undecided``)."""
    if ok is None:
        return Text(f" – {unknown} " if unknown == "n/a" else f" ? {unknown} ", style="bold yellow")
    return Text(f" ✔ {yes} " if ok else f" ✘ {no} ", style="bold #ffffff on #1e7b34" if ok else "bold #ffffff on #a4161a")


def verdict_pair(r) -> tuple[str, str]:
    """("controllable"|"uncontrollable"|"n/a", "observable"|"unobservable"|"n/a") of a technique."""
    if not r.applicable:
        return "n/a", "n/a"
    return r.controllability.word, r.observability.word


def headline(a) -> Text:
    """The verdict in one line, first on the summary: the reference's, then the techniques that disagree
    with it (``reference (exact): controllable, observable; disagreeing: modified linear``)."""
    from armrank.reports.view import summaries

    ss = summaries(a)
    ref = next((s for s in ss if s.is_reference), None)
    t = Text(no_wrap=False)
    if ref is None:
        return t
    t.append(f"{ref.short}: ", style="bold")
    t.append(ref.verdict, style="bold")
    others = [s for s in ss if not s.is_reference]
    off = [s.short for s in others if s.agrees is False]
    unsure = [s.short for s in others if s.agrees == "undecided"]
    if off:
        t.append("; disagreeing: ")
        t.append(", ".join(off), style="bold red")
    if unsure:
        t.append("; undecided: " + ", ".join(unsure), style="yellow")
    if not off and not unsure:
        t.append("; every applicable technique agrees" if any(s.applicable for s in others) else "")
    skipped = [s.short for s in others if not s.applicable]
    if skipped:
        t.append("; not applicable: " + ", ".join(skipped), style="dim")
    return t


def summary_order(a) -> list[str]:
    """The summary table's columns: the reference first (always in sight at 80 columns), then the paper's order."""
    from armrank.reports.view import summaries

    ref = next((s.id for s in summaries(a) if s.is_reference), None)
    return sorted(order(a), key=lambda tid: tid != ref)


def fill_summary(table: DataTable, a) -> None:
    """The comparison of results at the operating point (the paper's III.D / IV.D), one column per technique,
    the reference first."""
    table.clear(columns=True)
    table.fixed_columns = 2  # the row names and the reference stay when the techniques' columns scroll sideways
    table.add_column("", key="row")
    cols = order(a)
    shown = summary_order(a)
    for tid in shown:
        table.add_column(short(tid), key=tid)
    for k, cells in comparison_rows(a, lambda ok, yes, no: badge(ok, "yes", "no", "undecided"), compact=True).items():
        by = dict(zip(cols, cells, strict=True))
        table.add_row(Text(k, style="bold"), *(by[tid] for tid in shown), key=k)


class TechniqueColumn(VerticalScroll):
    """One technique: applicability, verdict badges, ranks, ``A0``, ``B0``, ``D0`` and warnings."""

    DEFAULT_CSS = ""

    def __init__(self, tid: str, **kw):
        super().__init__(id=f"col-{tid}", classes="technique", **kw)
        self.tid = tid
        self.verdict: tuple[str, str] = ("", "")
        self.matrix_width = 0  # the widest line of A0, B0, D0 as drawn (the card never wraps them)

    def compose(self) -> ComposeResult:
        yield Static(short(self.tid), classes="col-title")
        yield Static("", id=f"verdict-{self.tid}", classes="col-verdict")
        yield Static("", id=f"body-{self.tid}", classes="col-body")
        yield Static("", id=f"warn-{self.tid}", classes="col-warn")

    def show(self, a, digits: int) -> None:
        r = a.techniques[self.tid]
        self.verdict = verdict_pair(r)
        v = Text()
        v.append(f"{r.equations}\n", style="italic")
        if not r.applicable:
            v.append(" – not applicable ", style="bold yellow")
            v.append("\n" + r.reason)
        else:
            c, o = r.controllability, r.observability
            v.append_text(badge(c.verdict, "controllable", "uncontrollable", "controllability undecided"))
            v.append(f"  rank C0 {c.rank}/{c.required}\n")
            v.append_text(badge(o.verdict, "observable", "unobservable", "observability undecided"))
            v.append(f"  rank O0 {o.rank}/{o.required}")
        self.query_one(f"#verdict-{self.tid}", Static).update(v)
        b = Text(no_wrap=True, overflow="ignore")
        if r.applicable:
            for name in ("A0", "B0", "D0"):
                b.append_text(matrix_text(getattr(r, name), digits, label=name))
                b.append("\n")
        self.matrix_width = max((len(line) for line in b.plain.splitlines()), default=0)
        self.query_one(f"#body-{self.tid}", Static).update(b)
        from armrank.reports.view import summaries

        sv = next(x for x in summaries(a) if x.id == self.tid)  # the warnings as every view words them
        ws = list(sv.warnings) + ([w for t in sv.tests() for w in t.warnings] if sv.controllability and sv.observability else [])
        w = Text()
        if ws:
            w.append("warnings\n", style="bold yellow")
            for x in ws:
                w.append("• " + x + "\n")
        self.query_one(f"#warn-{self.tid}", Static).update(w)


CARD_CHROME = 4  # border and padding of a card, in columns
MIN_CARD = 34  # narrowest card: the verdict badges and rank lines fit


def cards_per_row(width: int, matrix_widths: list[int]) -> int:
    """How many technique cards share a row of ``width`` columns: as many as fit with their widest
    matrix unwrapped (at least one; a lone card wider than the screen scrolls sideways)."""
    need = max([MIN_CARD] + [w + CARD_CHROME for w in matrix_widths])
    return max(1, min(len(matrix_widths) or 1, width // need))


def rank_text(a, tid: str, digits: int) -> Text:
    """``C0``, ``O0`` of one technique with singular values, tolerance and gap (eqs. 6-7)."""
    r = a.techniques[tid]
    t = Text()
    t.append(short(tid) + "\n", style="bold underline")
    if not r.applicable:
        t.append("not applicable: " + r.reason + "\n", style="yellow")
        return t
    for name, rt in (("C0", r.controllability), ("O0", r.observability)):
        t.append_text(badge(rt.verdict, f"{rt.kind}: rank {rt.rank}/{rt.required}", f"{rt.kind}: rank {rt.rank}/{rt.required}",
                            f"{rt.kind}: undecided (float64 rank {rt.rank}/{rt.required})"))
        how = decided_by(rt)
        t.append(f"  decided by {rt.method}" + ("" if how == rt.method else f" — {how}"
                 + (" (float64's verdict shown, not certified)" if how == "undecided" else "")) + "\n")
        t.append("singular values ", style="bold")
        t.append(vector_text(rt.singular_values, digits) + "\n")
        t.append(f"tolerance {fmt(rt.tolerance, 3)}   gap σr/σr+1 {'—' if rt.gap is None else fmt(rt.gap, 3)}\n")
        t.append(f"distance to {'uncontrollability' if rt.kind == 'controllability' else 'unobservability'} ", style="bold")
        t.append(distance_cell(rt).plain + "\n")
        if modes_cell(rt, rt.required // 2).plain != "none":
            t.append("modes ", style="bold")
            t.append(modes_cell(rt, rt.required // 2).plain + "\n")
        t.append_text(matrix_text(rt.matrix, digits, label=f"{name} ({rt.matrix.shape[0]}x{rt.matrix.shape[1]})"))
        t.append("\n\n")
    return t
