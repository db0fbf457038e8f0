"""HTML report through Jinja2 templates in ``armrank.templates`` (self-contained: CSS, math and
figures inline, so the file can be mailed, archived, or turned into the PDF)."""

from __future__ import annotations

import base64
from importlib import resources

import jinja2
from markupsafe import Markup

from armrank.reports.context import fmt, report_view


def template_text(name: str) -> str:
    return resources.files("armrank.templates").joinpath(name).read_text(encoding="utf-8")


def technique_title(tid: str) -> str:
    """The registry's title of a technique id, for a person to read (an unknown id as it is)."""
    from armrank.core.linear.info import BY_ID

    return BY_ID[tid].title if tid in BY_ID else str(tid)


def template_env(**kw) -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FunctionLoader(template_text),
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        undefined=jinja2.StrictUndefined,
        **kw,
    )
    env.filters["fmt"] = fmt
    env.filters["technique"] = technique_title
    env.filters["data_uri"] = lambda svg: "data:image/svg+xml;base64," + base64.b64encode(svg.encode("utf-8")).decode("ascii")
    return env


def html_env() -> jinja2.Environment:
    from armrank.reports.mathsvg import math_html, step_html

    env = template_env(autoescape=True)
    env.filters["math"] = lambda latex, inline=False: Markup(math_html(str(latex), inline))
    env.filters["step"] = lambda latex: Markup(step_html(str(latex)))
    return env


def render_html(analyses: list, title: str | None = None, *, view: dict | None = None, created: str | None = None,
                stamp: str | None = None, placements: list | None = None) -> str:
    """The report as one HTML document; ``created`` (ISO date) only when a timestamp is wanted."""
    v = view or report_view(analyses, stamp=stamp, placements=placements)
    return html_env().get_template("report.html.j2").render(
        **{**v, "title": title or v["title"]}, css=template_text("report.css"), created=created)
