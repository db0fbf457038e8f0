"""How numbers, vectors and matrices are written for people: one formatter for the command line,
the terminal UI, the reports and the notes of the JSON.

Numbers get a fixed count of significant digits, ``-0`` is ``0``; vectors and matrices are written on
one line (``[0, 0, -2.943]``, ``[[8.113, -12.97], [-12.97, 25.9]]``) so a note never holds a
newline or numpy's repr.  The JSON itself keeps numbers as numbers; this is only for text.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

DIGITS = 4  # significant digits of a number in running text


def number(x: float, digits: int = DIGITS) -> str:
    """``x`` to ``digits`` significant digits; an exact or rounded zero is ``0`` (never ``-0``)."""
    x = float(x)
    if not math.isfinite(x):
        return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")
    if x == 0:
        return "0"
    s = f"{x:.{digits}g}"
    return "0" if s in ("0", "-0") else s


def vector(v: Iterable, digits: int = DIGITS) -> str:
    """A vector on one line: ``[0, 0, -2.943]``."""
    return "[" + ", ".join(number(x, digits) for x in _flat(v)) + "]"


def matrix(M, digits: int = DIGITS) -> str:
    """A matrix on one line, row by row: ``[[1, 0], [0, 1]]`` (a vector as :func:`vector`)."""
    rows = _rows(M)
    if rows is None:
        return vector(M, digits)
    return "[" + ", ".join(vector(r, digits) for r in rows) + "]"


def _flat(v) -> list:
    tolist = getattr(v, "tolist", None)
    v = tolist() if tolist is not None else v
    out: list = []
    for x in v:
        out.extend(_flat(x) if isinstance(x, (list, tuple)) else [x])
    return out


def _rows(M) -> list | None:
    tolist = getattr(M, "tolist", None)
    M = tolist() if tolist is not None else M
    if isinstance(M, (list, tuple)) and M and all(isinstance(r, (list, tuple)) for r in M):
        return list(M)
    return None


def file_name(path: str) -> str:
    """The last part of ``path`` as text that always encodes: a byte of a file name that is not UTF-8 (which Python
    holds as a lone surrogate) becomes the replacement character U+FFFD, so an arm named after its file can be
    printed and written to every report."""
    import os

    return os.path.basename(path).encode("utf-8", "surrogateescape").decode("utf-8", "replace")
