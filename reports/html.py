"""HTML report through Jinja2 templates in ``armrank.templates``."""

from __future__ import annotations

from importlib import resources

import jinja2
import numpy as np

from .canonical import analysis_dict


def _env() -> jinja2.Environment:
    src = resources.files("armrank.templates")
    env = jinja2.Environment(
        loader=jinja2.FunctionLoader(lambda name: src.joinpath(name).read_text(encoding="utf-8")),
        autoescape=jinja2.select_autoescape(["html", "j2"]),
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )
    env.filters["num"] = fmt_num
    return env


def fmt_num(x, digits: int = 5) -> str:
    if isinstance(x, str):
        return x
    if x is None:
        return "—"
    x = float(x)
    if x == 0:
        return "0"
    return f"{x:.{digits}g}"


def render_html(analyses: list, title: str = "armrank report") -> str:
    docs = [analysis_dict(a) for a in analyses]
    return _env().get_template("report.html.j2").render(title=title, docs=docs, np=np)
