"""The view of one or more analyses that every report template reads (HTML, Markdown, LaTeX).

It holds the canonical JSON dictionary of each analysis (so the reports say what the JSON says)
plus what the JSON leaves out: the LaTeX of the symbolic model, the nomenclature of Table 1 sized
for the arm, the ``C0`` / ``O0`` matrices, numbers formatted to a chosen precision, and figures.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from armrank.core.linear.info import BY_ID, IDS, REFERENCE_ID
from armrank.core.linear.result import Step
from armrank.core.text import number
from armrank.reports.armfigures import ArmDrawings, arm_drawings
from armrank.reports.placement import PlacementView, placement_view
from armrank.reports.view import Facts, TechniqueSummary, facts, summaries
from armrank.reports.view import warnings as view_warnings

DIGITS = 5  # significant digits of numeric matrices, as the paper prints them
ORDER = IDS  # the registry's order: the paper's techniques, the reference last
# Kalman matrices wider than this are shown as their blocks B0, A0 B0, ... (O0: D0, D0 A0, ...)
MAX_FULL_COLS = 12
# the type of a bracketed numeric matrix on the A4 page (report.css): the largest size at which it fits beside
# its label and equation number; a matrix too wide even at the smallest is set in column blocks at the largest
MATRIX_WIDTH_PT = 380.0  # 170 mm of text, less the label "A_0^{4} B_0 =" and the equation number
MATRIX_FONT_PT = (8.0, 7.5, 7.0)
MONO_EM, CELL_PAD_EM, BRACKETS_PT = 0.602, 0.7, 8.0  # DejaVu Sans Mono's advance, .bmat td's padding, the brackets


def fmt(x, digits: int = DIGITS) -> str:
    """A number to ``digits`` significant digits; ``-0`` as ``0``; None as an em dash."""
    if x is None:
        return "—"
    if isinstance(x, str):
        return x
    if isinstance(x, bool):
        return "yes" if x else "no"
    return number(x, digits)


def fmt_matrix(M, digits: int = DIGITS) -> list[list[str]]:
    M = np.atleast_2d(np.asarray(M, float))
    return [[fmt(v, digits) for v in row] for row in M]


def tex_num(s: str) -> str:
    """``2.663e+05`` as ``2.663 \\cdot 10^{5}`` for LaTeX (plain numbers unchanged)."""
    if "e" not in s or s in ("nan", "inf", "-inf"):
        return s
    mant, exp = s.split("e")
    return f"{mant} \\cdot 10^{{{int(exp)}}}"


def matrix_latex(rows: list[list[str]]) -> str:
    body = r" \\ ".join(" & ".join(tex_num(x) for x in r) for r in rows)
    return r"\begin{bmatrix}" + body + r"\end{bmatrix}"


@dataclass
class MatrixView:
    """A numeric matrix for a report: its name (LaTeX and text), formatted entries, equation number."""

    name: str  # plain, e.g. "A0"
    tex: str  # LaTeX name, e.g. "A_0"
    rows: list[list[str]]
    equation: str = ""
    note: str = ""

    @property
    def shape(self) -> str:
        return f"{len(self.rows)} × {len(self.rows[0]) if self.rows else 0}"

    @property
    def ncols(self) -> int:
        return len(self.rows[0]) if self.rows else 0

    @property
    def latex(self) -> str:
        return f"{self.tex} = " + matrix_latex(self.rows) if self.rows and self.ncols else f"{self.tex} = []"

    def width_pt(self, font_pt: float) -> float:
        """The width of the bracketed table at ``font_pt``, from the widest entry of each column (monospace)."""
        cols = zip(*self.rows, strict=True) if self.rows else []
        return font_pt * sum(max(len(x) for x in col) * MONO_EM + CELL_PAD_EM for col in cols) + BRACKETS_PT

    @property
    def font_pt(self) -> float:
        """The largest of :data:`MATRIX_FONT_PT` at which the matrix fits :data:`MATRIX_WIDTH_PT`."""
        return next((f for f in MATRIX_FONT_PT if self.width_pt(f) <= MATRIX_WIDTH_PT), MATRIX_FONT_PT[-1])

    @property
    def size_class(self) -> str:
        """The CSS class of :attr:`font_pt` (``fs80``, ``fs75``, ``fs70``)."""
        return f"fs{round(self.font_pt * 10)}"

    def parts(self) -> list[MatrixView]:
        """The matrix whole, or, when it is too wide for the page even at the smallest size, its column blocks
        (as many columns each as fit at the largest size), each labelled with its columns."""
        if not self.rows or self.width_pt(MATRIX_FONT_PT[-1]) <= MATRIX_WIDTH_PT:
            return [self]
        out, start = [], 0
        while start < self.ncols:
            stop = start + 1
            while stop < self.ncols and self._columns(start, stop + 1).width_pt(MATRIX_FONT_PT[0]) <= MATRIX_WIDTH_PT:
                stop += 1
            out.append(self._columns(start, stop))
            start = stop
        return out

    def _columns(self, start: int, stop: int) -> MatrixView:
        label = rf"{self.tex}\ \text{{(columns {start + 1}–{stop})}}" if stop - start > 1 else rf"{self.tex}\ \text{{(column {stop})}}"
        return MatrixView(f"{self.name} columns {start + 1}-{stop}", label, [r[start:stop] for r in self.rows],
                          self.equation if start == 0 else "", self.note)


@dataclass
class TechniqueView:
    id: str
    s: TechniqueSummary  # what every view says of the technique (reports/view.py)
    matrices: list[MatrixView] = field(default_factory=list)
    kalman: list[MatrixView] = field(default_factory=list)
    paper_equations: dict = field(default_factory=dict)  # matrix -> printed equation number
    steps: list[Step] = field(default_factory=list)  # the technique's steps, with their typeset form

    @property
    def c_views(self) -> list[MatrixView]:
        return [v for v in self.kalman if v.name.startswith("C0")]

    @property
    def o_views(self) -> list[MatrixView]:
        return [v for v in self.kalman if v.name.startswith("O0")]

    @property
    def is_reference(self) -> bool:
        return self.id == REFERENCE_ID

    @property
    def heading(self) -> str:
        t = self.s.title
        return t if t.lower().endswith("technique") or self.is_reference else f"{t} technique"


@dataclass
class ArmView:
    facts: Facts  # the arm, the point, the motors and sensors, the audit (reports/view.py)
    section: str  # "III", "IV", ...
    nomenclature: list[tuple[str, str]]
    parameters: list[dict]
    model_equations: dict[str, list[str]]  # "W" -> ["W_{11} = ...", ...]
    techniques: list[TechniqueView]
    comparison: list[dict]
    why: list[dict]  # per technique: its lost modes and the blocks it changed (why_rows)
    warnings: list[str]
    extras: list[ExtraView]  # accessibility / exact_linearization, when present
    figures: dict[str, str]
    excited_by: str = ""  # what sets the arm moving in the response figure (figures.Excitation.caption)
    model_intro: str = "The nonzero terms"  # numeric chains: the terms evaluated at the operating point
    placement: PlacementView | None = None  # which motors and sensors suffice (``armrank report --placement``)
    drawings: ArmDrawings | None = None  # the arm, its equilibria, its lost modes (reports/armfigures.py)


ROMAN = ["III", "IV", "V", "VI", "VII", "VIII", "IX", "X", "XI", "XII"]


def nomenclature(n: int, m: int, p: int) -> list[tuple[str, str]]:
    """Table 1 of the paper, with the sizes of this arm (n joints, m inputs, p outputs)."""
    N = 2 * n
    return [
        (rf"z_1 \in \mathbb{{R}}^{{{n} \times 1}}", "joint angles or link displacements"),
        (rf"z_2 \in \mathbb{{R}}^{{{n} \times 1}}", "velocities"),
        (rf"W(z_1) \in \mathbb{{R}}^{{{n} \times {n}}}", "matrix with the inertia terms"),
        (rf"V(z_1, z_2) \in \mathbb{{R}}^{{{n} \times {n}}}", "matrix with the Coriolis terms"),
        (rf"X(z_1) \in \mathbb{{R}}^{{{n} \times 1}}", "vector with the gravity terms"),
        (rf"z \in \mathbb{{R}}^{{{N} \times 1}}", "the states"),
        (rf"u \in \mathbb{{R}}^{{{m} \times 1}}", "the inputs (torques or forces of the actuated joints)"),
        (rf"y \in \mathbb{{R}}^{{{p} \times 1}}", "the outputs"),
        (rf"F(z_1, z_2) \in \mathbb{{R}}^{{{N} \times 1}}", "nonlinear function vector"),
        (rf"A_0 \in \mathbb{{R}}^{{{N} \times {N}}}", "constant matrix (state)"),
        (rf"B_0 \in \mathbb{{R}}^{{{N} \times {m}}}", "constant matrix (input)"),
        (rf"D_0 \in \mathbb{{R}}^{{{p} \times {N}}}", "constant matrix (output)"),
        (rf"C_0 \in \mathbb{{R}}^{{{N} \times {N * m}}}", "controllability matrix, eq. (6)"),
        (rf"O_0 \in \mathbb{{R}}^{{{N * p} \times {N}}}", "observability matrix, eq. (7)"),
        (r"H(z_1) = (z_1^T z_1)^{-1} z_1^T", "transformation of the modified linear technique, eq. (22)"),
    ]


_UNIT = re.compile(r"^(.*?)\s*\[([^\]]*)\]\s*$")


def _name_latex(name: str) -> str:
    """``m3`` as ``m_{3}`` (numeric models' plain parameter names)."""
    mt = re.fullmatch(r"([A-Za-z]+)(\d+)", name)
    return f"{mt.group(1)}_{{{mt.group(2)}}}" if mt else name


def parameters(model) -> list[dict]:
    """Tables 2/3 style: symbol, value, unit, description (units from ``model.param_info``)."""
    from armrank.reports.mathsvg import sym_latex

    rows = []
    keys = model.param_symbols if model.symbolic else list(model.params)
    for s in keys:
        info = model.param_info.get(s.name, "")
        mt = _UNIT.match(info)
        desc, unit = (mt.group(1), mt.group(2)) if mt else (info, "")
        rows.append({"name": s.name, "latex": sym_latex(s, model) if model.symbolic else _name_latex(s.name),
                     "value": fmt(model.params[s], 6), "unit": unit, "description": desc})
    return rows


def numeric_model_equations(a, digits: int = DIGITS) -> dict[str, list[str]]:
    """A numeric chain has no symbolic terms: ``W``, ``X`` (and ``F``) at the operating point, eq. (1)
    with ``z_2 = 0`` (``V(z_1, 0) z_2 = 0`` there)."""
    ev = a.model.eval(a.point.q)
    out = {"W": [r"W(q_0) = " + matrix_latex(fmt_matrix(ev.W, digits))],
           "X": [r"X(q_0) = " + matrix_latex(fmt_matrix(np.asarray(ev.X).reshape(-1, 1), digits))]}
    F = np.asarray(ev.F, float)
    if np.any(F != 0):
        out["F"] = [r"F = " + matrix_latex(fmt_matrix(F, digits))]
    return out


def _blocks(M: np.ndarray, size: int, axis: int, names: list[str], eq: str, what: str) -> list[MatrixView]:
    """``C0`` by its column blocks ``A0^k B0`` (``O0`` by its row blocks ``D0 A0^k``), the zero tail
    collapsed into one line, so that a long chain stays legible."""
    k_total = len(names)
    blks = [M[:, k * size:(k + 1) * size] if axis == 1 else M[k * size:(k + 1) * size, :] for k in range(k_total)]
    last = max([k for k, b in enumerate(blks) if np.any(b)], default=-1)
    out = [MatrixView(f"{what} block {k + 1}", names[k], fmt_matrix(blks[k]), eq if k == 0 else "") for k in range(last + 1)]
    if last + 1 < k_total:
        zeros = names[last + 1] if last + 2 == k_total else f"{names[last + 1]} = \\dots = {names[-1]}"
        out.append(MatrixView(f"{what} zero blocks", zeros, [["0"]], eq if last < 0 else "", "zero"))
    return out


def _kalman_views(r, eq_c: str, eq_o: str) -> list[MatrixView]:
    """``C0`` and ``O0`` (eqs. 6-7): whole when small, else by blocks (see :func:`_blocks`)."""
    n2 = r.A0.shape[0]
    C, O = r.controllability.matrix, r.observability.matrix
    m, p = r.B0.shape[1], r.D0.shape[0]
    out = []
    if m == 0 or C.shape[1] <= min(MAX_FULL_COLS, 2 * n2):
        out.append(MatrixView("C0", "C_0", fmt_matrix(C) if C.size else [], eq_c))
    else:
        names = ["B_0", "A_0 B_0"] + [f"A_0^{{{k}}} B_0" for k in range(2, n2)]
        out += _blocks(C, m, 1, names, eq_c, "C0")
    if p == 0 or O.shape[0] <= min(MAX_FULL_COLS, 2 * n2):
        out.append(MatrixView("O0", "O_0", fmt_matrix(O) if O.size else [], eq_o))
    else:
        names = ["D_0", "D_0 A_0"] + [f"D_0 A_0^{{{k}}}" for k in range(2, n2)]
        out += _blocks(O, p, 0, names, eq_o, "O0")
    return out


def _paper_equations(audit, tid: str) -> dict[str, str]:
    return {r.matrix: r.equation for r in audit if r.technique == tid}


GENERAL_EQS = {tid: i.matrix_equations for tid, i in BY_ID.items()}  # when the paper prints no arm-specific one


def technique_view(tid: str, r, s: TechniqueSummary, audit) -> TechniqueView:
    eqs = {**GENERAL_EQS.get(tid, {}), **_paper_equations(audit, tid)}
    tv = TechniqueView(tid, s, paper_equations=eqs, steps=list(r.steps))
    if r.applicable and r.A0 is not None:
        tv.matrices = [MatrixView(k, k[0] + "_0", fmt_matrix(getattr(r, k)) if getattr(r, k).size else [], eqs.get(k, ""))
                       for k in ("A0", "B0", "D0")]
        tv.kalman = _kalman_views(r, eqs.get("C0", ""), eqs.get("O0", ""))
    return tv


def comparison_rows(a) -> list[dict]:
    """Table "comparison of results" of the reports, one row per technique, from the view model (reports/view.py)."""
    rows = []
    for s in summaries(a):
        row = {"id": s.id, "is_reference": s.is_reference, "title": s.title, "equations": s.equations,
               "applicable": s.applicable, "reason": s.reason, "verdict": s.verdict}
        if s.applicable and s.controllability is not None and s.observability is not None:
            c, o = s.controllability, s.observability
            row.update(rank_c=f"{c.rank}/{c.required}", controllable="undecided" if c.verdict is None else c.full,
                       gap_c=fmt(c.gap, 3), rank_o=f"{o.rank}/{o.required}",
                       observable="undecided" if o.verdict is None else o.full, method=c.method,
                       tau_c=c.distance or "—", tau_o=o.distance or "—",
                       dA="—" if s.is_reference else fmt(s.max_abs_diff_A0, 3),
                       dB="—" if s.is_reference else fmt(s.max_abs_diff_B0, 3), agrees=s.agrees)
        rows.append(row)
    return rows


def why_rows(a) -> list[dict]:
    """Why the techniques disagree, one row per technique (the reference last): the modes it finds
    uncontrollable and unobservable with the states they move (core/linear/modes.py) and the blocks of
    ``A0, B0`` it changed against the reference (core/analysis/why.py), from the view model; a technique that
    does not apply says so, with its own reason, in the last column."""
    rows = []
    for s in summaries(a):
        if not s.applicable or s.controllability is None or s.observability is None:
            rows.append({"id": s.id, "title": s.title, "is_reference": s.is_reference, "agrees": None,
                         "verdict": s.verdict, "modes_c": "—", "modes_o": "—", "dropped": s.reason or s.verdict})
            continue
        rows.append({"id": s.id, "title": s.title, "is_reference": s.is_reference, "agrees": s.agrees,
                     "verdict": s.verdict, "modes_c": s.controllability.modes, "modes_o": s.observability.modes,
                     "dropped": "(reference)" if s.is_reference else "; ".join(s.dropped) or "same A0, B0"})
    return rows


@dataclass
class ExtraView:
    """A section beyond the linear tests: a few labelled facts and, optionally, one table."""

    title: str
    facts: list[tuple[str, str]]
    headers: list[str] = field(default_factory=list)
    rows: list[list[str]] = field(default_factory=list)


def _extras(a) -> list[ExtraView]:
    """The nonlinear tests (``accessibility``, ``exact_linearization``) as report sections, from their results'
    own records (``to_json``, to the digits the canonical JSON writes)."""
    from armrank.reports.canonical import determined, nonlinear_dict

    out = []
    acc = None if a.accessibility is None else determined(nonlinear_dict(a.accessibility), ("accessibility",))
    lel = None if a.exact_linearization is None else determined(nonlinear_dict(a.exact_linearization), ("exact_linearization",))
    if acc is not None:
        out.append(_accessibility_view(acc))
    if lel is not None:
        out.append(_lel_view(lel))
    return out


def _accessibility_view(acc: dict) -> ExtraView:
    title = "Nonlinear accessibility and observability (Lie algebra rank conditions)"
    if not acc.get("computed"):
        return ExtraView(title, [("computed", "no"), ("reason", fmt(acc.get("reason")))])
    c, o = acc.get("controllability") or {}, acc.get("observability") or {}
    facts = [("drift and inputs", f"{acc.get('drift', '—')}; " + ", ".join(acc.get("inputs") or [])),
             ("outputs", ", ".join(acc.get("outputs") or []) or "—"),
             ("accessibility", f"{c.get('verdict', '—')}: rank {c.get('rank', '—')} of {c.get('required', '—')} "
                               f"({c.get('stopped') or ''})"),
             ("observability", f"{o.get('verdict', '—')}: rank {o.get('rank', '—')} of {o.get('required', '—')} "
                               f"({o.get('stopped') or ''})")]
    by_depth: dict[int, list[str]] = {}
    for col, part in ((0, c), (1, o)):
        for r in part.get("rank_per_depth") or []:
            row = by_depth.setdefault(int(r["depth"]), ["—", "—", "—"])
            row[col] = f"{r['rank']} ({r['vectors']} vectors)"
            row[2] = r.get("how") or row[2]
    rows = [[str(k), *v] for k, v in sorted(by_depth.items())]
    return ExtraView(title, facts, ["depth", "rank of the accessibility distribution", "rank of the observation space", "how"], rows)


def _lel_view(e: dict) -> ExtraView:
    title = "Exact linearization of the end effector (Kreutz 1987, theorem LEL)"
    if not e.get("computed"):
        return ExtraView(title, [("computed", "no"), ("reason", fmt(e.get("reason")))])
    facts = [("output y = h(q)", ", ".join(e.get("output_expr") or []) or fmt(e.get("output"))),
             ("verdict", ("holds: " if e.get("lel") else "does not hold: ") + fmt(e.get("reason"))),
             ("rank J(q0)", f"{e.get('jacobian_rank')} of m = {e.get('output_dim')} (singular values "
                            + ", ".join(fmt(x) for x in e.get("jacobian_singular_values") or [])
                            + f"; tolerance {fmt(e.get('jacobian_tolerance'), 3)})")]
    sc = e.get("singular_configurations") or {}
    if sc.get("listed"):
        facts.append(("singular configurations", "; ".join(sc.get("equations") or []) + " — solutions: "
                      + ", ".join(sc.get("solutions") or []) or "none"))
    elif sc:
        facts.append(("singular configurations", fmt(sc.get("reason"))))
    fb = e.get("feedback") or {}
    if fb:
        facts.append(("linearizing feedback", f"tau = {fb.get('tau', '')}; {fb.get('xi', '')}"))
    ck = e.get("closed_loop_check") or {}
    if ck.get("ran"):
        facts.append(("closed-loop check", f"{'passed' if ck.get('ok') else 'FAILED'}: max |y'' - u| = "
                      f"{fmt(ck.get('max_abs_residual_y_ddot_minus_u'), 3)}, max |y - y_ref| = {fmt(ck.get('max_abs_error_y'), 3)} "
                      f"over {fmt(ck.get('t_final'))} s ({ck.get('integrator', '')})"))
    elif ck:
        facts.append(("closed-loop check", "not run: " + fmt(ck.get("reason"))))
    return ExtraView(title, facts)


def arm_view(a, index: int, figures: bool = True) -> ArmView:
    from armrank.reports.mathsvg import entry_equations

    m = a.model
    by_id = {s.id: s for s in summaries(a)}
    techs = [technique_view(tid, a.techniques[tid], by_id[tid], a.audit) for tid in ORDER if tid in a.techniques]
    warnings = [w.titled() for w in view_warnings(a)]
    if m.symbolic:
        eqs = {
            "W": entry_equations(m, "W", m.W, symmetric=True),
            "V": entry_equations(m, "V", m.V),
            "X": entry_equations(m, "X", m.X),
        }
        if m.friction is not None and any(e != 0 for e in m.friction):
            eqs["F"] = entry_equations(m, "F", m.friction)
    else:
        eqs = numeric_model_equations(a)
    figs, excited_by = {}, ""
    if figures:
        from armrank.reports.figures import response_svg, singular_values_svg

        response, excited_by, left_out = response_svg(a, f"fig{index}r")
        figs = {"response": response, "singular_values": singular_values_svg(a, f"fig{index}s")}
        if left_out:
            warnings = [*warnings, left_out]
    return ArmView(
        facts=facts(a),
        section=ROMAN[index] if index < len(ROMAN) else str(index + 3),
        nomenclature=nomenclature(m.n, len(a.io.actuated),
                                  techs[-1].matrices[2].rows.__len__() if techs and techs[-1].matrices else len(a.io.sensed)),
        parameters=parameters(m),
        model_equations=eqs,
        techniques=techs,
        comparison=comparison_rows(a),
        why=why_rows(a),
        warnings=warnings,
        extras=_extras(a),
        figures=figs,
        excited_by=excited_by,
        drawings=arm_drawings(a) if figures else None,
        model_intro="The nonzero terms" if m.symbolic else
        "A numeric model (no symbolic terms): W and X evaluated at the operating point q0, where z2 = 0 and so V(z1, 0) z2 = 0",
    )


def report_view(analyses: list, figures: bool = True, stamp: str | None = None, placements: list | None = None) -> dict:
    """The view of a report; ``placements`` (one :class:`~armrank.core.analysis.placement.Placement` per
    analysis) add each arm's section "which motors and sensors suffice"."""
    from armrank.reports.versions import stamp as version_stamp

    arms = [arm_view(a, i, figures) for i, a in enumerate(analyses)]
    for arm, p in zip(arms, placements or [], strict=False):
        arm.placement = placement_view(p)
    names = ", ".join(a.model.name for a in analyses)
    return {
        "title": f"Controllability and observability of {names}",
        "arms": arms,
        "stamp": stamp if stamp is not None else version_stamp(),
        "digits": DIGITS,
    }
