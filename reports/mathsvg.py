"""Typeset LaTeX as SVG, offline, with ziamath (same drawing in the HTML and in the PDF).

WeasyPrint does not render MathML and matplotlib's mathtext has no matrices, so equations are
given to ziamath as LaTeX and embedded as inline SVG.  ziamath is set to SVG 1.1 output without
``<symbol>`` reuse, so no element ids exist that could collide between equations on one page;
the LaTeX source stays in the ``data-latex`` attribute beside the drawing so that an HTML diff
shows what changed.
"""

from __future__ import annotations

import re
from html import escape

import sympy as sp

from armrank.core import cache

LINE_CHARS = 68  # visible characters of one display line on an A4 page at the report's size


SIZE, SIZE_INLINE, PRECISION = 15, 14, 2


def cache_dir() -> str | None:
    """Where typeset equations are kept between runs: the ``math`` area of the disk cache
    (:func:`armrank.core.cache.cache_root`; None when there is none)."""
    import os

    root = cache.cache_root()
    return os.path.join(root, "math") if root else None


@cache.memo(maxsize=4096)
def latex_svg(latex: str, inline: bool = False) -> str:
    """The SVG drawing of one LaTeX formula (deterministic: same LaTeX, same bytes).

    Typesetting is the largest part of rendering a report, and the output depends only on the LaTeX, the options and the
    ziamath version, so drawings are also kept on disk (:data:`DISK`, files handled by :mod:`armrank.core.cache`), keyed by
    a hash of all of these; an unreadable or unwritable cache is ignored."""
    import hashlib

    import ziamath as zm

    key = hashlib.sha256(f"{zm.__version__}|svg1.1|{inline}|{SIZE}|{SIZE_INLINE}|{PRECISION}|{latex}".encode()).hexdigest()
    raw = DISK.get(key)
    if raw is not None:
        cached = entry_svg(raw)
        if cached is not None:
            return cached
    zm.config.svg2 = False  # paths inline, no <symbol id=...> to collide across equations
    zm.config.precision = PRECISION
    svg = zm.Latex(latex, inline=inline, size=SIZE_INLINE if inline else SIZE).svg()
    DISK.put(key, entry_text(svg).encode("utf-8"))  # a bad entry is replaced; a read-only or full disk is ignored
    return svg


# --- the disk cache's entries: checksummed, and validated as the SVG ziamath draws before use -------------
# A cache directory may be shared (or tampered with): an entry is pasted into the HTML only when its checksum
# matches and it is an SVG of the few elements and attributes ziamath writes, with plain numbers and colours as
# values (no script, no links, no entities, no text).  Anything else is typeset again and replaced.
ENTRY_MAX_BYTES = 8 << 20
DISK = cache.DiskCache("math", max_bytes=ENTRY_MAX_BYTES, suffix=".svg")
SVG_NS = "{http://www.w3.org/2000/svg}"
SVG_ELEMENTS = frozenset({"svg", "g", "path", "rect", "line", "polyline", "polygon", "circle", "ellipse"})
SVG_ATTRIBUTES = frozenset({"x", "y", "width", "height", "d", "viewBox", "fill", "stroke", "stroke-width", "transform",
                            "x1", "y1", "x2", "y2", "points", "cx", "cy", "r", "rx", "ry"})
_VALUE = re.compile(r"[A-Za-z0-9 .,#+\-()]*")


def entry_text(svg: str) -> str:
    """A cache entry: the SVG's SHA-256 on the first line, then the SVG."""
    import hashlib

    return hashlib.sha256(svg.encode("utf-8")).hexdigest() + "\n" + svg


def entry_svg(raw: bytes) -> str | None:
    """The SVG of a cache entry's bytes when it is intact (:func:`entry_text`) and safe (:func:`safe_svg`); None otherwise."""
    import hashlib

    try:
        head, sep, svg = raw.decode("utf-8").partition("\n")
    except UnicodeDecodeError:
        return None
    good = sep == "\n" and head == hashlib.sha256(svg.encode("utf-8")).hexdigest() and safe_svg(svg)
    return svg if good else None


def safe_svg(text: str) -> bool:
    """True when ``text`` is one ``<svg>`` element made only of :data:`SVG_ELEMENTS` with :data:`SVG_ATTRIBUTES`
    whose values are numbers, path data or colour names, and no text: what ziamath draws, nothing that runs."""
    import xml.etree.ElementTree as ET

    if not text.startswith("<svg") or "<!" in text or "<?" in text or "&" in text:
        return False  # no DOCTYPE, entities, CDATA, comments or processing instructions
    try:
        root = ET.fromstring(text)
    except ET.ParseError:
        return False
    if root.tag != SVG_NS + "svg":
        return False
    for el in root.iter():
        if not el.tag.startswith(SVG_NS) or el.tag[len(SVG_NS):] not in SVG_ELEMENTS:
            return False
        if (el.text or "").strip() or (el.tail or "").strip():
            return False
        for k, v in el.attrib.items():
            if k not in SVG_ATTRIBUTES or not _VALUE.fullmatch(v) or "url" in v.lower():
                return False
    return True


def math_html(latex: str, inline: bool = False) -> str:
    """``<span class="math" data-latex=...>SVG</span>``; the LaTeX source stays readable in the HTML."""
    cls = "math inline" if inline else "math display"
    return f'<span class="{cls}" data-latex="{escape(latex, quote=True)}">{latex_svg(latex, inline)}</span>'


def step_pieces(latex: str) -> list[tuple[bool, str]]:
    """A technique step written as words with ``$...$`` mathematics: ``(is_math, text)`` pieces, in order."""
    return [(k % 2 == 1, piece) for k, piece in enumerate(latex.split("$")) if piece]


def step_html(latex: str) -> str:
    """A technique step as HTML: the words escaped, the mathematics typeset inline (see :func:`step_pieces`) and set
    on the baseline of the words (a tall formula, a matrix, would otherwise sit on its bottom edge)."""
    return "".join(on_baseline(math_html(piece, inline=True)) if is_math else escape(piece) for is_math, piece in step_pieces(latex))


_VIEWBOX = re.compile(r'<svg ([^>]*?)viewBox="[-\d.]+ ([-\d.]+) [\d.]+ ([\d.]+)"')


def on_baseline(html: str) -> str:
    """Lower an inline formula's SVG by its depth below the baseline (ziamath puts the baseline at y = 0)."""
    m = _VIEWBOX.search(html)
    if m is None:
        return html
    depth = float(m.group(3)) + float(m.group(2))
    return html[:m.start()] + f'<svg style="vertical-align: {-depth:.2f}px" ' + html[m.start() + 5:]


def symbol_names(model) -> dict:
    """Print the state symbols as the paper does: ``z_{11}`` for ``z1_1`` (``z_{1,12}`` beyond 9 joints)."""
    names = {}
    for k, (q, dq) in enumerate(zip(model.q, model.dq, strict=True), start=1):
        sep = "" if model.n < 10 else ","
        names[q] = f"z_{{1{sep}{k}}}"
        names[dq] = f"z_{{2{sep}{k}}}"
    return names


def sym_latex(expr, model) -> str:
    """sympy LaTeX of an expression or matrix of ``model`` (matrices as ``bmatrix``)."""
    return sp.latex(expr, mat_str="bmatrix", mat_delim="", symbol_names=symbol_names(model))


def entry_equations(model, name: str, M: sp.Matrix, symmetric: bool = False) -> list[str]:
    """The nonzero entries of ``M`` as the paper lists them (eq. 35): ``W_{12} = W_{21} = ...``."""
    out = []
    rows, cols = M.shape
    sep = "" if max(rows, cols) < 10 else ","
    for i in range(rows):
        for j in range(cols):
            e = M[i, j]
            if e == 0:
                continue
            if cols == 1:
                lhs = f"{name}_{{{i + 1}}}"
            elif symmetric and j < i and sp.expand(e - M[j, i]) == 0:
                continue
            elif symmetric and j > i and sp.expand(e - M[j, i]) == 0:
                lhs = f"{name}_{{{i + 1}{sep}{j + 1}}} = {name}_{{{j + 1}{sep}{i + 1}}}"
            else:
                lhs = f"{name}_{{{i + 1}{sep}{j + 1}}}"
            out += _wrapped(lhs, e, model)
    return out


def _visible(latex: str) -> int:
    """A rough count of the characters a formula shows (commands and braces draw nothing)."""
    t = re.sub(r"\\(left|right)\b", "", latex)
    t = re.sub(r"\\(cos|sin)\b", "sin", t)
    t = re.sub(r"\\[A-Za-z]+", "x", t)
    t = re.sub(r"_\{[^{}]*\}", "x", t)  # a subscript draws small
    return len(re.sub(r"[{}\s]", "", t))


def _wrapped(lhs: str, e, model) -> list[str]:
    """``lhs = e`` as one line, or, when too long for the page, broken after whole terms of the sum
    (continuation lines start with the operator, indented), so no formula has to shrink to fit."""
    whole = f"{lhs} = {sym_latex(e, model)}"
    if _visible(whole) <= LINE_CHARS or not isinstance(e, sp.Add):
        return [whole]
    lines, cur = [], f"{lhs} = "
    for k, t in enumerate(e.as_ordered_terms()):
        tl = sym_latex(t, model)
        piece = tl if k == 0 else (f" - {tl[1:].lstrip()}" if tl.startswith("-") else f" + {tl}")
        if k > 0 and _visible(cur + piece) > LINE_CHARS:
            lines.append(cur)
            cur = r"\qquad" + piece
        else:
            cur += piece
    lines.append(cur)
    return lines
