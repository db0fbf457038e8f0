"""Whether rank tests may go to extended precision here.

A sweep is a map of float64 verdicts and margins: within :func:`float64_only` no rank test is refined in
mpmath (:mod:`armrank.core.linear.precise`).  Kept apart from that module so that a sweep of a numeric
chain never imports mpmath or sympy.
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Iterator

_FLOAT64_ONLY = contextvars.ContextVar("armrank_float64_only", default=False)


@contextlib.contextmanager
def float64_only() -> Iterator[None]:
    """Within this block no rank test goes to extended precision (sweeps: a map of float64 points)."""
    token = _FLOAT64_ONLY.set(True)
    try:
        yield
    finally:
        _FLOAT64_ONLY.reset(token)


def extended_allowed() -> bool:
    """Whether extended precision is allowed here (not within :func:`float64_only`)."""
    return not _FLOAT64_ONLY.get()
