"""The HTML reports in a real browser: Debian's headless Chromium driven by Playwright (``make browser`` installs
both; Playwright's own browser builds are never used).

Each report (``scara two-link``, ``hao --n 6``, a sweep) is opened at 1280 and 480 px: no console error, no
horizontal overflow of the page, every figure decoded and every typeset equation drawn, counted against what the
report's view says it holds.  Screenshots go to ``$ARMRANK_SCREENSHOTS`` (else the test's temporary folder), to
look at.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

CHROMIUM = "/usr/bin/chromium"
WIDTHS = (1280, 480)

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not os.access(CHROMIUM, os.X_OK), reason=f"no {CHROMIUM} (make browser installs Debian's chromium)"),
]
sync_api = pytest.importorskip("playwright.sync_api", reason="no Playwright (make browser installs armrank[browser])")


def expected_math(view: dict) -> int:
    """How many typeset formulas the report template draws from ``view`` (report.html.j2, technique.html.j2)."""
    from armrank.reports.mathsvg import step_pieces

    count = 0
    for arm in view["arms"]:
        count += len(arm.nomenclature) + len(arm.parameters) + 1  # Table 1, Table 2, eq. (1)
        count += sum(len(lines) for lines in arm.model_equations.values())
        for tv in arm.techniques:
            if not tv.s.applicable:
                continue
            count += sum(1 if mv.note == "zero" else len(mv.parts()) for mv in tv.matrices + tv.kalman)  # a label per part
            count += 1 + (len(tv.c_views) > 1) + (len(tv.o_views) > 1)  # the lead-ins: the LTI model, C0 and O0 by blocks
            count += sum(1 for s in tv.steps for is_math, _ in step_pieces(s.latex or "") if is_math)
    return count


def expected_tables(view: dict) -> int:
    """How many bracketed numeric matrices (``.bmat``) the report shows."""
    return sum(len(mv.parts()) for arm in view["arms"] for tv in arm.techniques for mv in tv.matrices + tv.kalman
               if mv.rows and mv.note != "zero")


def drawn(d) -> int:
    """The <img> drawings of an arm's section (templates arm_drawing, mode_drawings): the arm and one per equilibrium
    when the arm is drawn, one per lost mode."""
    if d is None:
        return 0
    return (1 + len(d.equilibria) if d.arm is not None else 0) + len(d.modes)


@pytest.fixture(scope="module")
def reports(paper, tmp_path_factory) -> dict[str, tuple[Path, dict]]:
    """``name -> (html file, expected counts)`` for the paper's arms, the six-link chain and a sweep."""
    from armrank.core.analysis.pipeline import analyze_request
    from armrank.core.analysis.request import Request
    from armrank.core.sweep.grid import SweepOptions
    from armrank.core.sweep.run import run_sweep
    from armrank.reports.context import report_view
    from armrank.reports.html import render_html
    from armrank.reports.sweep import render_sweep_html, sweep_view

    out = tmp_path_factory.mktemp("browser")
    found = {}
    for name, analyses in (("paper", [paper["scara"], paper["two-link"]]), ("hao6", [analyze_request(Request("hao", n=6))])):
        view = report_view(analyses)
        path = out / f"{name}.html"
        path.write_text(render_html(analyses, view=view), encoding="utf-8")
        found[name] = (path, {"img": sum(len(a.figures) + drawn(a.drawings) for a in view["arms"]), "math": expected_math(view),
                              "bmat": expected_tables(view)})
    sweep = run_sweep(Request("pendubot"), ["q1=-pi:pi:9", "m2=0.5,1"], SweepOptions(techniques=("reference", "linear")))
    path = out / "sweep.html"
    path.write_text(render_sweep_html(sweep), encoding="utf-8")
    found["sweep"] = (path, {"img": len(sweep_view(sweep)["s"]["figures"]), "math": 0, "bmat": 0})
    return found


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=["--no-sandbox"])
        yield b
        b.close()


MEASURE = """() => {
  const svgDrawn = [...document.querySelectorAll('span.math')].filter(s => {
    const g = s.querySelector(':scope > svg'); if (!g) return false;
    const r = g.getBoundingClientRect(); return r.width > 0 && r.height > 0; }).length;
  return {
    scrollWidth: document.documentElement.scrollWidth, innerWidth: window.innerWidth,
    img: document.querySelectorAll('img').length,
    imgDecoded: [...document.querySelectorAll('img')].filter(i => i.complete && i.naturalWidth > 0).length,
    math: document.querySelectorAll('span.math').length, mathDrawn: svgDrawn,
    bmat: document.querySelectorAll('.bmat table').length,
  };
}"""


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("name", ["paper", "hao6", "sweep"])
def test_html_report_in_chromium(browser, reports, name, width):
    path, want = reports[name]
    shots = Path(os.environ.get("ARMRANK_SCREENSHOTS") or path.parent)
    shots.mkdir(parents=True, exist_ok=True)
    page = browser.new_page(viewport={"width": width, "height": 900})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(path.as_uri(), wait_until="load")
    got = page.evaluate(MEASURE)
    page.screenshot(path=str(shots / f"{name}-{width}-top.png"))
    if got["bmat"]:  # the widest bracketed matrix, where a narrow screen is hardest
        page.locator(".matrices").nth(1).scroll_into_view_if_needed()
        page.screenshot(path=str(shots / f"{name}-{width}-matrices.png"))
    page.close()
    assert not errors, errors
    assert got["scrollWidth"] <= got["innerWidth"], got  # the page itself never scrolls sideways
    assert got["img"] == got["imgDecoded"] == want["img"], got
    assert got["math"] == got["mathDrawn"] == want["math"], got
    assert got["bmat"] == want["bmat"], got
