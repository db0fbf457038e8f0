"""Distance to uncontrollability, ``tau(A, B) = min over complex s of sigma_min([A - sI, B])`` (Eising 1984).

(Over 500 lines, one algorithm: the bracket's upper search, the branch and bound and Gu's test share
their round-off rules and are read together.)

``tau`` is the 2-norm of the smallest perturbation ``[dA, dB]`` that makes ``(A + dA, B + dB)``
uncontrollable; the distance to unobservability of ``(A, D)`` is ``tau(A^T, D^T)``.  The PBH margin
(``sigma_min`` at the eigenvalues of ``A``) is only an upper bound of it.

Both bounds are computed, and the bracket is certified to the relative accuracy :data:`REL`
(``upper <= (1 + REL) lower``):

- **upper**: ``sigma_min`` at any ``s`` bounds ``tau`` from above; a local minimisation started at every
  eigenvalue, its real part, 0 and the best local minima of a coarse polar grid scaled to the spectrum (a
  batched compass search, then Nelder-Mead from the best point: :func:`_upper`; one start, the eigenvalue
  of least ``sigma_min``, stops in a local basin of a badly scaled arm), and from the points Gu's test returns.
  Past :data:`LARGE` states (where Gu's test does not run by default) the starts are the eigenvalues, their real
  parts and 0, and the local search alternates between ``s`` and the left singular vector (:func:`_alternate`:
  a solve of order ``N`` a step instead of four SVDs): the same minima on the chains and random pairs tried, at
  a fifth of the time (bench/results/load.md).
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
  computed singular values, ``4 (N + m) eps (||[A B]|| + |s|)`` (also below the computed upper bound).
- **the test's margins**: each decision of Gu's test allows the computed eigenvalue's own error, its
  condition (from its left and right eigenvectors) times ``eps`` times the norm, never a tolerance in ``eta``
  (:func:`gu_pairs`): a doubtful eigenvalue counts as imaginary (real), which can only cost a certificate.
  "No pair" is a proof only so; when an eigenvalue of the pencil cannot be placed, or the errors of
  ``H(y)``'s eigenvalues exceed ``eta/4``, the test says it cannot decide, the fallback branch and bound
  gives the lower bound, and the bracket is certified only if that closes it (``reason`` says so).  A badly
  scaled arm (masses over four decades: ``||H||`` 2e5 against ``eta`` 1e-3) is then ``certified: false``
  rather than wrong.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from .simplex import nelder_mead

_SVD_VALUES: Callable | None
try:  # the kernel of np.linalg.svd(M, compute_uv=False), the same numbers without its checks (half of its 18 us)
    from numpy.linalg import _umath_linalg

    _SVD_VALUES = _umath_linalg.svd
except (ImportError, AttributeError):  # pragma: no cover - a numpy without it: np.linalg.svd
    _SVD_VALUES = None

REL = 2e-2  # certified relative accuracy: upper <= (1 + REL) * lower
QUICK = 2_000  # sigma_min evaluations of the branch and bound tried before Gu's test (0 to go straight to it)
MAX_ORDER = 288  # Gu's eigenproblem (order 2N^2) is solved by default up to this order: N <= 12 states
GU_CHEAP = 72  # up to this order (N <= 6 states) Gu's test costs milliseconds and runs even where the verdict is clear
CLEAR_WORDS = "1e-6 of ||[A B]||_2, the input-precision rule"
GU_TESTS = 6  # Gu tests per distance: restarts of the local minimisation, then the halvings of delta2
GU_TOL = 1e-6  # besides its error radius, a pencil eigenvalue within GU_TOL (||A|| + delta1) of the imaginary axis counts
PAIR_STARTS = 6  # points of Gu's pairs (the lowest sigma_min) from which the local minimisation restarts
BUDGET = 10_000  # sigma_min evaluations of the branch and bound before it gives up certifying (up to BUDGET_N states)
BUDGET_N = 12  # past this many states the budget shrinks like N^-3, the cost of one evaluation growing like N^3
EPS = float(np.finfo(float).eps)
NEAR = 1e-3  # a full-rank verdict whose scale-free distance is below this gets a warning
METHOD_GU = "Gu's test, real eigenvalues of an eigenproblem of order 2N^2 (lower); local minimisation (upper)"
METHOD_BB = "Lipschitz branch and bound over the field of values (lower); local minimisation (upper)"
METHOD = METHOD_GU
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
    (none: ``tau > delta2``); ``solvable`` is false when the test decides nothing (``why``): the equations
    of the diagonal blocks ``X11, X22`` are dependent (the deflation fails, the pencil may be singular), or
    an eigenvalue of the pencil is too ill-conditioned to place.  ``doubtful`` counts the pairs accepted
    although the error radius of one of their eigenvalues exceeds ``eta/4`` (the test cannot resolve
    ``eta`` there), ``spread`` the largest such radius over ``eta``."""

    delta1: float
    delta2: float
    pairs: list[tuple[complex, complex]]
    solvable: bool = True
    doubtful: int = 0
    spread: float = 0.0
    why: str = ""


def gu_pairs(A: np.ndarray, B: np.ndarray, delta1: float, delta2: float, tol: float = GU_TOL) -> GuTest:
    """Gu's test (module docstring): the pairs of points ``eta = 2 (delta1 - delta2)`` apart on one
    horizontal line at which ``delta1`` may be a singular value of ``[A - sI, B]``; none proves ``tau > delta2``.

    ``H0 = [[A, P], [qI, A^T]]`` is ``H(0)`` balanced by a diagonal similarity (``P = c (BB^T/delta1 -
    delta1 I)``, ``q = -delta1/c``, both of norm ``sqrt(delta1 ||BB^T/delta1 - delta1 I||)``); with
    ``E0 = diag(I, -I)``, ``H(y) = H0 - iy E0`` and ``H0 X - X H0 + eta X = iy (E0 X - X E0)`` is, in ``vec``
    form (``vec(KXL) = (L^T (x) K) vec X``), the pencil ``L - iy E`` of order ``4N^2``.  ``E`` is diagonal
    and zero on the blocks ``X11, X22``; an orthogonal ``Q`` with ``Q^T L[:, X11 X22] = [R; 0]`` leaves the
    pencil of order ``2N^2`` ``(Q2^T L[:, X12 X21], Q2^T E[:, X12 X21])`` (QZ), with no inversion: the
    Sylvester operators of the diagonal blocks are far from normal for arms (condition 1e8 at 12 states),
    and eliminating them by solves loses the imaginary eigenvalues.  For each ``y`` found, the real
    eigenvalues of ``H(y)`` ``eta`` apart are the pairs.

    Every decision allows the eigenvalue's own error, not a tolerance in ``eta``: a computed eigenvalue of
    the pencil (of ``H(y)``) moves by at most about ``c eps ||.|| kappa`` (``kappa`` its condition, from its
    left and right eigenvectors; ``c`` = 10 x the order), and of ``H(y)`` also by ``kappa |dy|`` for the error
    ``dy`` of ``y``.  An eigenvalue whose disc of that radius reaches the imaginary segment ``|y| <= ||A|| +
    delta1`` (where every singular value of ``[A - sI, B]`` is at most ``delta1``... the only place a pair can
    lie) counts as imaginary, one whose disc reaches the real axis as real, and two real ones whose distance
    is within the sum of their radii of ``eta`` as a pair: a doubtful eigenvalue is a pair, which can only
    cost a certificate.  ``doubtful`` counts the pairs so accepted only through their radii (``spread`` the
    largest radius of one, relative to ``eta``); an eigenvalue of the pencil so ill-conditioned that its
    ``y`` is unknown (its disc, in the chordal metric, reaches infinity and the segment) makes the test
    undecided (``solvable`` false)."""
    from scipy.linalg import eig, qr  # here, not at import: the QZ and pivoted QR only Gu's test needs (0.2-0.3 s)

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
    Y = float(np.linalg.norm(A, 2)) + delta1  # |s| of any point where delta1 is a singular value
    I2 = np.eye(2 * N)
    L = np.kron(I2, H0) - np.kron(H0.T, I2) + eta * np.eye(4 * N * N)
    ediag = (e[:, None] - e[None, :]).ravel(order="F")  # I (x) E0 - E0 (x) I: e_i - e_j at vec index (i, j)
    zero = ediag == 0  # the blocks X11, X22: no y in their equations
    k = int(zero.sum())
    Q, R, _ = qr(L[:, zero], mode="full", pivoting=True)
    if abs(R[k - 1, k - 1]) < 1e-13 * abs(R[0, 0]):  # the equations of X11, X22 are dependent: the pencil may be singular
        return GuTest(delta1, delta2, [], solvable=False, why="the equations of the diagonal blocks of Gu's pencil are dependent")
    Q2t = Q[:, k:].T  # orthogonal to the equations of X11, X22: deflates the 2N^2 infinite eigenvalues
    Ls = Q2t @ L[:, ~zero] / Y  # the variable nu = iy / Y: the segment that matters is [-i, i]
    Es = Q2t[:, ~zero] * ediag[~zero][None, :]
    order = Ls.shape[0]
    w, vl, vr = eig(Ls, Es, left=True, right=True, homogeneous_eigvals=True)
    al, be = w
    nrm = np.hypot(np.abs(al), np.abs(be))
    al, be = al / nrm, be / nrm
    yLx = np.einsum("ij,ik,kj->j", vl.conj(), Ls, vr)
    yEx = np.einsum("ij,ik,kj->j", vl.conj(), Es, vr)
    scale_le = np.hypot(np.linalg.norm(Ls), np.linalg.norm(Es))
    cols = np.linalg.norm(vl, axis=0) * np.linalg.norm(vr, axis=0)
    kappa = cols * scale_le / np.maximum(np.hypot(np.abs(yLx), np.abs(yEx)), 1e-300)
    chord = 10 * order * EPS * kappa  # first-order chordal radius of each eigenvalue (Stewart and Sun, VI.2)
    finite = np.abs(be) > 0
    nu = np.where(finite, al / np.where(finite, be, 1), np.inf)
    on = 1j * np.clip(np.where(finite, nu.imag, 0), -1, 1)
    d_seg = np.where(finite, np.abs(nu - on) / (np.sqrt(2) * np.sqrt(1 + np.abs(np.where(finite, nu, 0)) ** 2)), 0.0)
    d_inf = np.sqrt(0.5) - np.abs(be)  # chordal distance from the segment, through infinity: at least this
    reach = np.maximum(d_seg, d_inf) <= chord  # the eigenvalue may lie on the segment
    reach |= finite & (np.abs(nu.real) <= tol) & (np.abs(nu.imag) <= 1 + tol)  # and, as before, any within tol of it
    if not np.any(reach):
        return GuTest(delta1, delta2, [])
    rad = chord[reach] * (1 + np.abs(np.where(finite, nu, 0)[reach]) ** 2)  # its radius in nu, when small
    if np.any(~finite[reach]) or np.any(chord[reach] * np.abs(nu[reach]) > 0.25) or np.any(rad > 0.5):
        return GuTest(delta1, delta2, [], solvable=False,
                      why=f"an eigenvalue of Gu's pencil is too ill-conditioned to locate (condition {kappa[reach].max():.1e})")
    ys, dys = np.abs(np.clip(nu[reach].imag, -1, 1)) * Y, rad * Y
    o = np.argsort(ys)
    ys, dys = ys[o], dys[o]
    keep = np.r_[True, np.diff(ys) > 1e-12 * Y]
    pairs: list[tuple[complex, complex]] = []
    doubtful, spread = 0, 0.0
    for y, dy in zip(ys[keep], dys[keep], strict=True):
        H = H0 - 1j * y * E0
        x, ul, ur = eig(H, left=True, right=True)
        kx = np.linalg.norm(ul, axis=0) * np.linalg.norm(ur, axis=0) / np.maximum(np.abs(np.einsum("ij,ij->j", ul.conj(), ur)), 1e-300)
        err = kx * (10 * 2 * N * EPS * np.linalg.norm(H) + dy)
        real = (np.abs(x.imag) <= err) & (np.abs(x.real) <= Y + err)
        xr, er = x.real[real], err[real]
        d = np.abs(xr[None, :] - xr[:, None] - eta)
        ok = d <= er[None, :] + er[:, None]
        np.fill_diagonal(ok, False)  # never pairs x with itself
        for i, j in zip(*np.nonzero(ok), strict=True):
            pairs.append((complex(xr[i], y), complex(xr[j], y)))
            if max(er[i], er[j]) > eta / 4:
                doubtful += 1
                spread = max(spread, float(max(er[i], er[j]) / eta))
    return GuTest(delta1, delta2, pairs, doubtful=doubtful, spread=spread)


SPREAD = 9  # angles of the coarse polar grid over the upper half plane (0 .. pi)
STARTS = 3  # best local minima of the coarse grid added to the starts of the local minimisation
PATTERN = 12  # iterations of the batched compass search over all starts (it only has to find the basin)
LARGE = 12  # past this many states (where Gu's test does not run by default) the local search alternates: _alternate
ALTERNATIONS = 15  # steps of the alternation at most
ALTERNATE_TOL = 1e-10  # a start whose last step lowered its value by less than this (relative) stops


def _starts(ev: np.ndarray, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """The points the local minimisation starts from, and the coarse grid: the eigenvalues of ``A`` (upper
    half plane), their real parts, 0, and a polar grid scaled to the spectrum (radii geometric from a quarter
    of the least nonzero ``|lambda|`` to twice the largest, 4 a decade; :data:`SPREAD` angles)."""
    mags = np.abs(ev)
    mags = mags[mags > 1e-12 * max(scale, 1.0)]
    if mags.size:
        lo, hi = float(mags.min()) / 4, 2 * float(mags.max())
    else:
        lo, hi = 1e-3 * max(scale, 1.0), max(scale, 1.0)
    hi = max(hi, 10 * lo)
    k = min(48, int(np.ceil(4 * np.log10(hi / lo))) + 1)
    r = np.geomspace(lo, hi, k)
    grid = r[:, None] * np.exp(1j * np.linspace(0.0, np.pi, SPREAD))[None, :]
    return np.concatenate([ev, ev.real.astype(complex), [0.0]]), grid


def _distinct(z: np.ndarray) -> np.ndarray:
    """``np.unique(z)`` of complex points, the same array bit for bit (sorted; of equal values, such as ``0.0`` and
    ``-0.0``, the first): numpy 2's ``unique`` imports ``numpy.ma`` on its first call, 15 ms of ``armrank analyze``."""
    z = np.asarray(z).ravel()
    if z.size == 0 or np.isnan(z).any():
        return np.unique(z)
    s = z[np.argsort(z, kind="stable")]
    return s[np.concatenate(([True], s[1:] != s[:-1]))]


def _grid_minima(grid: np.ndarray, f: np.ndarray, k: int) -> np.ndarray:
    """Up to ``k`` nodes of the polar ``grid`` (values ``f``, same shape) below their 4 neighbours, best first."""
    pad = np.pad(f, 1, constant_values=np.inf)
    core = pad[1:-1, 1:-1]
    low = (core <= pad[:-2, 1:-1]) & (core <= pad[2:, 1:-1]) & (core <= pad[1:-1, :-2]) & (core <= pad[1:-1, 2:])
    idx = np.flatnonzero(low.ravel())
    idx = idx[np.argsort(f.ravel()[idx])][:k]
    return grid.ravel()[idx]


def _compass(A: np.ndarray, B: np.ndarray, s: np.ndarray, f: np.ndarray, scale: float,
             iters: int = PATTERN) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """A batched compass search from every point of ``s`` (values ``f``): each iteration evaluates the 4
    neighbours ``s +- h, s +- ih`` of every point at once, moves to the best when it is lower, else halves
    ``h``; the upper half plane is kept (``sigma_min`` is even in ``Im s`` for a real pair).  Returns the
    points, their values, their last steps and the evaluations."""
    h = np.maximum(np.abs(s), max(scale, 1.0) * 1e-3) * 0.05
    count = 0
    steps = np.array([1, -1, 1j, -1j])
    for _ in range(iters):
        cand = s[:, None] + h[:, None] * steps[None, :]
        cand = cand.real + 1j * np.abs(cand.imag)
        fc = sigma_min(A, B, cand.ravel()).reshape(cand.shape)
        count += fc.size
        j = np.argmin(fc, axis=1)
        best = fc[np.arange(s.size), j]
        better = best < f
        s = np.where(better, cand[np.arange(s.size), j], s)
        f = np.where(better, best, f)
        h = np.where(better, h, h / 2)
        if np.all(h < 1e-7 * np.maximum(np.abs(s), max(scale, 1.0))):
            break
    return s, f, h, count


def _alternate(A: np.ndarray, B: np.ndarray, s: np.ndarray, scale: float,
               iters: int = ALTERNATIONS) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Local minimisation of ``f(s, x) = ||x^H [A - sI, B]||`` over complex ``s`` and unit ``x``, from every
    start of ``s`` at once, by alternation.  Every value is an upper bound of ``tau`` (``f(s, x) >=
    sigma_min([A - sI, B])``), and neither step raises it: for a fixed ``x`` the least over ``s`` is the Rayleigh
    quotient ``s = x^H A x``; for a fixed ``s`` one step of inverse iteration ``x <- G^-1 x`` with
    ``G = (A - sI)(A - sI)^H + BB^T`` moves ``x`` towards the left singular vector of ``sigma_min`` and does not
    raise ``x^H G x`` (the moments of a positive measure are log-convex).  The fixed points are the stationary
    points of ``sigma_min(s)``: there ``u^H [I 0] v = 0``, the gradient, exactly when ``s = u^H A u``.  A step
    costs one solve of order ``N`` where the compass search's costs four SVDs of ``N x (N + m)`` (a tenth at 60
    states).  Starts from the left singular vectors at ``s``; returns the points, their values, the last
    relative decrease and the solves (counted as evaluations)."""
    N = A.shape[0]
    base = np.hstack([A, B]).astype(complex)
    eye = np.hstack([np.eye(N), np.zeros((N, B.shape[1]))])
    U, S, _ = np.linalg.svd(base[None, :, :] - s[:, None, None] * eye[None, :, :], full_matrices=False)
    x, f = U[:, :, -1], S[:, -1].copy()
    C = A @ A.T + B @ B.T
    shift = N * EPS * float(np.linalg.norm(C, 2)) * np.eye(N)  # G is singular where the pair is uncontrollable at s
    live = np.ones(s.size, dtype=bool)
    drop = np.ones(s.size)
    count = s.size
    for _ in range(iters):
        k = np.flatnonzero(live)
        if k.size == 0:
            break
        xk = x[k]
        sk = np.sum((xk.conj() @ A) * xk, axis=1)
        low = sk.imag < 0  # (s, x) and (conj s, conj x) give the same value for a real pair: the upper half plane
        sk, xk = np.where(low, sk.conj(), sk), np.where(low[:, None], xk.conj(), xk)
        G = (C + shift)[None] - sk.conj()[:, None, None] * A[None] - sk[:, None, None] * A.T[None] \
            + (np.abs(sk) ** 2)[:, None, None] * np.eye(N)[None]
        y = np.linalg.solve(G, xk[:, :, None])[:, :, 0]
        y /= np.linalg.norm(y, axis=1)[:, None]
        r = y.conj() @ A - sk[:, None] * y.conj()
        fk = np.sqrt(np.sum(np.abs(r) ** 2, axis=1) + np.sum(np.abs(y.conj() @ B) ** 2, axis=1))
        count += k.size
        better = fk < f[k]
        drop[k] = np.where(better, (f[k] - fk) / np.maximum(f[k], 1e-300), 0.0)
        f[k] = np.where(better, fk, f[k])
        s[k] = np.where(better, sk, s[k])
        x[k] = np.where(better[:, None], y, xk)
        live[k] = better & (drop[k] > ALTERNATE_TOL) & (fk > 4 * (N + B.shape[1]) * EPS * (scale + np.abs(sk)))
    return s, f, drop, count


def _upper(A: np.ndarray, B: np.ndarray, ev: np.ndarray, scale: float) -> tuple[complex, float, int]:
    """The upper bound: local minimisation from every start of :func:`_starts` (and, up to :data:`LARGE` states,
    the best local minima of the coarse grid) by the batched compass search (past :data:`LARGE` states, by the
    alternation of :func:`_alternate`), then Nelder-Mead from the best point, and from the next distinct one when
    it is within REL of it."""
    starts, grid = _starts(ev, scale)
    if A.shape[0] > LARGE:
        starts = _distinct(np.round(starts.real, 12) + 1j * np.round(np.abs(starts.imag), 12))
        s, f, _, count = _alternate(A, B, starts.copy(), scale)
        h = 1e-3 * np.maximum(np.abs(s), 1e-3 * max(scale, 1.0))
        return _polished(A, B, s, f, h, scale, count)
    fg = sigma_min(A, B, grid.ravel()).reshape(grid.shape)
    starts = np.concatenate([starts, _grid_minima(grid, fg, STARTS)])
    starts = _distinct(np.round(starts.real, 12) + 1j * np.round(np.abs(starts.imag), 12))
    f0 = sigma_min(A, B, starts)
    count = grid.size + starts.size
    s, f, h, n = _compass(A, B, starts, f0, scale)
    return _polished(A, B, s, f, h, scale, count + n)


def _polished(A: np.ndarray, B: np.ndarray, s: np.ndarray, f: np.ndarray, h: np.ndarray, scale: float,
              count: int) -> tuple[complex, float, int]:
    """Nelder-Mead from the best point of a local search, and from the next distinct one when it is within REL."""
    order = np.argsort(f)
    best_s, upper = complex(s[order[0]]), float(f[order[0]])
    polished: list[complex] = []
    for i in order:
        if len(polished) == 2 or (polished and not upper * (1 + 1e-9) < f[i] <= (1 + REL) * upper):  # nearly as low, not a tie
            break
        if any(abs(s[i] - p) <= 1e-3 * (abs(p) + max(scale, 1.0) * 1e-6) for p in polished):
            continue
        polished.append(complex(s[i]))
        noise = 4 * (A.shape[0] + B.shape[1]) * EPS * (scale + abs(s[i]))
        p, fp, n = _polish(A, B, complex(s[i]), scale, step=max(4 * float(h[i]), 1e-9 * max(abs(s[i]), scale, 1.0)), fatol=noise)
        count += n
        if fp < upper:
            best_s, upper = p, fp
    return best_s, upper, count


def distance(A: np.ndarray, B: np.ndarray, rel: float = REL, budget: int | None = None,
             max_order: int = MAX_ORDER, quick: int = QUICK, clear_above: float | None = None) -> Distance:
    """``tau(A, B)`` for a real pair, bracketed to relative accuracy ``rel`` (module docstring): the branch
    and bound within ``quick`` evaluations, then Gu's test when its eigenproblem's order ``2N^2`` is at most
    ``max_order``, else the branch and bound within ``budget`` (default :func:`default_budget`) evaluations.

    ``clear_above``: the verdict of full rank is clear when the upper bound is above this (module
    :mod:`~armrank.core.linear.clear`; None: never); where it is and the short branch and bound has not closed
    the bracket, neither Gu's test (when its order ``2N^2`` is above :data:`GU_CHEAP`) nor the long branch and
    bound runs, and the bracket is reported uncertified, with its valid lower bound and the reason.

    The last few pairs are remembered by their bytes: an analysis asks for the same pair more than
    once (the techniques that agree with the reference share ``(A0, B0)``, and all share ``(A0, D0)``)."""
    A, B = np.asarray(A, float), np.asarray(B, float)
    return _remembered(A.tobytes(), A.shape, B.tobytes(), B.shape, rel, budget, max_order, quick, clear_above)


@lru_cache(maxsize=32)
def _remembered(a: bytes, a_shape: tuple[int, ...], b: bytes, b_shape: tuple[int, ...], rel: float,
                budget: int | None, max_order: int, quick: int, clear_above: float | None = None) -> Distance:
    return _distance(np.frombuffer(a).reshape(a_shape), np.frombuffer(b).reshape(b_shape), rel, budget, max_order,
                     quick, clear_above)


def _distance(A: np.ndarray, B: np.ndarray, rel: float, budget: int | None, max_order: int,
              quick: int = QUICK, clear_above: float | None = None) -> Distance:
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

    best_s, upper, count = _upper(A, B, ev, scale)
    if upper <= roundoff(best_s):
        return _result(best_s, upper, 0.0, scale, True, rel, count, METHOD_GU)
    if max_order < 2 * N * N:
        why = f"Gu's eigenproblem has order 2N^2 = {2 * N * N} > {max_order}, too costly here; "
        return _branch_and_bound(A, B, best_s, upper, count, rel, budget, scale, roundoff, why)
    if quick > 0:
        short = _branch_and_bound(A, B, best_s, upper, count, rel, count + quick, scale, roundoff, "")
        if short.certified:
            return short
        if clear_above is not None and 2 * N * N > GU_CHEAP and short.upper > clear_above:  # a clear verdict
            return replace(short, reason=_clear_reason(short, clear_above, N))
        count = short.evaluations
        if short.upper < upper:  # Gu's test starts from the lower of the two upper bounds (s as reported, to 6 digits)
            best_s, upper = complex(*short.s), short.upper

    tests = 0
    last: GuTest | None = None
    while tests < GU_TESTS:
        r = roundoff(best_s)
        t = last = gu_pairs(A, B, upper / (1 + rel / 2), min(upper / (1 + rel) + r, upper / (1 + 3 * rel / 4)))
        tests += 1
        if not t.solvable:
            return _branch_and_bound(A, B, best_s, upper, count, rel, budget, scale, roundoff,
                                     f"Gu's test cannot decide ({t.why}); ", tests)
        if not t.pairs:
            lower = max(0.0, t.delta2 - r)
            return _result(best_s, upper, lower, scale, upper <= (1 + rel) * lower * (1 + 1e-12), rel, count, METHOD_GU,
                           "the round-off of sigma_min is above the accuracy asked", tests)
        improved = False
        z = np.array([z0 for z1, z2 in t.pairs for z0 in (z1, (z1 + z2) / 2, z2)])
        z = _distinct(z.real + 1j * np.abs(z.imag))
        fz = sigma_min(A, B, z)
        count += z.size
        for i in np.argsort(fz)[:PAIR_STARTS]:  # the lowest points of the pairs restart the local minimisation
            s, fs, n = _polish(A, B, complex(z[i]), scale, step=max(t.delta1 - t.delta2, 1e-9 * max(abs(z[i]), 1.0)))
            count += n
            if fs < upper * (1 - 1e-6):
                best_s, upper, improved = s, fs, True
        if upper <= roundoff(best_s):
            return _result(best_s, upper, 0.0, scale, True, rel, count, METHOD_GU, tests=tests)
        if not improved:
            break
    lower, delta2 = 0.0, upper / 2
    hopeless = last is not None and last.doubtful > 0 and last.spread * 2 * (last.delta1 - last.delta2) > upper
    while not hopeless and tests < GU_TESTS + 3 and delta2 > roundoff(best_s):  # a smaller delta2 the test certifies: upper/2, /8, /32
        t = gu_pairs(A, B, upper / (1 + rel / 2), delta2)
        tests += 1
        if t.solvable and not t.pairs:
            lower = delta2 - roundoff(best_s)
            break
        last = t
        if not t.solvable or t.spread > 1:  # the test cannot resolve even this eta: a smaller delta2 will not help
            break
        delta2 /= 4
    if last is not None and (not last.solvable or last.doubtful):  # the branch and bound's lower bound, valid if loose
        why = ("Gu's test cannot decide (" + (last.why if not last.solvable else
               f"the computed eigenvalues of H(y) may be off by up to {last.spread:.2g} x eta = 2 (delta1 - delta2), their "
               f"condition times eps ||H||, so that 'no pair' would prove nothing") + "); ")
        bb = _branch_and_bound(A, B, best_s, upper, count, rel, budget, scale, roundoff, why, tests)
        if bb.certified or (bb.lower or 0.0) >= lower:
            return bb
    if last is not None and not last.solvable:
        why = f"after {tests} tests Gu's test cannot decide: {last.why}"
    elif last is not None and last.doubtful:
        why = (f"after {tests} tests Gu's test cannot decide: the computed eigenvalues of H(y) may be off by up to "
               f"{last.spread:.2g} x eta = 2 (delta1 - delta2) (their condition times eps ||H||), so 'no pair' would prove "
               f"nothing and a pair found may be spurious")
    else:
        why = (f"after {tests} tests Gu's test still finds points on one line where delta1 = upper/(1 + {rel / 2:g}) is a "
               f"singular value, and local minimisation from them no longer lowers the upper bound")
    return _result(best_s, upper, max(0.0, lower), scale, upper <= (1 + rel) * lower, rel, count, METHOD_GU, why, tests)


def _clear_reason(short: Distance, clear_above: float, N: int) -> str:
    """Why the bracket of a clear verdict is left uncertified (:func:`distance`'s ``clear_above``)."""
    return (f"the verdict is clear (upper bound {short.upper:.3g} above {clear_above:.3g}, {CLEAR_WORDS}), so Gu's "
            f"test (an eigenproblem of order 2N^2 = {2 * N * N}) did not run; the short branch and bound's "
            f"{short.evaluations} evaluations do not close the bracket")


def _branch_and_bound(A: np.ndarray, B: np.ndarray, best_s: complex, upper: float, count: int, rel: float,
                      budget: int, scale: float, roundoff: Callable[[complex], float], why: str,
                      tests: int = 0) -> Distance:
    """The fallback lower bound: a Lipschitz branch and bound over a box holding the field of values
    (module docstring), within ``budget`` evaluations of ``sigma_min``; ``why`` says why Gu's test did not run.
    ``best_s`` is a local minimiser already (polished); a cell's centre below it is polished in turn.  When the
    local search has spent the budget (30 links: 600-800 evaluations against 500), one round of cells is left:
    if the cell holding ``best_s`` bounds nothing above 0, the round's lower bound is 0 whatever the others say,
    and they are not evaluated (4 of the 30-link chain's 6 pairs; they could only have lowered the uncertified
    upper bound, which the local search settled)."""
    pad = roundoff(0.0)  # the box's edges are eigenvalues computed to within about eps ||A||: widened by that
    x0, x1 = np.linalg.eigvalsh((A + A.T) / 2)[[0, -1]]
    x0, x1 = x0 - pad, x1 + pad
    y1 = max(float(np.linalg.eigvalsh((A - A.T) / 2j)[-1]), 0.0) + pad
    wx, wy = max(x1 - x0, 0.0), y1
    h = max(wx, wy, roundoff(best_s)) / 16
    nx, ny = max(1, int(np.ceil(wx / h))), max(1, int(np.ceil(wy / h)))
    hx, hy = wx / nx / 2, wy / ny / 2
    cx = x0 + hx * (2 * np.arange(nx) + 1)
    cy = hy * (2 * np.arange(ny) + 1)
    centres = (cx[:, None] + 1j * cy[None, :]).ravel()
    if count >= budget:  # one round only: when the cell holding best_s bounds nothing above 0, neither can the round
        c0 = complex(x0 + hx * (2 * min(nx - 1, max(0, int((best_s.real - x0) // (2 * hx)) if hx else 0)) + 1),
                     hy * (2 * min(ny - 1, max(0, int(best_s.imag // (2 * hy)) if hy else 0)) + 1))
        f0 = float(sigma_min(A, B, np.array([c0]))[0])
        if f0 - np.hypot(hx, hy) - 4 * (A.shape[0] + B.shape[1]) * EPS * (scale + abs(c0)) <= 0:
            return _result(best_s, upper, 0.0, scale, False, rel, count + 1, METHOD_BB,
                           why + f"the branch and bound's {budget} evaluations do not close the bracket", tests)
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
            return _result(best_s, upper, 0.0, scale, True, rel, count, METHOD_BB, tests=tests)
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
            top = upper - roundoff(best_s)  # the computed upper bound may sit above tau by its round-off
            lower = max(0.0, float(min(dropped, top))) if done else max(0.0, min(lower, top))
            ok = upper <= (1 + rel) * lower
            return _result(best_s, upper, lower, scale, ok, rel, count, METHOD_BB,
                           "" if ok else why + f"the branch and bound's {budget} evaluations do not close the bracket", tests)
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


def _polish(A: np.ndarray, B: np.ndarray, s0: complex, scale: float, step: float | None = None,
            fatol: float | None = None) -> tuple[complex, float, int]:
    """A local minimum of ``sigma_min`` from ``s0`` (Nelder-Mead over ``(re, im)``): an upper bound.  The
    first simplex is ``step`` wide, by default 1% of ``|s0|`` (at least ``1e-5 max(scale, 1)``): a step of
    the size of ``||[A B]||`` jumps out of the basins of a badly scaled pair (1 wide against 2e5).  ``fatol``: the
    values' agreement that stops it with the simplex's size (default 1e-16; from :func:`_polished`, the round-off
    of ``sigma_min``, below which its values are noise and the last evaluations only shrank the simplex)."""
    if step is None:
        step = max(abs(s0), 1e-3 * max(scale, 1.0)) * 1e-2
    base = np.hstack([A, B]).astype(complex)
    eye = np.hstack([np.eye(A.shape[0]), np.zeros(B.shape)])

    def fun(p: np.ndarray) -> float:  # sigma_min(A, B, [s]) for one s, without its batching
        M = base - (p[0] + 1j * abs(p[1])) * eye
        if _SVD_VALUES is not None:
            s = _SVD_VALUES(M, signature="D->d")[-1]
            if s == s:  # else (no convergence: NaN) numpy's own call below raises LinAlgError
                return float(s)
        return float(np.linalg.svd(M, compute_uv=False)[-1])

    simplex = np.array([[s0.real, s0.imag], [s0.real + step, s0.imag], [s0.real, s0.imag + step]])
    r = nelder_mead(fun, simplex, xatol=1e-12 * max(scale, 1.0), fatol=1e-16 if fatol is None else fatol, maxfev=200)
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
