"""A sweep's margins written to the digits their method determines: the "absolute" rule of the analysis JSON.

A margin of a rank test is a singular value (of ``C0``/``O0``, of ``[A0 - sI, B0]``, of the staircase's blocks, of
``J(q)``); a backward-stable SVD gets it to an *absolute* error ``u`` (a multiple of ``eps`` times the matrix's
norm), not a relative one.  Where the rank is lost the margin is pure round-off (4.4e-16 on one kernel, 2.9e-16
on another).  As :mod:`armrank.reports.precision` writes ``*.details.pbh.margin`` and the other round-off fields
(its rule ``_ROUNDOFF``), a margin is written as the nearest multiple of ``q``, the smallest power of ten >= ``2u``
(:func:`quantum`, :func:`to_quantum`, defined here once and used by both): a round-off value is 0 on every machine
and on every path that computed it, a larger one keeps the digits above its error (12 at most).

The error bounds ``u`` of one point, from its own matrices (``N`` states, ``m`` inputs or outputs), each at least
the tolerance of the rank test the analysis JSON rounds the same field with:

- Kalman ``sigma_min`` of ``K = C0`` or ``O0`` (eqs. 6-7): ``max(shape K) eps sigma_max(K)``, the Kalman test's
  tolerance (:func:`kalman_error`);
- PBH ``sigma_min([A0 - sI, B0])``: ``(N + m) eps (2 |A0|_F + |B0|_F)``, the PBH test's tolerance
  ``max(N, N + m) eps sigma_max([A0 - sI, B0])`` bounded at every eigenvalue ``s`` at once (``|s| <= |A0|_2 <=
  |A0|_F``, ``sigma_max <= |s| + |A0|_2 + |B0|_2``), so the bound does not depend on which eigenvalue the
  minimum fell on (:func:`pbh_error`);
- staircase margin: ``N^2 eps max(|A0|_F, |B0|_F)``, the staircase's own tolerance (:func:`staircase_error`);
- LEL ``sigma_min(J)``: ``max(shape J) eps sigma_max(J)`` (:func:`lel_error`).

The distance bracket (``tau``, ``tau_lower``) is not rounded here: it is a bracket of a minimisation, not a singular
value of the point's matrices.
"""

from __future__ import annotations

import math
from decimal import ROUND_HALF_EVEN, Decimal

import numpy as np
from numpy.typing import ArrayLike

EPS = 2.220446049250313e-16


def quantum(u: float) -> float:
    """The smallest power of ten >= ``2u``: the step an absolute field with error ``u`` is written to."""
    return 10.0 ** math.ceil(math.log10(2 * u) - 1e-12)


def to_quantum(x: float, u: float) -> float:
    """``x`` as the nearest multiple of :func:`quantum` ``(u)`` (ties to even), exactly."""
    if x == 0 or not math.isfinite(x):
        return x
    e = math.ceil(math.log10(2 * u) - 1e-12)
    d = Decimal(x)
    if e <= d.adjusted() - 11:  # a step at or below the 12th significant digit: the 12 digits written decide
        return x
    return float(d.quantize(Decimal(1).scaleb(e), rounding=ROUND_HALF_EVEN)) + 0.0


def to_quanta(x: ArrayLike, u: ArrayLike) -> np.ndarray:
    """:func:`to_quantum` of every entry (``u`` broadcast; an entry with ``u`` not finite or <= 0, or ``x`` NaN, kept).

    The same floats, vectorized: the decade tests by ``log10``, and where the step is above the 12th digit ``x``
    scaled by an exact power of ten ``10^-e`` (``|e| <= 22``), rounded to the integer (ties to even) and scaled back
    by one correctly rounded division or product, the correctly rounded value of the exact decimal; where that is
    not certain (a ``log10`` within 1e-9 of an integer, the scaled value within 1e-3 of a half) the scalar decides."""
    x = np.asarray(x, dtype=np.float64)
    ub = np.broadcast_to(np.asarray(u, dtype=np.float64), x.shape)
    out = x.ravel() + 0.0
    flat_u = ub.ravel()
    idx = np.flatnonzero(np.isfinite(out) & (out != 0.0) & np.isfinite(flat_u) & (flat_u > 0.0))
    if not idx.size:
        return out.reshape(x.shape)
    xv, uv = out[idx], flat_u[idx]
    with np.errstate(all="ignore"):
        le = np.log10(2 * uv) - 1e-12
        e = np.ceil(le)
        lx = np.log10(np.abs(xv))
        sure = (np.abs(le - np.rint(le)) > 1e-9) & (np.abs(lx - np.rint(lx)) > 1e-9)
        keep = sure & (e <= np.floor(lx) - 11)
        k = -e
        ok = sure & ~keep & (np.abs(k) <= 22)
        p = 10.0 ** np.abs(np.where(ok, k, 0.0))  # exact: a power of ten up to 1e22
        y = np.where(k >= 0, xv * p, xv / p)
        ok &= np.abs(np.abs(y - np.floor(y)) - 0.5) > 1e-3
        n = np.rint(y)  # ties to even, as ROUND_HALF_EVEN (exact where ok)
        r = np.where(k >= 0, n / p, n * p) + 0.0
    res = np.where(keep, xv, np.where(ok, r, 0.0))
    for j in np.flatnonzero(~(keep | ok)).tolist():
        res[j] = to_quantum(float(xv[j]), float(uv[j]))
    out[idx] = res
    return out.reshape(x.shape)


def _fro(M: np.ndarray) -> np.ndarray:
    """``|M|_F`` of one matrix or of each of a stack (0 for an empty one)."""
    return np.sqrt(np.sum(np.square(M), axis=(-2, -1))) if M.size else np.zeros(M.shape[:-2])


def kalman_error(sigma_max: ArrayLike, shape: tuple[int, int]) -> np.ndarray:
    """``u`` of the Kalman ``sigma_min``: ``max(shape) eps sigma_max``, the Kalman rank test's tolerance."""
    return max(shape) * EPS * np.asarray(sigma_max, dtype=np.float64)


def pbh_error(A: np.ndarray, M: np.ndarray, observe: bool) -> np.ndarray:
    """``u`` of the PBH margin of ``(A, B)`` (``M = B``) or ``(A, D)`` (``observe``, ``M = D``): ``(N + m) eps
    (2 |A|_F + |M|_F)`` (see the module); ``A``, ``M`` one matrix each or stacks."""
    m = M.shape[-2] if observe else M.shape[-1]
    return (A.shape[-1] + m) * EPS * (2 * _fro(A) + _fro(M))


def staircase_error(A: np.ndarray, M: np.ndarray) -> np.ndarray:
    """``u`` of the staircase margin: ``N^2 eps max(|A|_F, |M|_F, eps)``, the staircase's tolerance."""
    N = A.shape[-1]
    return N * N * EPS * np.maximum(np.maximum(_fro(A), _fro(M)), EPS)


def lel_error(sigma_max: ArrayLike, shape: tuple[int, int]) -> np.ndarray:
    """``u`` of the LEL margin ``sigma_min(J)``: ``max(shape J) eps sigma_max(J)``."""
    return max(shape) * EPS * np.asarray(sigma_max, dtype=np.float64)
