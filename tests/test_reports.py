"""Reports: golden files, determinism, the PDF's text, the LaTeX build, and the fault paths.

WeasyPrint renders take seconds, so the PDF is rendered once per session (fixture ``pdf``).
"""

import io
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import run_cli

GOLDEN = Path(__file__).parent / "golden"
sys.path.insert(0, str(GOLDEN))
import make_golden  # noqa: E402


@pytest.fixture(scope="session")
def paper_list(paper):
    return [paper["scara"], paper["two-link"]]


@pytest.fixture(scope="session")
def rendered(paper_list):
    return {fmt: make_golden.render(paper_list, fmt) for fmt in make_golden.FORMATS}


@pytest.mark.parametrize("fmt", make_golden.FORMATS)
def test_golden(rendered, fmt):
    """Regenerate with `make golden` (and review the diff) when a change is intended."""
    expected = (GOLDEN / f"paper.{fmt}").read_text(encoding="utf-8")
    assert rendered[fmt] == expected, f"paper.{fmt} differs from tests/golden; run `make golden` if intended"


@pytest.fixture(scope="session")
def placement_report(pendubot_placement):
    from armrank.core.analysis.pipeline import Request, analyze_request

    return [analyze_request(Request(make_golden.PLACEMENT_TARGET))], [pendubot_placement]


@pytest.mark.parametrize("fmt", make_golden.PLACEMENT_FORMATS)
def test_placement_golden(placement_report, fmt):
    """`armrank report pendubot --placement`: the answer (minimal motor and sensor sets, with tau) and the tables."""
    expected = (GOLDEN / f"placement-{make_golden.PLACEMENT_TARGET}.{fmt}").read_text(encoding="utf-8")
    an, pls = placement_report
    got = make_golden.render(an, fmt, pls)
    assert got == expected, f"placement-pendubot.{fmt} differs from tests/golden; run `make golden` if intended"


def test_placement_section_puts_the_answer_before_the_tables(placement_report):
    from armrank.reports.context import report_view
    from armrank.reports.html import render_html

    an, pls = placement_report
    md = make_golden.render(an, "md", pls)
    head = md.index("### E. Which motors and sensors suffice")
    # tau 0.3762: an upper bound, rounded up
    answer = md.index("- **minimal motor sets (exact reference controllable): {joint 1} tau 0.377; {joint 2} tau 0.0555**", head)
    assert head < answer < md.index("| motors | point |", head) < md.index("| sensors | point |", head) < md.index("### Warnings", head)
    h = render_html(an, view=report_view(an, figures=False, stamp="x", placements=pls))
    i = h.index("<h3>E. Which motors and sensors suffice</h3>")
    assert i < h.index("<strong>minimal motor sets", i) < h.index("<th>motors</th>", i) < h.index("<th>sensors</th>", i)
    assert '<td class="num">0.377</td>' in h[i:]
    assert "placement" not in make_golden.render(an, "json")  # without --placement the JSON is unchanged
    assert '"schema": "armrank.placement/1"' in make_golden.render(an, "json", pls)


def test_render_twice_identical_bytes(paper_list, rendered):
    for fmt in ("html", "json", "md", "tex"):
        assert make_golden.render(paper_list, fmt) == rendered[fmt], fmt


def test_html_keeps_latex_source_and_paper_sections(rendered):
    h = rendered["html"]
    for s in ("III. scara robotic arm", "IV. two-link robotic arm", "A. Linearization technique", "B. Linear technique",
              "C. Modified linear technique", "D. Comparison of results", "Reproduction audit", "Warnings",
              "Nomenclature of the scara arm", "Parameters of the two-link arm"):
        assert s in h, s
    # symbolic model as typeset math with its LaTeX source alongside
    assert 'data-latex="W_{33} = m_{3}"' in h
    assert 'data-latex="X_{2} = \\frac{g l_{2} m_{2} \\cos{\\left(z_{12} \\right)}}{2}"' in h
    assert h.count("<svg") > 40 and "<math" not in h
    # equation numbers of the paper beside the matrices
    for eq in ("(31)", "(32)", "(33)", "(37)", "(38)", "(39)", "(42)", "(43)", "(44)", "(48)", "(54)", "(56)"):
        assert f'<span class="eqno">{eq}</span>' in h, eq
    assert "not applicable: the linear technique applies only to arms whose joints are all rotational" in h
    assert "data:image/svg+xml;base64," in h  # the two figures per arm
    assert h.count('<img alt=') == 4


def test_numbers_in_reports_are_the_computed_ones(paper, rendered):
    from armrank.reports.context import fmt

    b = paper["scara"].techniques["modified_linear"].B0
    w = paper["two-link"].techniques["reference"].B0
    for x in (b[3, 0], b[3, 1], b[4, 1], w[2, 0], w[3, 1]):
        s = fmt(x)
        for f in ("html", "md", "tex"):
            assert s in rendered[f], (f, s)
    assert fmt(-0.0) == "0" and fmt(1 / 3) == "0.33333" and fmt(None) == "—"


def test_markdown_and_latex_shape(rendered):
    md, tex = rendered["md"], rendered["tex"]
    assert md.startswith("# Controllability and observability of scara, two-link")
    assert "| Linear technique | eqs. (8)-(17) | — | not applicable |" in md
    assert "$$A_0 = \\begin{bmatrix}" in md
    assert tex.startswith("% armrank report") and tex.rstrip().endswith("\\end{document}")
    assert tex.count("\\begin{bmatrix}") == tex.count("\\end{bmatrix}") > 20
    assert "\\tag*{(31)}" in tex
    assert "_" not in "".join(l for l in tex.splitlines() if l.startswith("\\item ") and "$" not in l).replace("\\_", "")


def test_nonlinear_sections_show_the_computed_ranks(paper):
    """The accessibility and LEL sections carry the ranks per depth and the reasons, in every format."""
    from armrank.reports.html import render_html
    from armrank.reports.markdown import render_markdown

    a = paper["two-link"]
    md = render_markdown([a])
    acc = a.accessibility.controllability
    assert "### Nonlinear accessibility and observability" in md
    for r in acc.rank_per_depth:
        assert f"| {r.depth} | {r.rank} ({r.vectors} vectors) |" in md
    assert f"| accessibility | {acc.verdict}: rank {acc.rank} of 4" in md
    # the verbatim two-link has no end-effector map: the LEL section says so instead of inventing one
    assert "| reason | the verbatim model 'two-link' has no end-effector kinematics h(q) |" in md
    assert "<h3>Exact linearization of the end effector (Kreutz 1987, theorem LEL)</h3>" in render_html([a], stamp="x")


def test_footer_has_version_stamp(paper):
    from importlib.metadata import version

    from armrank.reports.markdown import render_markdown

    md = render_markdown([paper["two-link"]])
    assert f"armrank {version('armrank')}" in md and f"sympy {version('sympy')}" in md


@pytest.mark.skipif(shutil.which("pdflatex") is None, reason="no TeX installation")
def test_latex_compiles_standalone(rendered, tmp_path):
    (tmp_path / "paper.tex").write_text(rendered["tex"])
    r = subprocess.run(["pdflatex", "-interaction=nonstopmode", "-halt-on-error", "paper.tex"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout[-2000:]
    assert "Overfull \\hbox" not in r.stdout


# --- PDF -----------------------------------------------------------------------------------------

@pytest.fixture(scope="session")
def paper_html(paper_list):
    from armrank.reports.html import render_html

    return render_html(paper_list)


@pytest.fixture(scope="session")
def pdf(paper_html):
    from armrank.reports.pdf import html_to_pdf

    os.environ.pop("SOURCE_DATE_EPOCH", None)
    return html_to_pdf(paper_html)


def pdf_text(data: bytes) -> tuple[str, int, dict]:
    from pypdf import PdfReader

    r = PdfReader(io.BytesIO(data))
    return "\n".join(p.extract_text() for p in r.pages), len(r.pages), dict(r.metadata or {})


def test_pdf_text_has_sections_equations_and_entries(pdf, paper):
    from armrank.reports.context import fmt

    text, pages, meta = pdf_text(pdf)
    assert 6 <= pages <= 30
    for s in ("III. SCARA ROBOTIC ARM", "IV. TWO-LINK ROBOTIC ARM", "A. LINEARIZATION TECHNIQUE", "D. COMPARISON OF RESULTS",
              "REPRODUCTION AUDIT", "WARNINGS", "Figure 1.", "Generated by armrank"):
        assert s in text, s
    for eq in ("(31)", "(33)", "(37)", "(38)", "(39)", "(42)", "(49)", "(55)", "(56)"):
        assert eq in text, eq
    b = paper["scara"].techniques["modified_linear"].B0
    for x in (b[3, 0], b[3, 1], b[4, 1], paper["two-link"].techniques["linearization"].B0[2, 0]):
        assert fmt(x) in text
    assert "/CreationDate" not in meta and "/ModDate" not in meta
    assert meta.get("/Producer", "").startswith("WeasyPrint")


@pytest.mark.slow
def test_pdf_twice_same_text(pdf, paper_html, paper_list):
    """A second WeasyPrint rendering (seconds): same text, same bytes."""
    from armrank.reports.html import render_html
    from armrank.reports.pdf import html_to_pdf

    assert render_html(paper_list) == paper_html
    again = html_to_pdf(paper_html)
    assert pdf_text(again)[0] == pdf_text(pdf)[0]
    assert again == pdf  # byte-identical too (fixed metadata, fixed font timestamps)


def test_pdf_without_weasyprint_writes_html_and_exits_2(tmp_path, monkeypatch):
    from click.testing import CliRunner

    from armrank.cli.main import cli

    monkeypatch.setitem(sys.modules, "weasyprint", None)  # import weasyprint -> ImportError
    r = CliRunner().invoke(cli, ["report", "two-link", "-o", str(tmp_path / "r.pdf")])
    assert r.exit_code == 2, r.output
    err = r.stderr if hasattr(r, "stderr") else r.output
    assert "cannot write a PDF: WeasyPrint is not installed" in err and "wrote the HTML report" in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in r.output
    assert not (tmp_path / "r.pdf").exists()
    html = (tmp_path / "r.html").read_text()
    assert "III. two-link robotic arm" in html and "IV." not in html.split("<body>")[1].split("</h2>")[0]
    assert [p.name for p in tmp_path.iterdir()] == ["r.html"]  # no temporary file left behind


def test_report_formats_from_suffix(tmp_path):
    r = run_cli("report", "two-link", "-o", str(tmp_path / "p.md"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "p.md").read_text().count("robotic arm\n") == 1
    r = run_cli("report", "scara", "-o", str(tmp_path / "p.docx"))
    assert r.returncode == 2 and "allowed: .html, .pdf, .json, .tex, .md" in r.stderr


@pytest.mark.slow
def test_six_link_pdf_stays_on_the_page_and_readable(tmp_path):
    """`armrank report hao --n 6 -o x.pdf`: every matrix entry at 7 pt or more (A0 was set at 6 pt), A0 at the
    full 8 pt, every text inside the page, no page ending in an equation number, a last page that is not nearly
    empty."""
    import re

    from pypdf import PdfReader

    out = tmp_path / "hao6.pdf"
    r = run_cli("report", "hao", "--n", "6", "-o", str(out), env={"SOURCE_DATE_EPOCH": "1700000000"})
    assert r.returncode == 0, r.stderr
    text, pages, meta = pdf_text(out.read_bytes())
    assert "by its column blocks" in text and pages < 40
    assert meta["/CreationDate"].startswith("D:20231114")
    reader = PdfReader(str(out))
    sizes = [size for page in reader.pages for size in _matrix_entry_sizes(page)]
    assert len(sizes) > 500 and min(sizes) >= 7.0, sorted(sizes)[:5]
    a0_page = next(p for p in reader.pages if "33.722" in p.extract_text())
    assert set(_matrix_entry_sizes(a0_page)) == {8.0}  # A0, B0, D0 and the first blocks of C0, all at the full size
    for i, page in enumerate(reader.pages):
        assert not re.fullmatch(r"\(\d+\)", _lowest_text(page)), (i + 1, _lowest_text(page))
        width = float(page.mediabox.width)
        assert not [t for x, t in _text_starts(page) if x > width - 20], i + 1
    assert len(_body_lines(reader.pages[-1])) >= 10


def _matrix_entry_sizes(page) -> list[float]:
    """The type sizes (pt) of the bracketed matrices' entries on a page (the monospace text)."""
    sizes = []

    def visit(text, cm, tm, font_dict, font_size):
        if text.strip() and font_dict and "Mono" in str(font_dict.get("/BaseFont")):
            sizes.append(round(font_size * (tm[3] * cm[3] + tm[2] * cm[1]), 2))

    page.extract_text(visitor_text=visit)
    return sizes


def _body_lines(page) -> set[int]:
    """The distinct baselines (pt, rounded) of the text on a PDF page above the running footer."""
    ys = set()

    def visit(text, cm, tm, font_dict, font_size):
        y = tm[5] * cm[3] + cm[5]
        if text.strip() and y > 60:
            ys.add(round(y))

    page.extract_text(visitor_text=visit)
    return ys


def test_last_page_is_not_nearly_empty(pdf):
    """The paper report's last page held one table row and the footer (three lines): the last arm's closing
    sections now go with the footer, so the last page holds them whole."""
    import io

    from pypdf import PdfReader

    last = PdfReader(io.BytesIO(pdf)).pages[-1]
    text = last.extract_text()
    assert "Generated by armrank" in text and "NONLINEAR ACCESSIBILITY AND OBSERVABILITY" in text
    assert len(_body_lines(last)) >= 10, sorted(_body_lines(last))


def test_wide_matrices_are_set_readable():
    """A matrix is set at the largest of 8, 7.5, 7 pt at which it fits the page, and one too wide even at 7 pt is
    split into column blocks at 8 pt, every column in order, each block within the width."""
    from armrank.reports.context import MATRIX_FONT_PT, MATRIX_WIDTH_PT, MatrixView

    small = MatrixView("A0", "A_0", [["0", "1"], ["-33.722", "0"]])
    assert (small.font_pt, small.size_class, small.parts()) == (8.0, "fs80", [small])
    wide = MatrixView("A0", "A_0", [[f"-{k}.2345e+10" for k in range(16)] for _ in range(3)], "(5)")
    assert wide.width_pt(MATRIX_FONT_PT[-1]) > MATRIX_WIDTH_PT and wide.font_pt == 7.0
    parts = wide.parts()
    assert len(parts) >= 2 and [x for p in parts for x in p.rows[0]] == wide.rows[0]
    assert all(p.width_pt(MATRIX_FONT_PT[0]) <= MATRIX_WIDTH_PT and p.font_pt == 8.0 for p in parts)
    assert parts[0].equation == "(5)" and parts[1].equation == ""
    assert parts[0].tex == rf"A_0\ \text{{(columns 1–{len(parts[0].rows[0])})}}"
    mid = MatrixView("D0A0", "D_0 A_0", [[f"{k}.2345e+10" for k in range(6)] + ["0"] * 6])
    assert mid.font_pt < 8.0 and mid.parts() == [mid]  # fits smaller: one piece


def test_long_model_entries_break_after_whole_terms():
    """A 4-link chain's V entries are longer than a line: they wrap after whole terms, and the
    lines joined again are the entry itself (nothing dropped, nothing shrunk to fit)."""
    import sympy as sp

    from armrank.core.arms.targets import load_model
    from armrank.reports.mathsvg import LINE_CHARS, _visible, entry_equations, sym_latex

    m = load_model("planar-chain", n=4)
    lines = entry_equations(m, "V", m.V)
    assert any(line.startswith(r"\qquad") for line in lines)
    e = m.V[0, 0]
    first = next(k for k, line in enumerate(lines) if line.startswith("V_{11} = "))
    block = [lines[first]] + [line for line in lines[first + 1:first + 40]][: next(
        (k for k, line in enumerate(lines[first + 1:]) if not line.startswith(r"\qquad")), 0)]
    joined = " ".join([block[0].split(" = ", 1)[1]] + [b[len(r"\qquad"):] for b in block[1:]])
    assert len(block) > 1
    terms = [sym_latex(t, m) for t in e.as_ordered_terms()]
    for t in terms:
        assert t.lstrip("-").strip() in joined
    for line in block:
        pieces = line.count(" + ") + line.count(" - ")
        assert _visible(line) <= LINE_CHARS or pieces <= 1
    assert sp.Add(*e.as_ordered_terms()) == e


def _lowest_text(page) -> str:
    """The lowest piece of text on a PDF page above the running footer (the bottom 60 pt)."""
    items = []

    def visit(text, cm, tm, font_dict, font_size):
        if text.strip():
            items.append((tm[5] * cm[3] + cm[5], text.strip()))

    page.extract_text(visitor_text=visit)
    body = [(y, t) for y, t in items if y > 60]
    return min(body)[1] if body else ""


def test_no_page_ends_with_an_equation_number(pdf):
    """An equation number stays with its matrices: the lowest text of no page (above the running
    footer) is a lone ``(NN)``, by the positions of the text in the PDF."""
    import io
    import re

    from pypdf import PdfReader

    pages = PdfReader(io.BytesIO(pdf)).pages
    ends = [_lowest_text(p) for p in pages]
    assert len(pages) >= 4 and all(ends)
    for i, end in enumerate(ends):
        assert not re.fullmatch(r"\(\d+\)", end), (i + 1, end)


def _text_starts(page) -> list[tuple[float, str]]:
    """``(x, text)`` of every piece of text drawn on a PDF page."""
    items = []

    def visit(text, cm, tm, font_dict, font_size):
        if text.strip():
            items.append((tm[4] * cm[0] + cm[4], text.strip()))

    page.extract_text(visitor_text=visit)
    return items


def test_paper_tables_stay_inside_the_page(pdf):
    """Every piece of text of the paper report starts inside the page: the comparison table, with its
    distance columns, is set to the page width rather than running off its right edge."""
    import io

    from pypdf import PdfReader

    for i, page in enumerate(PdfReader(io.BytesIO(pdf)).pages):
        width = float(page.mediabox.width)
        outside = [(round(x), t) for x, t in _text_starts(page) if x > width - 20]
        assert not outside, (i + 1, outside[:5])


def _moves(curves, at_least: float) -> list[float]:
    import numpy as np

    return [float(np.ptp(c)) for c in np.asarray(curves).T if np.ptp(c) < at_least]


def test_figure_one_moves_the_scara(paper):
    """Figure 1 sets every arm moving: the SCARA's horizontal joints, which an offset at zero velocity left at rest
    (flat lines), move under the input step, and the linearization (no inertial coupling) turns joint 1 the
    other way from the exact model, which the figure now shows."""
    from armrank.core.nonlinear.simulation import OFFSET, simulate
    from armrank.reports.figures import response_svg

    for name in ("scara", "two-link"):
        sim = simulate(paper[name])
        ex = sim.excitation
        assert ex.du.size == paper[name].model.n and (ex.du > 0).all() and not ex.dv.any()
        assert not _moves(sim.nonlinear, 0.1 * OFFSET), name
        for tid, z in sim.linear.items():
            assert not _moves(z, 1e-3 * OFFSET), (name, tid)
    sim = simulate(paper["scara"])
    a, ex = paper["scara"], sim.excitation
    for tid, z in sim.linear.items():  # A0 = [[0, I], [0, 0]] at the SCARA's origin: dz = B0 du t^2 / 2, exactly
        B = a.techniques[tid].B0[a.model.n:]
        assert z[-1] - a.point.q == pytest.approx(0.5 * B @ ex.du * ex.horizon**2, rel=1e-9, abs=1e-15), tid
    assert sim.nonlinear[-1, 0] < -0.005 < 0.005 < sim.linear["linearization"][-1, 0]
    assert abs(sim.linear["reference"][-1] - sim.nonlinear[-1]).max() < 1e-3  # small motion: the exact linearization follows
    svg, caption, left_out = response_svg(paper["scara"], "t")
    assert caption.startswith("a step of 0.00341 (N m, or N on a prismatic joint) on every actuated input") and "<svg" in svg and left_out == ""


@pytest.mark.slow
@pytest.mark.parametrize("name", ["hao", "planar-chain", "scara-dh", "lee-3link", "pendubot", "acrobot"])
def test_figure_one_moves_every_preset(name):
    """Every preset's Figure 1: the exact model's every joint moves, and so does every technique's linear model."""
    from armrank.core.analysis.pipeline import Request, analyze_request
    from armrank.core.nonlinear.simulation import OFFSET, simulate

    sim = simulate(analyze_request(Request(name)))
    assert sim.nonlinear is not None
    assert not _moves(sim.nonlinear, 1e-3 * OFFSET), name
    for tid, z in sim.linear.items():
        assert not _moves(z, 1e-4 * OFFSET), (name, tid)
    assert 0 < sim.excitation.horizon <= 1.0


def test_figure_one_without_inputs_starts_with_a_velocity():
    """An arm with no actuated joint is set moving by an initial velocity, and the caption says so."""
    from armrank.core.analysis.pipeline import Request, analyze_request
    from armrank.core.nonlinear.simulation import OFFSET, simulate

    sim = simulate(analyze_request(Request("two-link", actuated="none")))
    ex = sim.excitation
    assert ex.du.size == 0 and ex.dv == pytest.approx([OFFSET / ex.horizon] * 2)
    assert ex.caption.startswith("an initial velocity of 0.05 (rad/s or m/s) on every joint")
    assert not _moves(sim.nonlinear, 0.1 * OFFSET)
    assert not any(_moves(z, 0.1 * OFFSET) for z in sim.linear.values())


@pytest.fixture(scope="module")
def pendubot():
    """The pendubot at the origin: its rank tests' warnings start with their kind (``observability: the nearest ...``)."""
    from armrank.core.analysis.pipeline import Request, analyze_request

    return analyze_request(Request("pendubot"))


def _kind_warnings(a) -> list[str]:
    """The core's rank-test warnings that begin with their own kind (the words a report must not repeat)."""
    return [w for r in a.techniques.values() if r.applicable for t in (r.controllability, r.observability)
            for w in t.warnings if w.startswith(t.kind + ": ")]


def test_reports_name_a_rank_test_once_and_only_the_arms_units(pendubot):
    """Issue 27: the PDF read "Linear technique, observability: observability: the nearest ..." and named
    "rad, rad/s, m, m/s" on an all-revolute arm; every format takes its words from reports/view.py."""
    from armrank.reports.html import render_html
    from armrank.reports.latex import render_latex
    from armrank.reports.markdown import render_markdown

    core = _kind_warnings(pendubot)
    nearest = next(w for w in core if w.startswith("observability: the nearest unobservable arm"))
    assert nearest.endswith("in the units of the state: rad, rad/s, m, m/s)")  # the core's sentence, kept in the JSON
    for text in (render_html([pendubot]), render_markdown([pendubot], stamp="x"), render_latex([pendubot], stamp="x")):
        for kind in ("controllability", "observability"):
            assert f"{kind}: {kind}:" not in text
        assert "Linear technique, observability: the nearest unobservable arm" in text
        assert "units of the state: rad, rad/s)" in text and "rad/s, m, m/s" not in text
    md = render_markdown([pendubot], stamp="x")
    assert "| Modified linear technique | uncontrollable, observable | no | s = 0: moves dq1, dq2 | none |" in md


def test_state_units_follow_the_joints():
    from armrank.reports.view import CORE_UNITS, arm_words, state_units

    assert state_units(["R", "R"]) == "rad, rad/s"
    assert state_units(["P"]) == "m, m/s"
    assert state_units(("R", "R", "P")) == "rad, rad/s, m, m/s"
    assert arm_words(f"a perturbation away ({CORE_UNITS})", ("P", "P")) == "a perturbation away (in the units of the state: m, m/s)"
    assert arm_words("no units here", ("R",)) == "no units here"


def test_the_placement_legend_names_the_arms_units():
    """Found trying issue 27: the Which-motors screen of the all-revolute pendubot said its distances were in
    "rad, rad/s, m, m/s" (the summary already named only rad, rad/s)."""
    from dataclasses import replace

    from armrank.core.analysis.placement import Placement, SetSearch
    from armrank.reports.placement import tau_legend

    empty = SetSearch("motors", (), [], [], True, "")
    p = Placement("pendubot", 2, ("origin",), empty, replace(empty, kind="sensors"), (1,), ("R", "R"))
    assert "units (rad, rad/s), <=" in tau_legend(p)
    assert "units (rad, rad/s, m, m/s), <=" in tau_legend(replace(p, joint_types=("R", "R", "P")))
    assert "units (m, m/s), <=" in tau_legend(replace(p, joint_types=("P",)))


@pytest.mark.slow  # a WeasyPrint rendering of the pendubot's report (seconds)
def test_pdf_names_a_rank_test_once(pendubot):
    """The PDF itself (the text a reader sees, through pypdf): no "observability: observability:"."""
    from armrank.reports.html import render_html
    from armrank.reports.pdf import html_to_pdf

    text = " ".join(pdf_text(html_to_pdf(render_html([pendubot])))[0].split())
    for kind in ("controllability", "observability"):
        assert f"{kind}: {kind}" not in text
    assert "Linear technique, observability: the nearest unobservable arm" in text
    assert "Modified linear technique, controllability: the float64 staircase" in text
    assert "units of the state: rad, rad/s)" in text
