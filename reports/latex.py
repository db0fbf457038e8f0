"""LaTeX report (``.tex``) that compiles standalone with a plain TeX installation (article,
amsmath, amssymb, graphicx, longtable): tables and ``bmatrix``, ready to paste into a paper.
Wide matrices are scaled to the line width (``\\fitwidth``), never run off the page."""

from __future__ import annotations

from armrank.reports import escape
from armrank.reports.context import report_view
from armrank.reports.html import template_env


def tex_escape(s) -> str:
    """A user string as LaTeX text (:func:`armrank.reports.escape.latex`)."""
    return escape.latex(s)


def tex_step(latex: str) -> str:
    """A technique step (words with ``$...$`` mathematics) for LaTeX: the words escaped, the mathematics kept."""
    from armrank.reports.mathsvg import step_pieces

    return "".join(f"${piece}$" if is_math else tex_escape(piece) for is_math, piece in step_pieces(latex))


def latex_env():
    env = template_env(block_start_string="<%", block_end_string="%>", variable_start_string="<<",
               variable_end_string=">>", comment_start_string="<#", comment_end_string="#>")
    env.filters["tex"] = tex_escape
    env.filters["step"] = tex_step
    return env


def render_latex(analyses: list, *, view: dict | None = None, stamp: str | None = None, placements: list | None = None) -> str:
    v = view or report_view(analyses, figures=False, stamp=stamp, placements=placements)
    return latex_env().get_template("report.tex.j2").render(**v)
