"""Distance to uncontrollability, ``tau(A, B) = min over complex s of sigma_min([A - sI, B])`` (Eising 1984).

``tau`` is the 2-norm of the smallest perturbation ``[dA, dB]`` that makes ``(A + dA, B + dB)``
uncontrollable; the distance to unobservability of ``(A, D)`` is ``tau(A^T, D^T)``.  The PBH margin
(``sigma_min`` at the eigenvalues of ``A``) is only an upper bound of it.

Both bounds are computed, and the bracket is certified to the relative accuracy :data:`REL`
(``upper <= (1 + REL) lower``):

- **upper**: ``sigma_min`` at any ``s`` bounds ``tau`` from above; the best of the eigenvalues and a
  local minimisation (Nelder-Mead) from the best of them, and from every point Gu's test returns.
- **lower**: Gu's test (M. Gu, SIAM J. Matrix Anal. Appl. 21 (2000) 989-1003; the form of Gu, Mengi,
  Overton, Xia and Zhu, SIMAX 28 (2006) 477-502, Theorem 2.1).  For ``delta1 > delta2`` and
  ``eta = 2 (delta1 - delta2)``: if ``tau <= delta2`` there are real ``x, y`` at which ``delta1`` is a
  singular value of both ``[A - (x + iy)I, B]`` and ``[A - (x + eta + iy)I, B]`` (the sublevel set of
  ``delta1`` holds a disc of radius ``eta/2``, ``sigma_min`` being 1-Lipschitz).  ``delta1`` is a singular
  value at ``x + iy`` exactly when ``x`` is a real eigenvalue of ``H(y) = [[A - iyI, BB^T/delta1 -
  delta1 I], [-delta1 I, A^T + iyI]]``; ``H(y)`` and ``H(y) - eta I`` share an eigenvalue exactly when
  ``H X - X (H - eta I) = 0`` has a solution ``X != 0``, a generalized eigenvalue problem in ``iy`` of
  order ``4N^2`` whose ``2N^2`` infinite eigenvalues (the diagonal blocks of ``X``) are deflated by an
  orthogonal transformation to leave a generalized eigenvalue problem of order ``2N^2`` (:func:`gu_pairs`).  No
  imaginary eigenvalue ``2iy`` with a real pair ``x, x + eta`` of ``H(y)`` proves ``tau > delta2``.
  The test runs at ``delta1 = upper / (1 + REL/2)``, ``delta2 = upper / (1 + REL)``: when ``upper`` is
  the minimum, ``delta1 < tau`` is a singular value nowhere and no pair exists, even where the minimisers
  form a curve (the double integrator's circle); points it finds restart the local minimisation (a
  lower ``upper``), up to :data:`GU_TESTS` tests, then ``delta2`` is cut to ``upper/2, /8, /32`` until
  the test certifies one.  Its cost is ``O(N^6)``: above :data:`MAX_ORDER` (``2N^2``) it is not run
  and the bracket is not certified (said in ``reason``), unless the caller raises ``max_order``.
- **first, a short branch and bound** (below, within :data:`QUICK` evaluations, a few milliseconds): it
  closes the bracket of most small arms (the paper's SCARA and two-link arm, Lee's arm: 650-1800
  evaluations), and then neither Gu's eigenproblem is solved nor scipy.linalg imported (0.15-0.2 s of
  a whole ``armrank analyze``); where it does not, Gu's test runs from its upper bound.
- **fallback**: past that size, the former branch and bound over the field of values (``sigma_min``
  moves by at most ``|s - s'|``; a minimiser lies in ``W(A)``, inside ``[lambda(Re A)] x
  [lambda(Im A)]``), within :data:`BUDGET` evaluations: a valid lower bound, certified only if it
  closes the bracket, which it rarely does from 24 states.  Each bound allows the round-off of the
  computed singular values, ``4 (N + m) eps (||[A B]|| + |s|)``; the test's decisions use a relative
  tolerance :data:`GU_TOL` (a doubtful eigenvalue counts as real, which can only cost a certificate).
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .simplex import nelder_mead

REL = 2e-2  # certified relative accuracy: upper <= (1 + REL) * lower
QUICK = 2_000  # sigma_min evaluations of the branch and bound tried before Gu's test (0 to go straight to it)
MAX_ORDER = 288  # Gu's eigenproblem (order 2N^2) is solved by default up to this order: N <= 12 states
GU_TESTS = 6  # Gu tests per distance: restarts of the local minimisation, then the halvings of delta2
GU_TOL = 1e-6  # an eigenvalue within GU_TOL * ||H|| of the real (imaginary) axis counts as real (imaginary)
BUDGET = 10_000  # sigma_min evaluations of the branch and bound before it gives up certifying (up to BUDGET_N states)
BUDGET_N = 12  # past this many states the budget shrinks like N^-3, the cost of one evaluation growing like N^3
EPS = float(np.finfo(float).eps)
NEAR = 1e-3  # a full-rank verdict whose scale-free distance is below this gets a warning
METHOD_GU = "Gu's test, real eigenvalues of an eigenproblem of order 2N^2 (lower); local minimisation (upper)"
METHOD_BB = "Lipschitz branch and bound over the field of values (lower); local minimisation (upper)"
METHOD = METHOD_GU
_SKIPPED = contextvars.ContextVar("armrank_distance_skipped", default=False)


@contextlib.contextmanager
def skipped() -> Iterator[None]:
    """Within this block rank tests do not compute the distance (sweeps, which record only margins)."""
    token = _SKIPPED.set(True)
    try:
        yield
    finally:
        _SKIPPED.reset(token)


def wanted() -> bool:
    """Whether rank tests compute the distance here (not within :func:`skipped`)."""
    return not _SKIPPED.get()


@dataclass(frozen=True)
class Distance:
    """``tau`` bracketed: ``lower <= tau <= upper`` (``lower`` is ``None`` when no bound was computed);
    ``s`` the best minimiser found as ``[re, im]``; ``relative`` is ``upper / scale`` with ``scale =
    ||[A B]||_2`` (the scale-free distance); ``certified`` says ``upper <= (1 + accuracy) lower`` or
    ``upper`` is at round-off (an uncontrollable pair, ``tau = 0``); ``reason`` says why not, when not;
    ``evaluations`` counts ``sigma_min``, ``tests`` Gu's tests."""

    upper: float
    lower: float | None
    s: list[float]
    relative: float
    scale: float
    certified: bool
    accuracy: float
    evaluations: int
    method: str = METHOD
    reason: str = ""
    tests: int = 0


def sigma_min(A: np.ndarray, B: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``sigma_min([A - sI, B])`` for every complex ``s`` of a 1-D array, in memory-bounded batches."""
    N, m = A.shape[0], B.shape[1]
    s = np.asarray(s, complex).ravel()
    out = np.empty(s.size)
    chunk = max(1, int(2e7 // (16 * N * (N + m))))
    base = np.hstack([A, B]).astype(complex)
    eye = np.hstack([np.eye(N), np.zeros((N, m))])
    for i in range(0, s.size, chunk):
        M = base[None, :, :] - s[i:i + chunk, None, None] * eye[None, :, :]
        out[i:i + chunk] = np.linalg.svd(M, compute_uv=False)[:, -1]
    return out


def default_budget(N: int) -> int:
    """The branch and bound's evaluations for ``N`` states: :data:`BUDGET`, shrinking like ``N^-3`` past
    :data:`BUDGET_N` (at least 500), so that the time of one distance stays roughly bounded."""
    return BUDGET if N <= BUDGET_N else max(500, int(BUDGET * (BUDGET_N / N) ** 3))


@dataclass(frozen=True)
class GuTest:
    """One run of Gu's test at ``(delta1, delta2)``: ``pairs`` the points ``(x + iy, x + eta + iy)`` found
    (none: ``tau > delta2``); ``solvable`` is false when the equations of the diagonal blocks ``X11, X22``
    are dependent (the deflation fails, the pencil may be singular), and the test then decides nothing."""

    delta1: float
    delta2: float
    pairs: list[tuple[complex, complex]]
    solvable: bool = True


def gu_pairs(A: np.ndarray, B: np.ndarray, delta1: float, delta2: float, tol: float = GU_TOL) -> GuTest:
    """Gu's test (module docstring): the pairs of points ``eta = 2 (delta1 - delta2)`` apart on one
    horizontal line at which ``delta1`` is a singular value of ``[A - sI, B]``; none proves ``tau > delta2``.

    ``H0 = [[A, P], [qI, A^T]]`` is ``H(0)`` balanced by a diagonal similarity (``P = c (BB^T/delta1 -
    delta1 I)``, ``q = -delta1/c``, both of norm ``sqrt(delta1 ||BB^T/delta1 - delta1 I||)``); with
    ``E0 = diag(I, -I)``, ``H(y) = H0 - iy E0`` and ``H0 X - X H0 + eta X = iy (E0 X - X E0)`` is, in ``vec``
    form (``vec(KXL) = (L^T (x) K) vec X``), the pencil ``L - iy E`` of order ``4N^2``.  ``E`` is diagonal
    and zero on the blocks ``X11, X22``; an orthogonal ``Q`` with ``Q^T L[:, X11 X22] = [R; 0]`` leaves the
    pencil of order ``2N^2`` ``(Q2^T L[:, X12 X21], Q2^T E[:, X12 X21])`` (QZ), with no inversion: the
    Sylvester operators of the diagonal blocks are far from normal for arms (condition 1e8 at 12 states),
    and eliminating them by solves loses the imaginary eigenvalues.  For each ``y`` found, the real
    eigenvalues of ``H(y)`` ``eta`` apart are the pairs."""
    A, B = np.asarray(A, float), np.asarray(B, float)
    N = A.shape[0]
    eta = 2.0 * (delta1 - delta2)
    eye = np.eye(N)
    G = B @ B.T / delta1 - delta1 * eye
    g = max(float(np.linalg.norm(G, 2)), delta1 * EPS)
    c = np.sqrt(delta1 / g)
    P, q = c * G, -delta1 / c
    H0 = np.block([[A, P], [q * eye, A.T]])
    e = np.r_[np.ones(N), -np.ones(N)]
    E0 = np.diag(e)
    h = float(np.linalg.norm(H0, 2)) + eta  # the size of the problem, for the tolerances
    I2 = np.eye(2 * N)
    L = np.kron(I2, H0) - np.kron(H0.T, I2) + eta * np.eye(4 * N * N)
    ediag = (e[:, None] - e[None, :]).ravel(order="F")  # I (x) E0 - E0 (x) I: e_i - e_j at vec index (i, j)
    zero = ediag == 0  # the blocks X11, X22: no y in their equations
    k = int(zero.sum())
    from scipy.linalg import eigvals, qr  # here, not at import: the QZ and pivoted QR only Gu's test needs (0.2-0.3 s)

    Q, R, _ = qr(L[:, zero], mode="full", pivoting=True)
    if abs(R[k - 1, k - 1]) < 1e-13 * abs(R[0, 0]):  # the equations of X11, X22 are dependent: the pencil may be singular
        return GuTest(delta1, delta2, [], solvable=False)
    Q2t = Q[:, k:].T  # orthogonal to the equations of X11, X22: deflates the 2N^2 infinite eigenvalues
    mu = eigvals(Q2t @ L[:, ~zero], Q2t[:, ~zero] * ediag[~zero][None, :])
    mu = mu[np.isfinite(mu)]
    ys = np.unique(np.round(np.abs(mu[np.abs(mu.real) <= tol * h].imag), 12))
    pairs: list[tuple[complex, complex]] = []
    near = min(np.sqrt(tol) * h, eta / 4)  # a real double eigenvalue splits by sqrt(error); never pairs x with itself
    for y in ys:
        x = np.linalg.eigvals(H0 - 1j * y * E0)
        xr = np.sort(x[np.abs(x.imag) <= near].real)
        d = xr[None, :] - xr[:, None] - eta
        for i, j in zip(*np.nonzero(np.abs(d) <= near), strict=True):
            pairs.append((complex(xr[i], y), complex(xr[j], y)))
    return GuTest(delta1, delta2, pairs)


def distance(A: np.ndarray, B: np.ndarray, rel: float = REL, budget: int | None = None,
             max_order: int = MAX_ORDER, quick: int = QUICK) -> Distance:
    """``tau(A, B)`` for a real pair, bracketed to relative accuracy ``rel`` (module docstring): the branch
    and bound within ``quick`` evaluations, then Gu's test when its eigenproblem's order ``2N^2`` is at most
    ``max_order``, else the branch and bound within ``budget`` (default :func:`default_budget`) evaluations.

    The last few pairs are remembered by their bytes: an analysis asks for the same pair more than
    once (the techniques that agree with the reference share ``(A0, B0)``, and all share ``(A0, D0)``)."""
    A, B = np.asarray(A, float), np.asarray(B, float)
    return _remembered(A.tobytes(), A.shape, B.tobytes(), B.shape, rel, budget, max_order, quick)


@lru_cache(maxsize=32)
def _remembered(a: bytes, a_shape: tuple[int, ...], b: bytes, b_shape: tuple[int, ...], rel: float,
                budget: int | None, max_order: int, quick: int) -> Distance:
    return _distance(np.frombuffer(a).reshape(a_shape), np.frombuffer(b).reshape(b_shape), rel, budget, max_order,
                     quick)


def _distance(A: np.ndarray, B: np.ndarray, rel: float, budget: int | None, max_order: int,
              quick: int = QUICK) -> Distance:
    N, m = A.shape[0], B.shape[1]
    budget = default_budget(N) if budget is None else budget
    scale = float(np.linalg.norm(np.hstack([A, B]), 2)) if N else 0.0
    if N == 0:
        return Distance(0.0, 0.0, [0.0, 0.0], 0.0, scale, True, rel, 0)
    ev = np.linalg.eigvals(A)
    ev = np.where(ev.imag < 0, ev.conj(), ev)
    if m == 0 or not np.any(B):
        lam = complex(ev[0])
        return Distance(0.0, 0.0, [lam.real, lam.imag], 0.0, scale, True, rel, 0)

    def roundoff(s: complex) -> float:
        return 4 * (N + m) * EPS * (scale + abs(s))

    count = ev.size
    f_ev = sigma_min(A, B, ev)
    best_s, upper = complex(ev[int(np.argmin(f_ev))]), float(f_ev.min())
    s, fp, n = _polish(A, B, best_s, scale)
    count += n
    if fp < upper:
        best_s, upper = s, fp
    if upper <= roundoff(best_s):
        return _result(best_s, upper, 0.0, scale, True, rel, count, METHOD_GU)
    if max_order < 2 * N * N:
        why = f"Gu's eigenproblem has order 2N^2 = {2 * N * N} > {max_order}, too costly here; "
        return _branch_and_bound(A, B, best_s, upper, count, rel, budget, scale, roundoff, why)
    if quick > 0:
        short = _branch_and_bound(A, B, best_s, upper, count, rel, count + quick, scale, roundoff, "")
        if short.certified:
            return short
        count = short.evaluations
        if short.upper < upper:  # Gu's test starts from the lower of the two upper bounds (s as reported, to 6 digits)
            best_s, upper = complex(*short.s), short.upper

    tests = 0
    while tests < GU_TESTS:
        r = roundoff(best_s)
        t = gu_pairs(A, B, upper / (1 + rel / 2), min(upper / (1 + rel) + r, upper / (1 + 3 * rel / 4)))
        tests += 1
        if not t.solvable:
            return _branch_and_bound(A, B, best_s, upper, count, rel, budget, scale, roundoff,
                                     "Gu's pencil could not be deflated (the equations of its diagonal blocks are dependent); ")
        if not t.pairs:
            lower = max(0.0, t.delta2 - r)
            return _result(best_s, upper, lower, scale, upper <= (1 + rel) * lower * (1 + 1e-12), rel, count, METHOD_GU,
                           "the round-off of sigma_min is above the accuracy asked", tests)
        improved = False
        for z1, z2 in t.pairs:
            for z0 in (z1, (z1 + z2) / 2, z2):
                s, fs, n = _polish(A, B, z0, scale)
                count += n
                if fs < upper * (1 - 1e-6):
                    best_s, upper, improved = s, fs, True
        if upper <= roundoff(best_s):
            return _result(best_s, upper, 0.0, scale, True, rel, count, METHOD_GU, tests=tests)
        if not improved:
            break
    lower, delta2 = 0.0, upper / 2
    while tests < GU_TESTS + 3 and delta2 > roundoff(best_s):  # a smaller delta2 the test certifies: upper/2, /8, /32
        t = gu_pairs(A, B, upper / (1 + rel / 2), delta2)
        tests += 1
        if t.solvable and not t.pairs:
            lower = delta2 - roundoff(best_s)
            break
        delta2 /= 4
    why = (f"after {tests} tests Gu's test still finds points on one line where delta1 = upper/(1 + {rel / 2:g}) is a "
           f"singular value, and local minimisation from them no longer lowers the upper bound")
    return _result(best_s, upper, max(0.0, lower), scale, upper <= (1 + rel) * lower, rel, count, METHOD_GU, why, tests)


def _branch_and_bound(A: np.ndarray, B: np.ndarray, best_s: complex, upper: float, count: int, rel: float,
                      budget: int, scale: float, roundoff: Callable[[complex], float], why: str) -> Distance:
    """The fallback lower bound: a Lipschitz branch and bound over a box holding the field of values
    (module docstring), within ``budget`` evaluations of ``sigma_min``; ``why`` says why Gu's test did not run.
    ``best_s`` is a local minimiser already (polished); a cell's centre below it is polished in turn."""
    x0, x1 = np.linalg.eigvalsh((A + A.T) / 2)[[0, -1]]
    y1 = max(float(np.linalg.eigvalsh((A - A.T) / 2j)[-1]), 0.0)
    wx, wy = max(x1 - x0, 0.0), y1
    h = max(wx, wy, roundoff(best_s)) / 16
    nx, ny = max(1, int(np.ceil(wx / h))), max(1, int(np.ceil(wy / h)))
    hx, hy = wx / nx / 2, wy / ny / 2
    cx = x0 + hx * (2 * np.arange(nx) + 1)
    cy = hy * (2 * np.arange(ny) + 1)
    centres = (cx[:, None] + 1j * cy[None, :]).ravel()
    dropped = np.inf  # the smallest lower bound of a dropped cell
    lower = 0.0
    moved = False  # best_s comes polished: polished again only if a cell's centre beats it
    while True:
        f = sigma_min(A, B, centres)
        count += centres.size
        k = int(np.argmin(f))
        if f[k] < upper:
            best_s, upper, moved = complex(centres[k]), float(f[k]), True
        bound = f - np.hypot(hx, hy) - 4 * (A.shape[0] + B.shape[1]) * EPS * (scale + np.abs(centres))
        lower = max(0.0, float(min(bound.min(), dropped)))
        if upper <= roundoff(best_s):
            return _result(best_s, upper, 0.0, scale, True, rel, count, METHOD_BB)
        keep = bound < upper / (1 + rel)
        if np.any(~keep):
            dropped = min(dropped, float(bound[~keep].min()))
        done = not np.any(keep)
        if done or count + 4 * int(keep.sum()) > budget:
            if moved:
                s, fs, n = _polish(A, B, best_s, scale)
                count += n
                if fs < upper:
                    best_s, upper = s, fs
            lower = max(0.0, float(min(dropped, upper))) if done else min(lower, upper)
            ok = upper <= (1 + rel) * lower
            return _result(best_s, upper, lower, scale, ok, rel, count, METHOD_BB,
                           "" if ok else why + f"the branch and bound's {budget} evaluations do not close the bracket")
        hx, hy = hx / 2, hy / 2
        c = centres[keep]
        centres = np.concatenate([c + dx * hx + 1j * dy * hy for dx in (-1, 1) for dy in (-1, 1)])


def observability_distance(A: np.ndarray, D: np.ndarray, rel: float = REL, budget: int | None = None) -> Distance:
    """The distance to unobservability of ``(A, D)``: ``tau(A^T, D^T)``."""
    return distance(np.asarray(A, float).T, np.asarray(D, float).T, rel, budget)


def bracket_text(upper: float, lower: float | None, certified: bool) -> str:
    """The bracket in a few characters: ``0.737-0.744``, ``0 (round-off)``, or the upper bound said to be uncertified."""
    if certified and (lower == 0.0 or upper == 0.0):
        return f"0 (round-off {upper:.1e})" if upper > 0 else "0"
    if certified:
        return f"{lower:.3g}-{upper:.3g}"
    return f"<= {upper:.3g} (not certified)"


def nearest_text(kind: str, upper: float, s: list[float], relative: float, certified: bool) -> str:
    """The plain-words sentence: how far the nearest uncontrollable (unobservable) arm is, and where."""
    what = "uncontrollable" if kind == "controllability" else "unobservable"
    at = f"{s[0]:.4g}" if s[1] == 0 else f"{s[0]:.4g}{s[1]:+.4g}j"
    sure = "" if certified else " (an upper bound; not certified)"
    return (f"the nearest {what} arm is a perturbation of norm {upper:.2g}{sure} away, at s = {at} "
            f"({relative:.2g} of ||[A0 B0]||; in the units of the state: rad, rad/s, m, m/s)")


def _polish(A: np.ndarray, B: np.ndarray, s0: complex, scale: float) -> tuple[complex, float, int]:
    """A local minimum of ``sigma_min`` from ``s0`` (Nelder-Mead over ``(re, im)``): an upper bound."""
    step = max(abs(s0), scale, 1.0) * 1e-2
    base = np.hstack([A, B]).astype(complex)
    eye = np.hstack([np.eye(A.shape[0]), np.zeros(B.shape)])

    def fun(p: np.ndarray) -> float:  # sigma_min(A, B, [s]) for one s, without its batching
        return float(np.linalg.svd(base - (p[0] + 1j * abs(p[1])) * eye, compute_uv=False)[-1])

    simplex = np.array([[s0.real, s0.imag], [s0.real + step, s0.imag], [s0.real, s0.imag + step]])
    r = nelder_mead(fun, simplex, xatol=1e-12 * max(scale, 1.0), fatol=1e-16, maxfev=200)
    s = complex(r.x[0], abs(r.x[1]))
    return s, float(r.fun), int(r.nfev)


def _located(x: float, scale: float) -> float:
    """A coordinate of the minimiser to the accuracy a quadratic minimum allows (6 digits; below
    ``1e-6 max(scale, 1)`` it is zero), so that round-off does not show in reports."""
    if abs(x) < 1e-6 * max(scale, 1.0):
        return 0.0
    return float(f"{x:.6g}") + 0.0


def _result(s: complex, upper: float, lower: float, scale: float, certified: bool, rel: float, count: int,
            method: str, reason: str = "", tests: int = 0) -> Distance:
    return Distance(float(upper), float(lower), [_located(s.real, scale), _located(s.imag, scale)],
                    float(upper / scale) if scale > 0 else 0.0, scale, bool(certified), rel, int(count),
                    method, "" if certified else reason, tests)
