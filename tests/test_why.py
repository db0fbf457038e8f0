"""The terms a technique dropped, from the matrices, against hand-built blocks and the paper's arms."""

from __future__ import annotations

import numpy as np

from armrank.core.analysis.why import dropped_terms


def _sys(A21, A22, B2):
    n = A21.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [A21, A22]])
    return A, np.vstack([np.zeros((n, B2.shape[1])), B2])


def test_blocks_named():
    Wi = np.array([[2.0, -1.0], [-1.0, 3.0]])  # an inverse inertia with coupling
    K = np.array([[-5.0, 1.0], [1.0, -4.0]])
    Ar, Br = _sys(Wi @ K, np.zeros((2, 2)), Wi[:, :1])
    A, B = _sys(np.zeros((2, 2)), np.zeros((2, 2)), Wi[:, :1])
    assert dropped_terms(A, B, Ar, Br) == ["gravity stiffness lost (A21 = 0, ref up to 13)"]
    A, B = _sys(Wi @ K, np.zeros((2, 2)), np.diag(np.diag(Wi))[:, :1])
    assert dropped_terms(A, B, Ar, Br) == ["coupling in B2 lost (1 entry 0, ref up to 1)"]
    assert dropped_terms(Ar, Br, Ar, Br) == []
    A, B = _sys(Wi @ K + 0.5, np.zeros((2, 2)), Wi[:, :1])
    assert dropped_terms(A, B, Ar, Br) == ["A21 differs (up to 0.5)"]


def test_pendubot_modified_linear_dropped_the_stiffness():
    from armrank.core.analysis.pipeline import Request, analyze_request

    a = analyze_request(Request("pendubot"))
    comps = {c.technique: c for c in a.comparisons}
    assert comps["modified_linear"].dropped[0].startswith("gravity stiffness lost (A21 = 0")
    assert comps["linear"].dropped == []  # the linear technique is exact here (max |A0 - ref| = 0)
    assert "coupling in B2 lost" in "; ".join(comps["linearization"].dropped)


def test_why_rows_in_every_report_of_the_pendubot_upright():
    """At q = (pi/2, -pi/2) the reference loses a mode the paper's linearization technique keeps: the reports
    say which mode and which states it moves, and which blocks the technique changed (all computed)."""
    from armrank.core.analysis.pipeline import Request, analyze_request
    from armrank.reports.context import why_rows
    from armrank.reports.latex import render_latex
    from armrank.reports.markdown import render_markdown

    a = analyze_request(Request("pendubot", at="q=pi/2,-pi/2"))
    rows = {r["id"]: r for r in why_rows(a)}
    ref = a.techniques["reference"].controllability
    lam = ref.details.modes_moved[0].eigenvalue
    assert lam[0] == 0 and abs(lam[1] - 7.0036) < 1e-3  # an undamped oscillation no input reaches
    assert rows["reference"]["modes_c"] == "s = ±7.004j: moves q1, q2, dq1, dq2"
    assert rows["linear"]["modes_c"] == rows["reference"]["modes_c"] and rows["linear"]["dropped"] == "same A0, B0"
    lin = rows["linearization"]
    assert lin["agrees"] is False and lin["modes_c"] == "none" and "coupling in B2 lost" in lin["dropped"]
    assert rows["modified_linear"]["modes_c"] == "s = 0: moves dq1, dq2"
    md = render_markdown([a], stamp="x")
    assert "#### Why the techniques disagree" in md
    assert "| Linearization | controllable, observable | no | none | none | A21 differs (up to 9.81); coupling in B2 lost" in md
    tex = render_latex([a], stamp="x")
    assert r"s = $\pm$7.004j: moves q1, q2, dq1, dq2" in tex


def test_why_text_for_the_terminal_ui():
    from armrank.core.analysis.pipeline import Request, analyze_request
    from armrank.reports.terminal import why_text

    t = why_text(analyze_request(Request("pendubot", at="q=pi/2,-pi/2"))).plain
    assert "• linearization: controllable, observable (disagrees with the reference)" in t
    assert "  uncontrollable mode s = ±7.004j: moves q1, q2, dq1, dq2" in t
    assert all(len(line) <= 200 for line in t.splitlines())


def test_modes_read_as_eigenvalue_and_the_states_it_moves():
    """Issue 27: ``0: dq1 and dq2`` read badly; a mode is ``s = <eigenvalue>: moves <states>``, several by ``;``."""
    from armrank.core.linear.details import MovedMode
    from armrank.reports.view import modes_words

    assert modes_words(None, 2) == modes_words([], 2) == "none"
    assert modes_words([MovedMode([0.0, 0.0], [2, 3])], 2) == "s = 0: moves dq1, dq2"
    assert modes_words([MovedMode([-1.5, 0.0], [1]), MovedMode([0.0, 7.0036], [0, 1, 2, 3])], 2) == \
        "s = -1.5: moves q2; s = ±7.004j: moves q1, q2, dq1, dq2"


def test_why_text_says_which_technique_does_not_apply_and_why():
    """Issue 27: the SCARA's linear technique (a prismatic joint) was left out of "why the techniques disagree"
    without a word; it is listed with its own reason."""
    from armrank.core.analysis.pipeline import Request, analyze_request
    from armrank.reports.terminal import why_text

    a = analyze_request(Request("scara"))
    reason = a.techniques["linear"].reason
    assert not a.techniques["linear"].applicable and "prismatic" in reason
    lines = why_text(a).plain.splitlines()
    assert f"• linear: not applicable: {reason}" in lines
    assert [x.split(":")[0] for x in lines if x.startswith("• ")] == ["• linearization", "• linear", "• modified linear",
                                                                       "• reference (exact)"]
