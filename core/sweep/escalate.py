"""Decide in batch, escalate the few: where a sweep point's full rank is clear without its staircase.

The pointwise rank test decides by SLICOT's staircase (``AB01ND``, :func:`~armrank.core.linear.rank.staircase`),
one call per point.  A sweep has the Kalman matrix ``K = [B AB ... A^(N-1) B]`` (eq. 6) of every point from one
stacked SVD anyway, and its smallest singular value ``sigma_N(K)`` gives a *lower* bound of the distance to
uncontrollability: for any ``(E, F)`` with ``|E|, |F| <= d``,

    |K(A + E, B + F) - K(A, B)|_2 <= g(d) = sum_{k < N} ((a + d)^k (b + d) - a^k b),   a >= |A|_2, b >= |B|_2

(expand each block ``(A + E)^k (B + F)`` and bound every term by submultiplicativity), so while
``g(d) < sigma_N(K) - err`` (``err`` bounds the round-off of the computed ``K`` and of its SVD) every pair within
``d`` of ``(A, B)`` is controllable: ``tau(A, B) > d``.

A sweep certifies nothing in extended precision (it runs its tests with ``options=SWEEP``): the only question
is what float64's staircase would say.  Its tolerance is ``N^2 eps max(|A|_F, |B|_F)`` (relative to the pair, as
``AB01ND``'s block condition estimates are), each of its block singular values is at least ``tau`` (zeroing the
rest of a block gives an uncontrollable pair that close), and the pointwise rank test calls a full verdict
"unsure" within :data:`~armrank.core.linear.rank.UNSURE` of that tolerance.  So a full rank is *clear in batch*
when the certified ``d`` is above ``UNSURE sqrt(N)`` staircase tolerances (``sqrt(N)``: the slack of a condition
estimator): the staircase would say full rank and be sure of it, and the point's verdict is recorded as decided by
``kalman bound`` without running it.  This is the sweep's counterpart of :mod:`~armrank.core.linear.clear`, whose
rule (``CLEAR |[A0 B0]|``, 1e-6 of the pair's scale) decides when a float64 verdict need not be *certified*; it is
applied there to an upper bound (the PBH margin) of a verdict already reached, here to a certified lower bound
before any staircase ran, and against the staircase's own band of doubt, since nothing is certified in a sweep.
Every other point (a rank that may be lost, a margin near the tolerance, a chain whose Kalman matrix is
numerically deficient long before the system is) is escalated to the staircase, which decides it as the pointwise
test does.  For observability the pair is the dual ``(A0^T, D0^T)``, as in the rank test.
"""

from __future__ import annotations

import numpy as np

from armrank.core.linear.rank import EPS, UNSURE

KALMAN_BOUND = "kalman bound"
"""The ``method`` a sweep records at a point whose full rank the Kalman bound made clear (no staircase ran)."""


def perturbation_bound(a: np.ndarray, b: np.ndarray, d: np.ndarray, N: int) -> np.ndarray:
    """``g(d)`` of the module docstring: how far a perturbation of size ``d`` can move the Kalman matrix."""
    g = np.zeros_like(d)
    ak, adk = np.ones_like(a), np.ones_like(a)
    for _ in range(N):
        g += adk * (b + d) - ak * b
        ak, adk = ak * a, adk * (a + d)
    return g


def kalman_clear(A: np.ndarray, B: np.ndarray, sigma: np.ndarray, sigma_max: np.ndarray) -> np.ndarray:
    """Whether the full rank of each pair of the stack ``(A, B)`` is clear (module docstring), given its Kalman
    matrix's smallest (the N-th) and largest singular values; False where anything is not finite."""
    P, N, m = B.shape
    with np.errstate(over="ignore", invalid="ignore"):
        a = np.linalg.norm(A, "fro", axis=(1, 2))
        b = np.linalg.norm(B, "fro", axis=(1, 2)) if m else np.zeros(P)
        d = UNSURE * np.sqrt(N) * N * N * EPS * np.maximum(np.maximum(a, b), EPS)  # UNSURE sqrt(N) staircase tolerances
        # round-off of K's blocks (k products of N-term sums, |A^k B| <= a^k b) and of its SVD, generously
        powers = sum(a**k for k in range(N)) * b
        err = 10.0 * N * N * EPS * (powers + np.nan_to_num(sigma_max, nan=np.inf))
        g = perturbation_bound(a, b, d, N)
        ok = np.isfinite(g) & np.isfinite(err) & np.isfinite(sigma) & (m > 0)
        return ok & (g < sigma - err)
