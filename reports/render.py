"""Write a report in the format given by the output file's suffix (every file written atomically)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from armrank.reports.files import Cancellation, write_atomic
from armrank.reports.matlab import MatReporter
from armrank.reports.pdf import PdfUnavailable, created_date, html_to_pdf


class Reporter(Protocol):
    """One report format (one module each: html, pdf, canonical JSON, latex, markdown, matlab): its suffix, its name, and
    the one function that owns the output file (written atomically, or not at all)."""

    @property
    def suffix(self) -> str: ...

    @property
    def name(self) -> str: ...

    def write(self, analyses: list, output: str, *, placements: list | None, progress: Callable[[str], None],
              cancel: Cancellation, timestamp: bool) -> Path: ...


@dataclass(frozen=True)
class TextReporter:
    """A format whose report is one text: ``render(analyses, placements) -> str``."""

    suffix: str
    name: str
    render: Callable[[list, list | None], str]

    def write(self, analyses: list, output: str, *, placements: list | None, progress: Callable[[str], None],
              cancel: Cancellation, timestamp: bool) -> Path:
        progress(f"rendering {self.name}")
        return write_atomic(output, self.render(analyses, placements), cancel)


@dataclass(frozen=True)
class PdfReporter:
    """The HTML report typeset by WeasyPrint (the HTML beside it when WeasyPrint cannot run: :func:`write_pdf`)."""

    suffix: str = ".pdf"
    name: str = "PDF"

    def write(self, analyses: list, output: str, *, placements: list | None, progress: Callable[[str], None],
              cancel: Cancellation, timestamp: bool) -> Path:
        from armrank.reports.html import render_html

        progress(f"rendering {self.name}")
        html = render_html(analyses, created=created_date(timestamp), placements=placements)
        return write_pdf(output, html, progress, cancel)


def _html(analyses: list, placements: list | None) -> str:
    from armrank.reports.html import render_html

    return render_html(analyses, placements=placements)


def _json(analyses: list, placements: list | None) -> str:
    from armrank.reports.canonical import report_json

    return report_json(analyses, placements)


def _latex(analyses: list, placements: list | None) -> str:
    from armrank.reports.latex import render_latex

    return render_latex(analyses, placements=placements)


def _markdown(analyses: list, placements: list | None) -> str:
    from armrank.reports.markdown import render_markdown

    return render_markdown(analyses, placements=placements)


REPORTERS: tuple[Reporter, ...] = (
    TextReporter(".html", "HTML", _html),
    PdfReporter(),
    TextReporter(".json", "JSON", _json),
    TextReporter(".tex", "LaTeX", _latex),
    TextReporter(".md", "Markdown", _markdown),
    MatReporter(),
)
"""Every report format, registered once: the command line, the terminal UI and the Python API list them from here."""
BY_SUFFIX: dict[str, Reporter] = {r.suffix: r for r in REPORTERS}
FORMATS = tuple(BY_SUFFIX)


def _silent(text: str) -> None:
    """The stage callback when nobody listens."""


def render_report(analyses: list, output: str, timestamp: bool = False, progress: Callable[[str], None] | None = None,
                  placements: list | None = None, cancel: Cancellation | None = None) -> Path:
    """Render ``analyses`` to ``output`` with the :data:`REPORTERS` entry of its suffix; a PDF that cannot be made
    raises :class:`armrank.reports.pdf.PdfUnavailable` after the HTML beside it has been written.
    ``progress(text)`` hears of each stage (rendering, typesetting the PDF, writing); ``placements``
    (one per analysis, ``armrank report --placement``) add the section "which motors and sensors suffice";
    a ``cancel`` stops the report between stages and before its file is renamed into place (``Cancelled``:
    nothing written)."""
    reporter = BY_SUFFIX.get(Path(output).suffix.lower())
    if reporter is None:
        raise ValueError(Path(output).suffix)
    return reporter.write(analyses, output, placements=placements, progress=progress or _silent,
                          cancel=cancel or Cancellation(), timestamp=timestamp)


def write_pdf(output: str, html: str, progress: Callable[[str], None], cancel: Cancellation, field: str = "output") -> Path:
    """Typeset ``html`` (an armrank report) to the PDF ``output``; without WeasyPrint, the HTML beside it
    and :class:`~armrank.reports.pdf.PdfUnavailable`.  A failed write names ``field`` (the option)."""
    cancel.check()
    progress("typesetting the PDF (WeasyPrint)")
    try:
        pdf = html_to_pdf(html, cancel)
    except PdfUnavailable as e:
        fallback = Path(output).with_suffix(".html")
        try:  # never over a file of the user's
            write_atomic(fallback, html, cancel, field=field, replace=False)
        except FileExistsError:
            raise PdfUnavailable(f"{e}; the HTML report was not written either: {fallback} exists and is kept") from None
        raise PdfUnavailable(f"{e}; wrote the HTML report {fallback} instead") from None
    return write_atomic(output, pdf, cancel, field=field)
