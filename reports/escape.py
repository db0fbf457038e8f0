"""User strings are data wherever they land: one function per sink, used by every writer.

An arm's name, a joint label, an unknown TOML key, a URDF link, a JSON string given to ``diff``, a file name: any of
them may hold a terminal escape (``ESC]52`` writes the clipboard), Rich markup (``[link=...]``, ``[/]``), Markdown or
HTML (``<img onerror=...>``, a newline and ``## heading``, ``@mention``), mathtext (``$\\frac{$``) or a LaTeX blank line.
Each sink gets the string shown as it is, never interpreted (Rich is imported only by the Rich sinks):

- :func:`visible`: control characters (C0, DEL, C1, bidirectional overrides, line separators) written as ``\\x1b``,
  ``\\n``, ``\\u202e``: the string on one line with no byte a terminal acts on.  Every other sink starts from it.
- :func:`terminal`: the terminal and pipes (``click.echo``, stderr messages): :func:`visible`.
- :func:`rich_markup`: a user string placed inside Rich markup (also :func:`rich_text`, a ``Text`` that is never parsed).
- :func:`markdown`: Markdown and the HTML inside it, one line of literal text (every ASCII punctuation
  backslash-escaped, ``@`` joined to a word joiner so no one is mentioned).
- :func:`mathtext`: matplotlib text (``$`` escaped: never mathtext; controls visible, so the SVG stays XML).
- :func:`latex`: LaTeX text (its special characters, and :func:`visible` first: no blank line ends a paragraph).
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rich.text import Text

_SHORT = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def _shown(c: str) -> str:
    if "\ud800" <= c <= "\udfff":  # a byte of a file name that is not UTF-8 (surrogateescape)
        return "\ufffd"
    if c in _SHORT:
        return _SHORT[c]
    o = ord(c)
    return f"\\x{o:02x}" if o < 0x100 else f"\\u{o:04x}" if o < 0x10000 else f"\\U{o:08x}"


_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f\u061c\u200e\u200f\u2028\u2029\u202a-\u202e\u2066-\u2069\ud800-\udfff]")


def visible(s: object) -> str:
    """``s`` on one line with every control character shown as its escape (``\\x1b``, ``\\n``, ``\\u202e``): no byte
    that a terminal, a log viewer or an XML parser would act on or refuse; a byte of a file name that is not UTF-8
    (a lone surrogate) is the replacement character U+FFFD, so the text always encodes.  Other text (accents, CJK, emoji) is kept."""
    return _CONTROL.sub(lambda m: _shown(m.group(0)), str(s))


terminal = visible
"""The terminal sink (stdout, stderr, pipes, CI logs): :func:`visible`."""


_RICH_TAG = re.compile(r"\[[a-z#/@][^[]*?]")  # what Rich's markup parser reads as a tag
_RICH_OPEN = re.compile(r"(\\*)\[")
_TRAILING_BACKSLASHES = re.compile(r"\\+$")


def rich_markup(s: object) -> str:
    """``s`` for a place that Rich parses as markup (a ``str`` given to ``Console.print``, a table's title or cell),
    next to other markup: ``Text.from_markup(f"[b]{rich_markup(s)}[/b]", emoji=False).plain == visible(s)``.

    Rich's own ``rich.markup.escape`` leaves ``\\[`` (and a ``[`` that does not look like a tag after backslashes) to
    be read as an escape; here every ``[`` is escaped and the backslashes before it doubled where Rich halves them
    (before a tag), and a trailing run of backslashes is doubled so it never escapes the tag that follows."""
    v = visible(s)
    out, i = [], 0
    for m in _RICH_OPEN.finditer(v):
        k = len(m.group(1))
        out.append(v[i:m.start()] + "\\" * (2 * k if _RICH_TAG.match(v, m.end() - 1) else k) + "\\[")
        i = m.end()
    text = "".join(out) + v[i:]
    tail = _TRAILING_BACKSLASHES.search(text)
    return text + (tail.group(0) if tail else "")


def rich_text(s: object, style: str = "") -> Text:
    """``s`` as a Rich ``Text`` (never parsed as markup), controls visible."""
    from rich.text import Text

    return Text(visible(s), style=style)


_MD_SPECIAL = re.compile(r"([\\`*_\[<&|~$#])")  # '[' escaped, no ']' or '!' can make a link or an image
_MD_LEAD = re.compile(r"^(\d+)([.)])(?=\s|$)|^()([-+=>])")
WORD_JOINER = "\u2060"
_MENTION = re.compile(r"(?<![A-Za-z0-9])@")  # '@' that starts a word (GitHub's mention; 'two-link@origin' is none)


def markdown(s: object) -> str:
    """``s`` as one line of literal Markdown text (GitHub's, CommonMark's): the characters that start markup
    backslash-escaped (emphasis, code, links, images, raw HTML, entities, table cells, strikethrough, ``$`` math,
    headings; a list or setext marker at its start), controls visible (no newline), a word joiner after an ``@`` that
    starts a word, so that GitHub mentions no one, and one before leading spaces (no list item, no code block).
    Words, digits and ``(kg)``, ``q1..q2`` stay as they are."""
    out = _MD_LEAD.sub(lambda m: (m.group(1) or "") + "\\" + (m.group(2) or m.group(4)), _MD_SPECIAL.sub(r"\\\1", visible(s)))
    if out[:1].isspace():  # at a line's start, spaces then "-" make a list item and four spaces a code block
        out = WORD_JOINER + out
    return _MENTION.sub("@" + WORD_JOINER, out)


def mathtext(s: object) -> str:
    """``s`` for a matplotlib text (a title, a label, a legend): every ``$`` escaped, so it is never mathtext and is
    drawn as written; controls visible, so an SVG figure stays valid XML."""
    return visible(s).replace("$", r"\$")


_TEX_ESC = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
            "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
            "<": r"\textless{}", ">": r"\textgreater{}", "|": r"\textbar{}"}
_TEX_RE = re.compile("|".join(re.escape(k) for k in _TEX_ESC))
_TEX_UNICODE = {"—": "---", "–": "--", "−": "-", "≠": r"$\neq$", "→": r"$\to$", "σ": r"$\sigma$", "×": r"$\times$",
                "⚠": "", "…": r"\dots{}", "′": "'", "“": "``", "”": "''", "’": "'", "·": r"$\cdot$", "±": r"$\pm$"}


def latex(s: object) -> str:
    """``s`` as LaTeX text: its special characters escaped, a few symbols as LaTeX, controls visible (a newline or
    a blank line never reaches TeX, where it would end a paragraph inside ``\\section{...}``)."""
    out = _TEX_RE.sub(lambda m: _TEX_ESC[m.group(0)], visible(s))
    for k, v in _TEX_UNICODE.items():
        out = out.replace(k, v)
    return out
