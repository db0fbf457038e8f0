"""Batched evaluation of sweep points: the techniques and their margins on stacked arrays of points.

A group of grid points that share one model (same parameter values) is evaluated at once: the model
at every point (:meth:`~armrank.core.model.protocol.ArmDynamics.eval_batch`), the techniques'
blocks ``A21, A22, Bq`` (the same formulas as the pointwise techniques, on stacked arrays), ``A0, B0,
D0`` (eqs. 5, 15, 19), the Kalman matrices (eqs. 6-7) and their singular values, and the PBH margins,
all with stacked ``numpy.linalg``, for the rank tests asked for only.  A verdict is decided in batch where the
Kalman matrix's smallest singular value makes full rank clear (:mod:`~armrank.core.sweep.escalate`); only at the
other points (a rank that may be lost, a margin near the tolerance) does SLICOT's ``AB01ND`` staircase run, point
by point (the margins of its blocks are stacked again); with ``escalate=False`` it runs at every point, as in
the pointwise test.  A point where the stacked path does not
apply as is (a singular or ill-conditioned ``W``, a zero ``W_ii``, non-finite numbers, the staircase's
own error) is marked and left to the pointwise technique, so the two paths give the same verdicts and
margins.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from armrank.core.errors import ComputationError
from armrank.core.linear.common import COND_SINGULAR
from armrank.core.linear.linear import linear_blocks
from armrank.core.linear.linearization import linearization_blocks
from armrank.core.linear.modified_linear import modified_linear_blocks
from armrank.core.linear.rank import EPS, RESOLVABLE, cluster_means
from armrank.core.linear.reference import reference_blocks
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics
from armrank.core.model.stacked import StackedDynamics
from armrank.core.sweep.roundoff import kalman_error, pbh_error, staircase_error, to_quanta

BlockFn = Callable[[StackedDynamics, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
BLOCKS: dict[str, BlockFn] = {"reference": reference_blocks, "linearization": linearization_blocks, "linear": linear_blocks,
                              "modified_linear": modified_linear_blocks}


@dataclass(frozen=True)
class StackedTest:
    """One rank test at N points: the Kalman ``sigma_min``, the PBH margin (NaN where the stacked path cannot give
    the pointwise number; those points go pointwise), the rank and, where the staircase ran (``ran``), its margin;
    ``ok`` is False where the pointwise test must run (the staircase's own error cases)."""

    sigma_min: np.ndarray  # (N,)
    pbh: np.ndarray  # (N,)
    rank: np.ndarray  # (N,) int: the staircase's controllable dimension, or 2n where the Kalman bound made it clear
    staircase: np.ndarray  # (N,) the staircase's margin (NaN where it did not run)
    ran: np.ndarray  # (N,) bool: the staircase ran (else the full rank was clear, :mod:`~armrank.core.sweep.escalate`)
    ok: np.ndarray  # (N,) bool


def batchable(tid: str, model: ArmDynamics) -> bool:
    """Whether technique ``tid`` has a stacked form for this model (``linear``: all-rotational arms only)."""
    return tid in BLOCKS and (tid != "linear" or model.all_rotational)


COND_CLEAR = 1e-3 * COND_SINGULAR
"""A bound of ``cond_2(W)`` at most this says ``W`` is usable without computing the condition number itself."""


def usable_inertia(st: StackedDynamics) -> np.ndarray:
    """Points whose ``W`` is finite and below :data:`COND_SINGULAR` (the others raise in the technique).

    ``cond_2(W) = s_1 / s_n <= |W|_F^n / |det W|`` (the singular values multiply to ``|det W|``, each at most
    ``|W|_F``), a norm and an LU per point; where that bound is at most :data:`COND_CLEAR`, three orders of magnitude
    below the limit (far beyond the rounding of either side), ``W`` is usable, and ``numpy.linalg.cond`` (an SVD per
    point, 1.4 us of the 2R sweep's point) runs only at the other points: the same answer, point for point."""
    ok = np.all(np.isfinite(st.W), axis=(1, 2))
    c = np.full(ok.shape, np.inf)
    if ok.any():
        W = st.W[ok]
        with np.errstate(all="ignore"):
            bound = np.linalg.norm(W, "fro", axis=(1, 2)) ** W.shape[1] / np.abs(np.linalg.det(W))
        clear = np.isfinite(bound) & (bound <= COND_CLEAR)
        cw = np.zeros(len(W))  # where clear: below the limit (the value is only compared with it)
        if not clear.all():
            cw[~clear] = np.linalg.cond(W[~clear])
        c[ok] = cw
    return ok & np.isfinite(c) & (c <= COND_SINGULAR)


def output_stack(st: StackedDynamics, io: IO, n: int) -> np.ndarray:
    """``D0`` at every point (N, p, 2n), the rows of :func:`~armrank.core.linear.common.output_matrix`."""
    N = st.W.shape[0]
    rows: list[np.ndarray] = []
    for s in io.sensed:
        if s == "ee":
            if st.J is None:
                raise ComputationError("the model has no end-effector kinematics")
            rows.append(np.concatenate([st.J, np.zeros_like(st.J)], axis=2))
        else:
            e = np.zeros((N, 1, 2 * n))
            e[:, 0, (n + int(s[2:]) - 1) if s.startswith("dq") else int(s[1:]) - 1] = 1.0
            rows.append(e)
    return np.concatenate(rows, axis=1) if rows else np.zeros((N, 0, 2 * n))


def clean_stack(M: np.ndarray) -> np.ndarray:
    """:func:`~armrank.core.linear.common.clean` of each matrix of a stack (its own scale)."""
    M = np.array(M, dtype=float)
    if M.size == 0:
        return M + 0.0
    scale = np.maximum(1.0, np.abs(M).max(axis=(1, 2)))[:, None, None]
    M[np.abs(M) < 1e-13 * scale] = 0.0
    return M + 0.0


def assemble_stack(A21: np.ndarray, A22: np.ndarray, Bq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``A0 = [[0, I], [A21, A22]]`` and ``B0 = [0; Bq]`` at every point, blocks cleaned as pointwise."""
    N, n, m = Bq.shape
    A0 = np.zeros((N, 2 * n, 2 * n))
    A0[:, :n, n:] = np.eye(n)
    A0[:, n:, :n] = clean_stack(A21)
    A0[:, n:, n:] = clean_stack(A22)
    B0 = np.zeros((N, 2 * n, m))
    B0[:, n:] = clean_stack(Bq)
    return A0, B0


def kalman_matrix(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``[B AB ... A^(N-1) B]`` (eq. 6) of every pair of a stack."""
    blocks = [B]
    for _ in range(A.shape[1] - 1):
        blocks.append(A @ blocks[-1])
    return np.concatenate(blocks, axis=2)


def stacked_test(A: np.ndarray, B: np.ndarray, observe: bool, escalate: bool = True) -> StackedTest:
    """The Kalman ``sigma_min``, the PBH margin and the verdict of ``(A, B)`` at every point.

    For observability ``(A, B)`` is the dual pair ``(A0^T, D0^T)``, as the pointwise rank test takes it,
    and the Kalman matrix is ``O0``, the transpose of the dual's.  The PBH margin is
    :func:`~armrank.core.linear.rank.pbh`'s: ``sigma_min([lambda I - A, B])`` at the eigenvalue with the
    smallest ratio to its tolerance ``max(shape) eps |.|_2``.  The verdict: with ``escalate``, full rank where
    the Kalman bound makes it clear (:func:`~armrank.core.sweep.escalate.kalman_clear`) and SLICOT's staircase
    at the other points only; without, the staircase at every point (as the pointwise test)."""
    from armrank.core.sweep.escalate import kalman_clear

    P, N, m = B.shape
    with np.errstate(over="ignore", invalid="ignore"):
        K = kalman_matrix(A, B)
        if observe:
            K = np.swapaxes(K, 1, 2)
        finite = np.all(np.isfinite(K), axis=(1, 2))
        sv = np.full((P, min(K.shape[1:])), np.nan)
        if finite.any():
            sv[finite] = np.linalg.svd(K[finite], compute_uv=False)
    sigma = sv[:, N - 1] if sv.shape[1] >= N else np.zeros(P)
    pbh = np.where(finite, pbh_margins(A, B), np.nan)
    clear = kalman_clear(A, B, sigma, sv[:, 0] if sv.shape[1] else np.zeros(P)) if escalate else np.zeros(P, dtype=bool)
    rank, stair, ran, ok = np.full(P, N, dtype=int), np.full(P, np.nan), ~clear, clear.copy()
    rows = np.flatnonzero(ran)
    if rows.size:
        dim, margin, sok = staircase_stack(A[rows], B[rows])
        rank[rows], stair[rows], ok[rows] = dim, margin, sok
    # the recorded margins to the digits their method determines (:mod:`~armrank.core.sweep.roundoff`), after the
    # decisions above, which read the unrounded numbers
    smax = sv[:, 0] if sv.shape[1] else np.zeros(P)
    sigma = to_quanta(sigma, kalman_error(smax, K.shape[1:]))
    pbh = to_quanta(pbh, pbh_error(A, B, False))
    stair = to_quanta(stair, staircase_error(A, B))
    return StackedTest(sigma, pbh, rank, stair, ran, ok)


SHORTCUTS = True  # the PBH margin's shortcuts where A0 has zero diagonal blocks (see pbh_margins); False: the general path
SEPARATED = 10.0  # the shortcuts only where every two eigenvalues are SEPARATED eps^(1/4) max(1, |A|_2) apart (a
# 4-fold zero's computed eigenvalues spread by eps^(1/4) |A|: there the margin's digits depend on the eigensolver)


def pbh_margins(A: np.ndarray, B: np.ndarray, shortcuts: bool | None = None) -> np.ndarray:
    """:func:`~armrank.core.linear.rank.pbh`'s margin at every point (NaN where ``A`` or ``B`` is not finite).

    The eigenvalues tested are :func:`~armrank.core.linear.rank.distinct_eigenvalues`': all of them, snapped to
    the axes within the cluster radius ``sqrt(eps) max(1, |A|_2)``, where none lie within that radius of each
    other; the pointwise clustering itself at the points where some do (a defective double zero where a link
    is horizontal), padded with repeats of its first eigenvalue (a repeat does not change the minimum).

    With ``shortcuts`` (default :data:`SHORTCUTS`), at the points where ``A = [[0, A12], [A21, 0]]`` (a linearization
    at rest without friction, ``A22 = 0``, or its dual) and ``B`` has one zero block row (``T B = +-B`` for ``T = diag(I,
    -I)``) and no two eigenvalues are close (:data:`SEPARATED`), :func:`_pbh_symmetric` computes the
    same margin with less work; the values differ in their last bits, below the digits the grid file writes
    (:mod:`~armrank.core.sweep.roundoff`), but for a value on a rounding boundary."""
    P, N, m = B.shape
    out = np.full(P, np.nan)
    ok = np.all(np.isfinite(A), axis=(1, 2)) & np.all(np.isfinite(B), axis=(1, 2))
    if not ok.any() or N == 0:
        return out
    fast = np.zeros(P, dtype=bool)
    if (SHORTCUTS if shortcuts is None else shortcuts) and N % 2 == 0:
        n = N // 2
        fast = (ok & ~A[:, :n, :n].any(axis=(1, 2)) & ~A[:, n:, n:].any(axis=(1, 2))
                & (~B[:, :n, :].any(axis=(1, 2)) | ~B[:, n:, :].any(axis=(1, 2))))
    slow = ok & ~fast
    if slow.any():
        out[slow] = _pbh_general(A[slow], B[slow])
    if fast.any():
        rows = np.flatnonzero(fast)
        margin, near = _pbh_symmetric(A[rows], B[rows])
        out[rows] = margin
        if near.any():  # two eigenvalues within SEPARATED eps^(1/4) |A|_2 (a nearly defective zero): the general path
            out[rows[near]] = _pbh_general(A[rows[near]], B[rows[near]])
    return out


def _pbh_general(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """:func:`pbh_margins` at points with finite ``A``, ``B`` (N > 0): ``eigvals`` of ``A``, a complex SVD per tested one."""
    P, N, m = B.shape
    ev = np.sort(np.linalg.eigvals(A), axis=1)  # complex sort: by real, then imaginary part, as distinct_eigenvalues
    mu, tested, _ = _shifts(A, ev, _radius(A))
    r, k = np.nonzero(tested)
    M = np.concatenate([mu[r, k][:, None, None] * np.eye(N) - A[r], B[r].astype(complex)], axis=2)
    sv = np.linalg.svd(M, compute_uv=False)  # (tested pairs, N)
    return _smallest(sv, r, k, mu.shape, m)


def _pbh_symmetric(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`pbh_margins` where ``A = [[0, A12], [A21, 0]]`` and ``T B = +-B`` (``T = diag(I, -I)``), three shortcuts:

    - the eigenvalues of ``A`` are ``+-sqrt`` of those of the ``n x n`` product ``A12 A21`` (``A^2 = diag(A12 A21,
      A21 A12)``), an ``n x n`` eigenproblem in place of the ``2n x 2n`` one;
    - ``T A T = -A``, so ``T [lambda I - A, B] diag(T, +-I) = -[-lambda I - A, B]``: the shifts ``lambda`` and
      ``-lambda`` have the same singular values, and of a real pair only ``+lambda`` is computed (not at the points the
      pointwise clustering decides, whose shifts need not come in pairs);
    - at a real shift the matrix is real: a real SVD."""
    P, N, m = B.shape
    n = N // 2
    s = np.sqrt(np.linalg.eigvals(A[:, :n, n:] @ A[:, n:, :n]).astype(complex))
    ev = np.sort(np.concatenate([s, -s], axis=1), axis=1)
    # |A|_2 = max(|A12|_2, |A21|_2): A^T A = diag(A21^T A21, A12^T A12), two n x n symmetric eigenproblems
    A12, A21 = A[:, :n, n:], A[:, n:, :n]
    sq = np.maximum(np.linalg.eigvalsh(np.swapaxes(A12, 1, 2) @ A12)[:, -1], np.linalg.eigvalsh(np.swapaxes(A21, 1, 2) @ A21)[:, -1])
    radius = (np.sqrt(EPS) * np.maximum(1.0, np.sqrt(np.maximum(sq, 0.0))))[:, None]
    mu, tested, clustered = _shifts(A, ev, radius)
    # where two eigenvalues are close (a nearly defective zero: the computed ones spread by up to eps^(1/4) |A|, and
    # sqrt turns the product's round-off into sqrt(eps)), the two eigenproblems' shifts differ by more than round-off,
    # and so do the margins at them: those points are handed back (``near``) and take the general path
    near = clustered | (_gaps(ev) <= SEPARATED * EPS ** -0.25 * radius[:, 0])  # SEPARATED eps^(1/4) max(1, |A|_2)
    tested &= ~((mu.imag == 0) & (mu.real < 0))
    r, k = np.nonzero(tested)
    sv = np.empty((len(r), N))
    lam = mu[r, k]
    real = lam.imag == 0
    eye = np.eye(N)
    if real.any():
        M = np.concatenate([lam[real].real[:, None, None] * eye - A[r[real]], B[r[real]]], axis=2)
        sv[real] = np.linalg.svd(M, compute_uv=False)
    if (~real).any():
        M = np.concatenate([lam[~real][:, None, None] * eye - A[r[~real]], B[r[~real]].astype(complex)], axis=2)
        sv[~real] = np.linalg.svd(M, compute_uv=False)
    return _smallest(sv, r, k, mu.shape, m), near


def _radius(A: np.ndarray) -> np.ndarray:
    """The cluster radius ``sqrt(eps) max(1, |A|_2)`` of each point, as a column."""
    # |A|_2 from the symmetric eigenproblem of A^T A (half an SVD's cost; the same norm to a few ulps)
    norm2 = np.sqrt(np.maximum(np.linalg.eigvalsh(np.swapaxes(A, 1, 2) @ A)[:, -1], 0.0))
    return (np.sqrt(EPS) * np.maximum(1.0, norm2))[:, None]


def _gaps(ev: np.ndarray) -> np.ndarray:
    """The smallest distance between two eigenvalues of each point."""
    N = ev.shape[1]
    return (np.abs(ev[:, :, None] - ev[:, None, :]) + np.diag(np.full(N, np.inf))[None]).min(axis=(1, 2))


def _shifts(A: np.ndarray, ev: np.ndarray, radius: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The shifts ``mu`` tested at each point (from its sorted eigenvalues ``ev`` and cluster radius ``radius``, a
    column), which are tested, and which points the pointwise clustering decided."""
    P, N, _ = A.shape
    gap = np.abs(ev[:, :, None] - ev[:, None, :]) + np.diag(np.full(N, np.inf))[None]
    mu = np.where(np.abs(ev.imag) <= radius, ev.real + 0j, ev)
    mu = np.where(np.abs(mu.real) <= radius, 1j * mu.imag, mu)
    # below the real axis: the conjugate of an eigenvalue above it, whose matrix is the conjugate (the same
    # singular values, bit for bit), so it is not computed twice; the clustered rows keep all theirs
    tested = mu.imag >= 0
    clustered = (gap <= radius[:, :, None]).any(axis=(1, 2))
    for p in np.flatnonzero(clustered):
        lams = cluster_means(ev[p].tolist(), float(radius[p, 0]))
        mu[p] = lams + [lams[0]] * (N - len(lams))
        tested[p] = True
    return mu, tested, clustered


def _smallest(sv: np.ndarray, r: np.ndarray, k: np.ndarray, shape: tuple[int, ...], m: int) -> np.ndarray:
    """Per point, ``sigma_min`` at the tested shift with the smallest ratio to its tolerance ``max(N, N + m) eps sigma_max``."""
    N = sv.shape[1]
    tol = max(N, N + m) * EPS * np.maximum(sv.max(axis=1), EPS)
    ratio, smin = np.full(shape, np.inf), np.zeros(shape)
    ratio[r, k], smin[r, k] = sv[:, N - 1] / tol, sv[:, N - 1]
    return smin[np.arange(shape[0]), np.argmin(ratio, axis=1)]


def staircase_stack(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`~armrank.core.linear.rank.staircase`'s ``dim`` and ``margin`` at every point: SLICOT ``AB01ND`` point by
    point (it decides), the margins (smallest singular value of the full-row-rank blocks ``B1, A21, ...`` of
    ``Z^T A Z``, ``Z^T B``) stacked over the points with the same block sizes.  ``ok`` is False where the
    pointwise function must run (its error at an unresolvable tolerance, ``B = 0``)."""
    from slycot import ab01nd

    P, N, m = B.shape
    dim, margin, ok = np.zeros(P, dtype=int), np.zeros(P), np.zeros(P, dtype=bool)
    normA = np.linalg.norm(A, "fro", axis=(1, 2))
    normB = np.linalg.norm(B, "fro", axis=(1, 2)) if m else np.zeros(P)
    tol = N * N * EPS * np.maximum(np.maximum(normA, normB), EPS)
    groups: dict[tuple[int, ...], list[tuple[int, np.ndarray]]] = {}
    for p in np.flatnonzero((tol < RESOLVABLE) & (normB > 0.0)):
        _, _, ncont, indcon, nblk, Z, _ = ab01nd(N, m, np.array(A[p], float, order="F"), np.array(B[p], float, order="F"),
                                                 jobz="I", tol=N * N * EPS)
        dim[p], ok[p] = int(ncont), True
        groups.setdefault(tuple(nblk[:indcon].tolist()), []).append((int(p), Z))
    for blocks, members in groups.items():
        rows = np.array([p for p, _ in members])
        if not blocks:
            continue
        Z = np.stack([z for _, z in members])
        Zt = np.swapaxes(Z, 1, 2)
        T, TB = Zt @ A[rows] @ Z, Zt @ B[rows]
        mins = [np.linalg.svd(TB[:, : blocks[0], :], compute_uv=False).min(axis=1)]
        start = 0
        for k in range(1, len(blocks)):
            r0, r1 = start + blocks[k - 1], start + blocks[k - 1] + blocks[k]
            mins.append(np.linalg.svd(T[:, r0:r1, start : start + blocks[k - 1]], compute_uv=False).min(axis=1))
            start += blocks[k - 1]
        margin[rows] = np.min(mins, axis=0)
    return dim, margin, ok


@dataclass(frozen=True)
class StackedTechnique:
    """One technique at N points: ``A0, B0, D0`` and the stacked tests asked for (None: not asked);
    ``pointwise[p]`` marks the points the stacked path leaves to the pointwise technique."""

    A0: np.ndarray
    B0: np.ndarray
    D0: np.ndarray
    ctrb: StackedTest | None
    obsv: StackedTest | None
    pointwise: np.ndarray  # (N,) bool


def stacked_technique(tid: str, model: ArmDynamics, st: StackedDynamics, U: np.ndarray, D0: np.ndarray,
                      io: IO, usable: np.ndarray, tests: tuple[str, ...] = ("controllability", "observability"),
                      escalate: bool = True) -> StackedTechnique:
    """Technique ``tid`` (one of :data:`BLOCKS`) at every point of the stack: the rank ``tests`` asked for only
    (a sweep of ``--metric controllability`` computes no observability test), each decided in batch where the
    Kalman bound makes full rank clear and by the staircase elsewhere (``escalate``; else everywhere)."""
    S = io.input_map(model)
    usable = usable.copy()
    if S.shape[1] == 0 or D0.shape[1] == 0:  # no motor or no output: the pointwise rank tests' own empty cases
        usable[:] = False
    if tid == "linearization":
        usable &= np.all(np.einsum("pii->pi", st.W) != 0, axis=1)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        A21, A22, Bq = BLOCKS[tid](st, U, S)
    finite = (np.all(np.isfinite(A21), axis=(1, 2)) & np.all(np.isfinite(A22), axis=(1, 2))
              & np.all(np.isfinite(Bq), axis=(1, 2)) & np.all(np.isfinite(D0), axis=(1, 2)))
    usable &= finite
    A0, B0 = assemble_stack(np.where(usable[:, None, None], A21, 0.0), np.where(usable[:, None, None], A22, 0.0),
                            np.where(usable[:, None, None], Bq, 0.0))
    pointwise = ~usable
    ctrb = obsv = None
    if "controllability" in tests:
        ctrb = stacked_test(A0, B0, False, escalate)
        pointwise |= np.isnan(ctrb.pbh) | np.isnan(ctrb.sigma_min) | ~ctrb.ok
    if "observability" in tests:
        obsv = stacked_test(np.swapaxes(A0, 1, 2), np.swapaxes(D0, 1, 2), True, escalate)
        pointwise |= np.isnan(obsv.pbh) | np.isnan(obsv.sigma_min) | ~obsv.ok
    return StackedTechnique(A0, B0, D0, ctrb, obsv, pointwise)
