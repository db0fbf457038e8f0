"""Write a report in the format given by the output file's suffix."""

from __future__ import annotations

from pathlib import Path

from .files import write_atomic

FORMATS = (".json", ".html")


def render_report(analyses: list, output: str) -> Path:
    suffix = Path(output).suffix.lower()
    if suffix == ".json":
        from .canonical import report_json

        return write_atomic(output, report_json(analyses))
    if suffix == ".html":
        from .html import render_html

        return write_atomic(output, render_html(analyses, title=_title(analyses)))
    raise ValueError(suffix)


def _title(analyses: list) -> str:
    names = ", ".join(a.model.name for a in analyses)
    return f"armrank: controllability and observability of {names}"
