"""Jupyter's display: an analysis, a sweep and a placement as a compact HTML fragment of the report's view model
(reports/notebook.py), registered with IPython by ``import armrank``; docs/notebook.ipynb executed (slow)."""

from __future__ import annotations

import re
import sys
import types
from pathlib import Path

import pytest
from conftest import REPO

import armrank
from armrank.reports.notebook import analysis_html, placement_html, sweep_html


def test_analysis_fragment_shows_the_techniques_side_by_side():
    a = armrank.analyze("pendubot")
    h = analysis_html(a)
    assert h.startswith("<div class=\"armrank-nb\">") and h.rstrip().endswith("</div>")
    assert "<html" not in h and "<body" not in h  # a fragment for a cell, not a document
    titles = re.findall(r"<th>([^<]+)<br>", h)
    assert titles == [a.techniques[t].title for t in ("linearization", "linear", "modified_linear", "reference")]
    verdicts = re.search(r"<tr><th>verdict</th>(.*?)</tr>", h, re.S).group(1)
    assert re.findall(r"<td>([^<]+)</td>", verdicts) == ["controllable, observable", "controllable, observable",
                                                         "uncontrollable, observable", "controllable, observable"]
    assert "2/4 <span class=\"no\">uncontrollable</span>" in h  # the modified linear technique's rank C0
    assert "Modified linear technique disagrees with the reference" in h  # the warnings
    assert "<img" in h and "data:image/svg+xml;base64," in h  # the drawing of the arm


def test_analysis_fragment_is_escaped():
    a = armrank.analyze("two-link")
    a.warnings.append("<script>alert('x')</script> & m2 < 0")
    h = analysis_html(a)
    assert "<script>" not in h
    assert "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; m2 &lt; 0" in h


def test_sweep_and_placement_fragments():
    g = armrank.sweep("two-link", "q2=-pi/2:pi/2:3")
    h = sweep_html(g)
    assert "Sweep of two-link over q2" in h and "3/3 points" in h and "data:image/png" not in h
    assert "<tr><td>Exact linearization (reference)</td><td>3</td><td>3</td>" in h  # 3 points evaluated, 3 controllable
    p = armrank.placement("pendubot")
    h = placement_html(p)
    assert "minimal motor sets (exact reference controllable): {joint 1} tau 0.377; {joint 2} tau 0.0555" in h
    assert "motor sets: controllability" in h and "sensor sets: observability" in h


class _Formatter:
    def __init__(self):
        self.by_name = {}

    def for_type_by_name(self, module, name, fn):
        self.by_name[(module, name)] = fn


def test_import_armrank_registers_the_display_with_a_running_ipython(monkeypatch):
    html = _Formatter()
    shell = types.SimpleNamespace(display_formatter=types.SimpleNamespace(formatters={"text/html": html}))
    monkeypatch.setitem(sys.modules, "IPython", types.SimpleNamespace(get_ipython=lambda: shell))
    armrank._display_in_notebooks()
    a = armrank.analyze("pendubot")
    for obj in (a, armrank.placement("pendubot")):
        cls = type(obj)
        assert (cls.__module__, cls.__name__) in html.by_name
    assert html.by_name[(type(a).__module__, "Analysis")](a) == analysis_html(a)
    assert ("armrank.core.sweep.grid", "SweepResult") in html.by_name


def test_without_a_running_ipython_nothing_is_registered(monkeypatch):
    monkeypatch.setitem(sys.modules, "IPython", types.SimpleNamespace(get_ipython=lambda: None))
    armrank._display_in_notebooks()  # no shell: nothing to do, no error
    monkeypatch.delitem(sys.modules, "IPython")
    armrank._display_in_notebooks()


def test_ipython_formatter_shows_an_analysis(monkeypatch):
    """IPython's own HTML formatter, as a notebook calls it (``for_type_by_name`` matched on the class's name)."""
    formatters = pytest.importorskip("IPython.core.formatters")
    html = formatters.HTMLFormatter()
    shell = types.SimpleNamespace(display_formatter=types.SimpleNamespace(formatters={"text/html": html}))
    monkeypatch.setitem(sys.modules, "IPython", types.SimpleNamespace(get_ipython=lambda: shell))
    armrank._display_in_notebooks()
    a = armrank.analyze("acrobot")
    assert html(a) == analysis_html(a)
    assert html(armrank.placement("acrobot")) == placement_html(armrank.placement("acrobot"))


@pytest.mark.slow
def test_the_worked_notebook_runs_and_shows_the_verdicts():
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    path = Path(REPO) / "docs" / "notebook.ipynb"
    nb = nbformat.read(path, as_version=4)
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}).execute()
    outputs = {c.metadata.get("tags", ["untagged"])[0]: c.outputs for c in nb.cells if c.cell_type == "code"}
    shown = "".join(o.get("data", {}).get("text/html", "") for o in outputs["analysis"])
    assert "armrank-nb" in shown and "uncontrollable, observable" in shown and "controllable, observable" in shown
    text = "".join(o.get("text", "") + o.get("data", {}).get("text/plain", "") for o in outputs["statespace"])
    assert "['q1', 'q2', 'dq1', 'dq2']" in text and "['u1']" in text
    lqr = "".join(o.get("data", {}).get("text/plain", "") for o in outputs["lqr"])
    assert lqr.strip() == "True"  # every closed-loop pole in the left half plane
    sweep = "".join(o.get("data", {}).get("text/html", "") for o in outputs["sweep"])
    assert "Sweep of two-link over q2" in sweep
    place = "".join(o.get("data", {}).get("text/html", "") for o in outputs["placement"])
    assert "minimal motor sets" in place
