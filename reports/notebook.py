"""Jupyter's rich display of an analysis, a sweep and a placement: a compact HTML fragment (the techniques side
by side, the verdicts, the warnings; a drawing of the arm) from the same view model as the HTML report
(reports/view.py, reports/sweep.py's ``sweep_view``, reports/placement.py's ``placement_view``) through
``templates/notebook.html.j2``, autoescaped like the report.

The core must not import ``armrank.reports`` (the "core is headless" contract, which import-linter checks on
imports inside functions too), so the core's dataclasses carry no ``_repr_html_``: :func:`register` adds these
functions to IPython's ``text/html`` formatter by the classes' names (``for_type_by_name``, which imports none
of them), and ``import armrank`` calls it when IPython is running (armrank/__init__.py).
"""

from __future__ import annotations

from typing import Any

from armrank.reports import view
from armrank.reports.html import html_env

#: the classes displayed, by module and name (IPython matches them without importing them)
DISPLAYED = (("armrank.core.analysis.analyze", "Analysis"), ("armrank.core.sweep.grid", "SweepResult"),
             ("armrank.core.analysis.placement", "Placement"))


def _render(**v: Any) -> str:
    return html_env().get_template("notebook.html.j2").render(**v)


def analysis_html(a) -> str:
    """The fragment of one :class:`~armrank.core.analysis.analyze.Analysis`."""
    from armrank.reports.armfigures import arm_drawings

    drawing = arm_drawings(a).arm  # the report's Figure 1 of this arm (None: a model without kinematics)
    return _render(kind="analysis", f=view.facts(a), techniques=view.summaries(a), warnings=view.warnings(a), drawing=drawing)


def sweep_html(result) -> str:
    """The fragment of a :class:`~armrank.core.sweep.grid.SweepResult`: the axes and each technique's verdict counts
    and smallest margins (the report's figures are left to ``armrank.report``)."""
    from armrank.reports.sweep import sweep_view

    return _render(kind="sweep", **sweep_view(result, figures=False))


def placement_html(p) -> str:
    """The fragment of a :class:`~armrank.core.analysis.placement.Placement`: the answer, then each search's table."""
    from armrank.reports.placement import placement_view

    return _render(kind="placement", p=placement_view(p))


def register(ip: Any) -> None:
    """Display analyses, sweeps and placements as HTML in the IPython shell ``ip`` (``get_ipython()``)."""
    html = ip.display_formatter.formatters["text/html"]
    for (module, name), fn in zip(DISPLAYED, (analysis_html, sweep_html, placement_html), strict=True):
        html.for_type_by_name(module, name, fn)
