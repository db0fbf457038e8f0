"""Markdown report (``.md``): GitHub-flavoured tables, and math as ``$...$`` / ``$$...$$`` with
``bmatrix`` (rendered by GitHub), for a pull-request comment or a wiki page."""

from __future__ import annotations

from armrank.reports import escape
from armrank.reports.context import report_view
from armrank.reports.html import template_env


def md_cell(s) -> str:
    """A user string in a Markdown table cell or line (:func:`armrank.reports.escape.markdown`)."""
    return escape.markdown(s)


def render_markdown(analyses: list, *, view: dict | None = None, stamp: str | None = None, placements: list | None = None) -> str:
    v = view or report_view(analyses, figures=False, stamp=stamp, placements=placements)
    env = template_env()
    env.filters["cell"] = md_cell
    return env.get_template("report.md.j2").render(**v)
