"""When a verdict of full rank is *clear*: no input known to 16 digits, and no re-evaluation in extended
precision, can move the pair as far as its margin.

The rule is the input-precision rule's (:mod:`~armrank.core.linear.inputs`): the decisive number, an upper
bound of the distance to losing rank (the PBH margin, the distance bracket's upper bound), against
:data:`CLEAR` times ``||[A0 B0]||_2``.  Above it, no input within 16 digits reaches it unless ``A0`` moves by
more than ``CLEAR / (eps k) ~ 4e9 / k`` times its own size per relative change of one of the ``k`` inputs,
and the float64 pair (which the extended-precision matrices must match to ``1e-9``, module
:mod:`~armrank.core.linear.certify`) is well inside that margin.

Where a full verdict is clear, neither the 50-digit re-decision nor Gu's test decides anything:

- the Kalman matrix's rank, below the staircase's (a power matrix of a chain of modest length is
  numerically rank-deficient long before the system is), is then a warning, not a doubt, where 50 digits could
  re-decide the verdict (they would confirm it; :func:`~armrank.core.linear.rank.unsure`).  Where they cannot (a
  numeric chain, a sweep) the verdict stays ``undecided`` as before: the rule changes no verdict;
- the distance bracket of a verdict float64 then decides keeps its upper bound and the short branch and bound's
  lower one; Gu's test, whose eigenproblem of order ``2N^2`` costs about a second at 12 states, runs only where
  the verdict is not clear or where it is cheap (:data:`~armrank.core.linear.distance.GU_CHEAP`).
"""

from __future__ import annotations

import math

CLEAR = 1e-6  # decisive number / ||[A0 B0]||_2 above which a full verdict is clear
TINY = 2.220446049250313e-16  # float64 eps: the smallest scale a pair is measured against


def threshold(scale: float) -> float:
    """The decisive number above which a full verdict of a pair of norm ``scale`` is clear."""
    return CLEAR * max(scale, TINY)


def is_clear(decisive: float | None, scale: float) -> bool:
    """Whether a full verdict whose decisive number is ``decisive`` (None: not computed) is clear."""
    return decisive is not None and math.isfinite(decisive) and decisive > threshold(scale)
