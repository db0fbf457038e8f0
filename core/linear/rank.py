"""Rank tests of controllability and observability (eqs. 6-7, 16-17, 27-28), decided robustly.

(Over 500 lines, one concept: the three tests, the decision rule over them and its extended-precision and
input-precision steps read as one argument; their records are the typed ones of :mod:`~armrank.core.linear.details`.)

Three tests are computed for every ``(A0, B0, D0)``:

- ``kalman_svd``: the rank of the Kalman matrix ``C0 = [B0 A0B0 ... A0^(2n-1)B0]`` (eq. 6) or
  ``O0`` (eq. 7) from its singular values with numpy's default tolerance
  ``sigma_max * max(shape) * eps``, as the paper's rank condition reads.  Reported, never the
  verdict: the Kalman matrix of a chain of modest length is numerically rank-deficient long before
  the system is.
- ``staircase``: the orthogonal controllability staircase of SLICOT ``AB01ND`` (what MATLAB's
  ``ctrbf`` does); for observability the same on the dual pair ``(A0^T, D0^T)``.  It gives the
  dimension of the controllable (observable) subspace and, from the trailing block, the
  uncontrollable (unobservable) modes.  **This decides** ``rank`` and ``full``.
- ``pbh``: the Popov-Belevitch-Hautus test, ``rank [lambda I - A0, B0] = 2n`` (and
  ``[lambda I - A0; D0]``) at every distinct eigenvalue of ``A0``; the eigenvalues where it fails
  are the uncontrollable (unobservable) modes.  A second, independent verdict.

A disagreement between any two tests becomes a warning with the numbers, and so does a staircase
decision within ``UNSURE`` of its tolerance; either sends the verdict to extended precision
(:func:`decide`), except a Kalman rank below a full verdict that is *clear* (module
:mod:`~armrank.core.linear.clear`: PBH agrees and the decisive number is far above what the inputs' 16 digits
move), the Kalman matrix's own numerical rank loss, which 50 digits would only confirm: ``details.decision``
says ``float64 staircase``, ``confirmed at 50 digits``, ``decided at 50 digits`` or ``undecided``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from armrank.core.errors import ComputationError
from armrank.core.linear.certify import DIGITS, Certificate, certify
from armrank.core.linear.clear import is_clear, threshold
from armrank.core.linear.details import (
    Extended,
    ExtendedRun,
    InputPrecision,
    KalmanTest,
    MovedMode,
    Pbh,
    PbhMode,
    PriorVerdict,
    RankDetails,
    StaircaseTest,
)
from armrank.core.linear.distance import NEAR, distance, nearest_text
from armrank.core.linear.modes import distinct_modes, moved_states
from armrank.core.linear.options import DEFAULT, RankOptions
from armrank.core.linear.result import RankTest

SMALL_GAP = 1e3  # a rank decided with a margin ratio below this is flagged
EPS = float(np.finfo(float).eps)
DECIDER = "staircase"
RESOLVABLE = 1e-2  # a staircase tolerance at or above this cannot see the unit blocks of A0 (see staircase)
UNSURE = 1e3  # a staircase decision within this factor of its tolerance is re-decided in extended precision
FLOAT64, CONFIRMED, DECIDED, UNDECIDED = ("float64 staircase", f"confirmed at {DIGITS[0]} digits",
                                         f"decided at {DIGITS[0]} digits", "undecided")
AT_INPUT = "deficient at the input's precision"  # module armrank.core.linear.inputs
DECISIONS = (FLOAT64, CONFIRMED, DECIDED, UNDECIDED, AT_INPUT)
INPUT_DECIDER = "input precision"


def controllability_matrix(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``C0 = [B0 A0B0 ... A0^(2n-1) B0]`` (eq. 6), the same blocks as ``control.ctrb``.

    Built here with numpy because importing python-control (scipy.signal, scipy.stats) would cost
    more than the whole computation; tests/test_rank.py checks it against ``control.ctrb``."""
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    if B.shape[1] == 0:
        return np.zeros((A.shape[0], 0))
    blocks = [B]
    for _ in range(A.shape[0] - 1):
        blocks.append(A @ blocks[-1])
    return np.hstack(blocks)


def observability_matrix(A: np.ndarray, D: np.ndarray) -> np.ndarray:
    """``O0 = [D0; D0A0; ...; D0A0^(2n-1)]`` (eq. 7), the same blocks as ``control.obsv``."""
    A, D = np.asarray(A, dtype=float), np.asarray(D, dtype=float)
    if D.shape[0] == 0:
        return np.zeros((0, A.shape[0]))
    return controllability_matrix(A.T, D.T).T


def svd_rank(M: np.ndarray, required: int, kind: str) -> RankTest:
    """Numerical rank of a Kalman matrix from its singular values, numpy's default tolerance."""
    if M.size == 0:
        sv = np.zeros(0)
        return RankTest(kind, M, 0, required, required == 0, sv, 0.0, "kalman_svd", None)
    sv = np.linalg.svd(M, compute_uv=False)
    tol = float(sv.max() * max(M.shape) * EPS) if sv.size else 0.0
    r = int(np.sum(sv > tol))
    gap = None
    if 0 < r < sv.size:
        gap = float(sv[r - 1] / sv[r]) if sv[r] > 0 else float("inf")
    t = RankTest(kind, M, r, required, r >= required, sv, tol, "kalman_svd", gap)
    if gap is not None and gap < SMALL_GAP:
        t.warnings.append(
            f"{kind} Kalman rank {r} decided with a small singular-value gap: "
            f"sigma_{r} = {sv[r - 1]:.3e}, sigma_{r + 1} = {sv[r]:.3e} (ratio {gap:.3g}), tolerance {tol:.3e}"
        )
    return t


@dataclass(frozen=True)
class Staircase:
    """The controllability staircase of ``(A, B)`` (SLICOT AB01ND): ``dim`` is the order of the
    controllable part, ``blocks`` the staircase block sizes (their count is the controllability
    index), ``uncontrollable_modes`` the eigenvalues of the trailing block as ``[re, im]``,
    ``tolerance`` the absolute size of what the relative tolerance ``N^2 eps`` drops, ``margin`` the
    smallest singular value of the full-row-rank blocks ``B1, A21, ...`` (how far the rank is from
    dropping) and ``neglected`` the norm of what the reduction declared zero."""

    dim: int
    blocks: list[int]
    uncontrollable_modes: list[list[float]]
    tolerance: float
    margin: float
    neglected: float


def staircase(A: np.ndarray, B: np.ndarray, rtol: float | None = None) -> Staircase:
    """Controllable subspace of ``(A, B)`` by SLICOT ``AB01ND`` (orthogonal staircase form).

    The tolerance reported is ``N^2 eps max(|A|_F, |B|_F)``: the absolute size of what AB01ND's
    relative default tolerance ``N^2 eps`` drops (``rtol``, when given and larger, in its place)."""
    from slycot import ab01nd

    N = A.shape[0]
    m = B.shape[1]
    normA = float(np.linalg.norm(A, "fro"))
    normB = float(np.linalg.norm(B, "fro")) if B.size else 0.0
    rel = max(N * N * EPS, rtol or 0.0)
    tol = rel * max(normA, normB, EPS)
    if tol >= RESOLVABLE:
        # entries this large next to the unit identity block of A0 = [[0, I], ...] put the unit
        # coupling within a factor 100 of round-off: no rank test at double precision resolves it
        raise ComputationError(
            f"the rank test cannot be decided at double precision: entries of A0 up to {float(np.abs(A).max()):.3g} "
            f"next to the unit identity block put the staircase tolerance at {tol:.3g} (N^2 eps max(|A|_F, |B|_F), "
            f"at or above {RESOLVABLE:g}); no verdict is given")
    if m == 0 or normB == 0.0:
        modes = np.linalg.eigvals(A) if N else np.zeros(0)
        return Staircase(0, [], _sorted_modes(modes), tol, 0.0, normB)
    # AB01ND's TOL is *relative*: a lower bound for the reciprocal condition number of each block
    # (MB03OY's RCOND, against the norm of the whole pair).  Its default is N^2 eps; passing the
    # absolute N^2 eps |.|_F instead dropped real ranks once |B| >> 1 (a fully actuated arm with a
    # light link reported uncontrollable) and, past |A| ~ 1e15, crashed the process in DORMQR.
    Ac, Bc, ncont, indcon, nblk, Z, _tau = ab01nd(N, m, np.array(A, float, order="F"), np.array(B, float, order="F"),
                                                 jobz="I", tol=rel)
    blocks = [int(b) for b in nblk[:indcon]]
    # margins of the full-row-rank blocks: B1 (blocks[0] x m), A21, A32, ...
    T = Z.T @ A @ Z
    TB = Z.T @ B
    margins = []
    if blocks:
        margins.append(float(np.linalg.svd(TB[: blocks[0], :], compute_uv=False).min()))
        start = 0
        for k in range(1, len(blocks)):
            r0, r1 = start + blocks[k - 1], start + blocks[k - 1] + blocks[k]
            sub = T[r0:r1, start : start + blocks[k - 1]]
            margins.append(float(np.linalg.svd(sub, compute_uv=False).min()))
            start += blocks[k - 1]
    neglected = float(np.linalg.norm(np.hstack([T[ncont:, :ncont], TB[ncont:, :]]), 2)) if ncont < N else 0.0
    modes = np.linalg.eigvals(T[ncont:, ncont:]) if ncont < N else np.zeros(0)
    return Staircase(int(ncont), blocks, _sorted_modes(modes), float(tol), min(margins) if margins else 0.0, neglected)


def distinct_eigenvalues(A: np.ndarray) -> list[complex]:
    """Eigenvalues of ``A`` with clusters (repeated, possibly defective eigenvalues) merged.

    Eigenvalues closer than ``sqrt(eps) * max(1, |A|)`` are one cluster, represented by its mean
    (the mean of a split defective eigenvalue is accurate to round-off).
    """
    if A.shape[0] == 0:
        return []
    ev = np.linalg.eigvals(A)
    radius = np.sqrt(EPS) * max(1.0, float(np.linalg.norm(A, 2)))
    if ev.size > 1:
        gaps = np.abs(ev[:, None] - ev[None, :]) + np.diag(np.full(ev.size, np.inf))
        if gaps.min() > radius * (1 + 1e-9):  # no two within the radius: every cluster is one eigenvalue, its own mean
            return [_snapped(complex(z), radius) for z in np.sort(ev)]
    return cluster_means(sorted(ev, key=lambda z: (z.real, z.imag)), radius)


def cluster_means(ev, radius: float) -> list[complex]:
    """Greedy clusters of eigenvalues ``ev`` (sorted by real, then imaginary part) within ``radius``, each its
    mean, a part within ``radius`` of zero set to zero (also the sweeps' clustering, from stacked eigenvalues)."""
    clusters: list[list[complex]] = []
    for lam in ev:
        for c in clusters:
            if abs(lam - _mean(c)) <= radius:
                c.append(lam)
                break
        else:
            clusters.append([lam])
    return [_snapped(complex(_mean(c)), radius) for c in clusters]


def _mean(c: list) -> complex:
    """``numpy.mean`` of a cluster, bit for bit: summed in order and scaled by the reciprocal up to 3 values (numpy's
    own reduction for so few; a tenth of its call's cost), numpy itself past that (its pairwise sum)."""
    if len(c) > 3:
        return complex(np.mean(c))
    s = 0j
    for z in c:
        s += z
    r = 1.0 / len(c)
    return complex(s.real * r, s.imag * r)


def _snapped(mu: complex, radius: float) -> complex:
    """A cluster's mean with a real or imaginary part within ``radius`` of zero set to zero."""
    if abs(mu.imag) <= radius:
        mu = complex(mu.real, 0.0)
    if abs(mu.real) <= radius:
        mu = complex(0.0, mu.imag)
    return mu


def pbh(A: np.ndarray, B: np.ndarray) -> Pbh:
    """PBH test: ``rank [lambda I - A, B] = N`` at every distinct eigenvalue ``lambda`` of ``A``.

    The tolerance at each eigenvalue is ``max(shape) * eps * |[lambda I - A, B]|_2`` (the matrix's
    own scale).
    """
    N = A.shape[0]
    failing = []
    worst = (float("inf"), 0.0)
    tested = 0
    lams = distinct_eigenvalues(A)
    for lam, sv in zip(lams, _pbh_singular_values(A, B, lams), strict=True):
        tol = max(N, N + B.shape[1]) * EPS * max(float(sv.max()), EPS)
        r = int(np.sum(sv > tol))
        tested += 1
        smin = float(sv[N - 1]) if sv.size >= N else 0.0
        if smin / tol < worst[0] / max(worst[1], EPS) or worst[0] == float("inf"):
            worst = (smin, tol)
        if r < N:
            failing.append(PbhMode(_cplx(lam), r, N - r))
    return Pbh(not failing, failing, worst[0] if np.isfinite(worst[0]) else None, worst[1], tested)


def _pbh_singular_values(A: np.ndarray, B: np.ndarray, lams: list[complex]) -> np.ndarray:
    """The singular values of ``[lambda I - A, B]`` at each ``lambda``, one stacked SVD (LAPACK on each matrix:
    the numbers of one call per eigenvalue, bit for bit, without a call's overhead per eigenvalue)."""
    N = A.shape[0]
    if not lams:
        return np.zeros((0, N))
    M = np.concatenate([np.asarray(lams, complex)[:, None, None] * np.eye(N)[None] - A[None],
                        np.broadcast_to(B.astype(complex), (len(lams),) + B.shape)], axis=2)
    return np.linalg.svd(M, compute_uv=False)


def unsure(st: Staircase, pb: Pbh, kal: RankTest, N: int, cleaned: float = 0.0, clear: bool = False) -> list[str]:
    """Why the float64 staircase's verdict needs extended precision (empty: it does not).

    The tests disagree (PBH's full/deficient, the Kalman rank), or the staircase decided within
    ``UNSURE`` of its tolerance: a full rank whose smallest block singular value is below
    ``UNSURE * tolerance``, or a deficiency whose dropped coupling is above ``tolerance / UNSURE``,
    or a deficiency after entries of A0/B0 above ``tolerance / UNSURE`` were rounded to zero
    (``cleaned``, :func:`~armrank.core.linear.common.rounded_away`): the coupling may be one of them.

    ``clear``: the decisive number of a full verdict is above the input-precision rule's threshold (module
    :mod:`~armrank.core.linear.clear`) and 50 digits could re-decide it.  A Kalman rank *below* the staircase's
    full one is then the Kalman matrix's own numerical rank loss (a warning, not a doubt): PBH agreeing with room,
    the re-decision would confirm it."""
    why = []
    if pb.full != (st.dim >= N):
        why.append("PBH disagrees")
    numerical = clear and st.dim >= N and pb.full and kal.rank < st.dim  # the power matrix's rank loss, nothing more
    if kal.rank != st.dim and not numerical:
        why.append("the Kalman rank disagrees")
    if st.dim >= N and st.margin < UNSURE * st.tolerance:
        why.append(f"full rank with margin {st.margin:.3e} within {UNSURE:g} x the tolerance {st.tolerance:.3e}")
    if st.dim < N and st.neglected > st.tolerance / UNSURE:
        why.append(f"a dropped coupling {st.neglected:.3e} within {UNSURE:g} x the tolerance {st.tolerance:.3e}")
    if st.dim < N and cleaned > st.tolerance / UNSURE:
        why.append(f"entries of A0/B0 up to {cleaned:.3e} rounded to zero, within {UNSURE:g} x the tolerance {st.tolerance:.3e}")
    return why


@dataclass(frozen=True)
class Decision:
    """How a verdict was decided: ``how`` is one of :data:`DECISIONS`; ``dim`` and ``modes`` are
    the verdict's; ``why`` says why float64 was not enough; ``certificate`` holds the
    extended-precision runs when there were any."""

    how: str
    dim: int
    modes: list[list[float]]
    why: list[str]
    certificate: Certificate | None = None
    note: str = ""


def decide(st: Staircase, why: list[str], N: int, refine: Callable | None, point: str, expected) -> Decision:
    """The decision rule: float64's staircase when nothing is unsure; else the extended-precision
    staircase when it certifies a dimension (module :mod:`~armrank.core.linear.certify`), and
    ``undecided`` otherwise (the verdict shown stays float64's)."""
    if not why:
        return Decision(FLOAT64, st.dim, st.uncontrollable_modes, why)
    if refine is None:
        return Decision(UNDECIDED, st.dim, st.uncontrollable_modes, why,
                        note="no extended-precision evaluation here (numeric chains, sweeps and bare matrices are decided at float64 only)")
    try:
        cert = certify(refine, point, expected)
    except Exception as e:  # noqa: BLE001 - singular W in mpmath, a function mpmath lacks: no certificate, never no verdict
        return Decision(UNDECIDED, st.dim, st.uncontrollable_modes, why,
                        note=f"extended precision failed ({type(e).__name__}: {e})")
    if not cert.certified:
        return Decision(UNDECIDED, st.dim, st.uncontrollable_modes, why, cert, cert.reason)
    how = CONFIRMED if cert.dim == st.dim else DECIDED
    modes = [_cplx(z) for z in cert.modes] if how == DECIDED else st.uncontrollable_modes
    return Decision(how, cert.dim, modes, why, cert)


def robust_test(A: np.ndarray, B: np.ndarray, kind: str, M: np.ndarray, refine: Callable | None = None,
                point: str = "float64 value of q", cleaned: float = 0.0, *, options: RankOptions = DEFAULT) -> RankTest:
    """Controllability of ``(A, B)`` (or observability, called on the dual), decided by the staircase,
    in extended precision when float64 is unsure (:func:`unsure`, :func:`decide`).

    ``singular_values``, ``tolerance`` and ``gap`` are the Kalman matrix's (eq. 6/7), the matrix in
    ``matrix`` (``M``); for observability ``(A, B)`` is the dual pair ``(A0^T, D0^T)`` and ``refine(d)``
    gives that pair in mpmath at ``d`` digits; ``rank``, ``full`` and ``method`` come from the
    staircase; ``details`` (:class:`~armrank.core.linear.details.RankDetails`) holds each test's own numbers and
    the ``decision``.  ``cleaned`` is the largest entry of ``A``/``B`` rounded to zero before the test
    (:func:`~armrank.core.linear.common.rounded_away`).  ``options.distance`` false: no distance bracket (sweeps).
    """
    N = A.shape[0]
    kal = svd_rank(M, N, kind)
    st = staircase(A, B)
    pb = pbh(A, B)
    subspace = "controllable" if kind == "controllability" else "observable"
    # a full verdict is clear when its decisive number (PBH margin, the distance's upper bound) is above the
    # input-precision rule's threshold (module clear).  Where 50 digits could re-decide it, a Kalman rank below it
    # alone is then no doubt (they would confirm it); where they cannot (numeric chains, sweeps), it stays
    # undecided as before.  Gu's test runs only where the decision that follows is not float64's clear one.
    pair_scale = _pair_scale(A, B)
    at = threshold(pair_scale)
    full = st.dim >= N and pb.full and st.margin >= UNSURE * st.tolerance and is_clear(pb.margin, pair_scale)
    sure = full and not unsure(st, pb, kal, N, cleaned, clear=refine is not None)
    tau = distance(A, B, clear_above=at if sure else None) if options.distance else None
    clear = full and refine is not None and (tau is None or tau.upper > at)
    dec = decide(st, unsure(st, pb, kal, N, cleaned, clear), N, refine, point, (A, B))
    moved = None
    if dec.dim < N:
        scale = float(np.linalg.norm(A, 2))
        moved = [MovedMode(_cplx(z), moved_states(A, B, z)) for z in distinct_modes(dec.modes, scale)]
    details = RankDetails(
        decided_by=DECIDER,
        decision=dec.how,
        staircase=StaircaseTest("SLICOT AB01ND" + (" on (A0^T, D0^T)" if kind == "observability" else ""), st.dim,
                                st.blocks, st.uncontrollable_modes, st.tolerance, st.margin, st.neglected, cleaned, st.dim >= N),
        pbh=pb,
        kalman_svd=KalmanTest(kal.rank, kal.full, kal.tolerance, kal.gap),
        distance=tau,
        modes_moved=moved,
        extended=None if dec.how == FLOAT64 else _extended(dec, st),
    )
    t = RankTest(kind, M, dec.dim, N, dec.dim >= N, kal.singular_values, kal.tolerance, DECIDER, kal.gap,
                 details=details)
    t.warnings += kal.warnings
    follows = _follows(dec)
    if pb.full != (st.dim >= N):
        t.warnings.append(
            f"{kind}: the PBH test says {'full' if pb.full else 'deficient'} "
            f"({len(pb.modes)} failing eigenvalue(s), smallest singular value {pb.margin:.3e}, "
            f"tolerance {pb.tolerance:.3e}) but the float64 staircase says {subspace} dimension {st.dim} of {N}; {follows}"
        )
    if kal.rank != st.dim:
        sv = kal.singular_values
        r = kal.rank
        near = f"sigma_{r} = {sv[r - 1]:.3e}" if 0 < r <= sv.size else ""
        nxt = f", sigma_{r + 1} = {sv[r]:.3e}" if r < sv.size else ""
        t.warnings.append(
            f"{kind}: the Kalman matrix rank with numpy's default tolerance is {r} of {N} "
            f"({near}{nxt}, tolerance {kal.tolerance:.3e}, condition {_cond(sv):.3e}) but the float64 staircase gives "
            f"{subspace} dimension {st.dim}" + (" and PBH agrees" if pb.full == (st.dim >= N) else "")
            + f"; {follows}"
        )
    if st.dim >= N and st.margin < UNSURE * st.tolerance:
        t.warnings.append(
            f"{kind}: the float64 staircase decided full rank with a small margin: smallest block singular value "
            f"{st.margin:.3e}, tolerance {st.tolerance:.3e}; {follows}"
        )
    near_tol = max(st.neglected, cleaned) > st.tolerance / UNSURE
    if st.dim < N and (near_tol or (st.neglected > 0 and st.margin / st.neglected < SMALL_GAP)):
        dropped = f", dropping a coupling of norm {st.neglected:.3e} as zero" if st.neglected > 0 else ""
        lost = f", after entries of A0/B0 up to {cleaned:.3e} were rounded to zero as round-off" if cleaned > st.tolerance / UNSURE else ""
        t.warnings.append(
            f"{kind}: the float64 staircase gave {subspace} dimension {st.dim} of {N}{dropped}{lost} (kept blocks' smallest "
            f"singular value {st.margin:.3e}); the deficiency is close to the tolerance {st.tolerance:.3e}; {follows}"
        )
    if tau is not None and dec.dim >= N and tau.relative < NEAR:
        rounded = f" (the distance of A0/B0 as rounded: entries up to {cleaned:.3e} were set to zero)" if cleaned > tau.upper else ""
        t.warnings.append(f"{kind}: {nearest_text(kind, tau.upper, tau.s, tau.relative, tau.certified)}{rounded}")
    if dec.how == DECIDED:
        modes = ", ".join(_fmt_mode(z) for z in dec.modes) or "none"
        t.warnings.append(
            f"{kind}: decided at {DIGITS[0]} digits: {subspace} dimension {dec.dim} of {N}, not float64's {st.dim} "
            f"(the staircase at {DIGITS[0]} and {DIGITS[1]} digits agrees; {dec.certificate.point if dec.certificate else ''}); "
            f"{'uncontrollable' if kind == 'controllability' else 'unobservable'} modes {modes}"
        )
    elif dec.how == UNDECIDED:
        ext = f", extended precision {dec.certificate.runs[0].dim} at {DIGITS[0]} digits and {dec.certificate.runs[-1].dim} at {DIGITS[1]}" \
            if dec.certificate else ""
        t.warnings.append(
            f"{kind}: undecided: float64's staircase gives {subspace} dimension {st.dim} of {N}{ext}; {dec.note}; "
            f"the verdict shown is float64's and is not certified"
        )
    return t


def decisive(t: RankTest) -> float | None:
    """An upper bound of the distance to losing rank: the PBH margin (``sigma_min`` at the eigenvalues) or the
    distance bracket's upper bound, whichever is smaller, plus what was rounded away (``None`` without either)."""
    d = t.details
    values = [None if d.pbh is None else d.pbh.margin, None if d.distance is None else d.distance.upper]
    finite = [float(v) for v in values if v is not None and np.isfinite(v)]
    # both are of the pair as rounded (entries below 1e-13 of their block set to zero): the pair itself is at
    # most that far further away (the distance is 1-Lipschitz in the pair)
    rounded = float(d.staircase.rounded_away or 0.0) if d.staircase is not None else 0.0
    return min(finite) + rounded if finite else None


def deficiency_at(A: np.ndarray, B: np.ndarray, delta: float) -> tuple[int, list[list[float]]]:
    """The dimension of ``(A, B)``'s controllable part at precision ``delta``, and the modes it loses: at each
    distinct eigenvalue ``lambda`` of ``A``, the singular values of ``[lambda I - A, B]`` at or below ``delta``
    (a pair within ``delta`` loses that many directions there).  When no eigenvalue loses one but the distance
    (``s`` of its bracket) is within ``delta``, one mode at ``s`` is lost."""
    N = A.shape[0]
    lost: list[list[float]] = []
    for lam in distinct_eigenvalues(A):
        sv = np.linalg.svd(np.hstack([lam * np.eye(N) - A, B.astype(complex)]), compute_uv=False)
        lost += [_cplx(lam)] * int(np.sum(sv[:N] <= delta))
    # PBH counts the directions lost at each eigenvalue, not the length of a Jordan chain (the double
    # integrator of a gravity-free point loses two states at one eigenvalue 0): the staircase that drops
    # couplings up to delta sees those
    scale = max(float(np.linalg.norm(A, "fro")), float(np.linalg.norm(B, "fro")) if B.size else 0.0, EPS)
    try:
        st = staircase(A, B, rtol=delta / scale)
    except ComputationError:
        return N - len(lost), lost
    if st.dim < N - len(lost):
        return st.dim, st.uncontrollable_modes
    return N - len(lost), lost


def at_input_precision(t: RankTest, A: np.ndarray, B: np.ndarray, delta: float, inexact: tuple[str, ...],
                       failed: tuple[str, ...], roundoff: float, hint: str) -> None:
    """Decide a verdict at the input's precision (module :mod:`~armrank.core.linear.inputs`): a full one whose
    :func:`decisive` number is at or below ``delta``, or one float64 could not settle whose pair loses more
    directions within ``delta`` (:func:`deficiency_at`), becomes :data:`AT_INPUT` with that dimension; otherwise
    it stands and ``details.input_precision`` says by how much.  ``(A, B)`` is the pair tested (the dual
    ``(A0^T, D0^T)`` for observability); ``inexact``, ``failed`` and ``roundoff`` are the probe's
    (:class:`~armrank.core.linear.inputs.Perturbation`); ``hint`` names the point typed exactly."""
    N = A.shape[0]
    ub = decisive(t)
    dist = t.details.distance
    subspace = "controllable" if t.kind == "controllability" else "observable"
    lower = None if dist is None else dist.lower
    if t.full and (ub is None or ub > delta):  # the claim of full rank, checked: by how much it stands
        proved = dist is not None and bool(dist.certified) and lower is not None and lower > delta
        t.details = replace(t.details, input_precision=InputPrecision(inexact, failed, roundoff, delta, ub, True, proved))
        return
    if not t.full and t.details.decision in (None, FLOAT64):
        return  # float64's own deficiency, decided with room: no arm nearer loses more
    dim, modes = deficiency_at(A, B, delta)
    if t.full and dim >= N:
        s = (dist.s if dist is not None else None) or [0.0, 0.0]
        dim, modes = N - 1, [[float(s[0]), float(s[1])]]
    if dim >= t.rank:
        return
    modes = [_cplx(z) for z in distinct_modes(modes, float(np.linalg.norm(A, 2)))]  # a Jordan pair split by round-off, once
    before = t.rank
    entry = InputPrecision(inexact, failed, roundoff, delta, ub, False, True, PriorVerdict(t.rank, t.details.decision), dim, modes)
    t.details = replace(t.details, input_precision=entry, decided_by=INPUT_DECIDER, decision=AT_INPUT,
                        modes_moved=[MovedMode(z, moved_states(A, B, complex(*z))) for z in modes])
    t.rank, t.full = dim, False
    word = "uncontrollable" if t.kind == "controllability" else "unobservable"
    inputs = ", ".join(inexact) or "none; the float64 round-off alone"
    shown = ", ".join(_fmt_mode(z) for z in modes)
    tol = float(t.details.staircase.tolerance or 0.0) if t.details.staircase is not None else 0.0
    # numbers at round-off level differ between CPUs' kernels: said as such, the rest to 2 digits (warnings are canonical JSON)
    at_most = "round-off" if ub is None or ub <= tol else f"{ub:.2g}"
    t.warnings.append(
        f"{t.kind}: {word} at the input's precision: {subspace} dimension {dim} of {N}, not {before}. Within the "
        f"{delta:.2g} by which A0 may move when the inputs known to 16 digits ({inputs}) move by one unit in their last "
        f"digit, the pair loses {before - dim} direction(s) (modes {shown}; distance to {word} at most {at_most}). "
        f"The point itself is decided only if typed exactly ({hint})")


def _follows(dec: Decision) -> str:
    return {FLOAT64: "the verdict follows the staircase",
            CONFIRMED: f"the staircase's verdict is confirmed at {DIGITS[0]} digits",
            DECIDED: f"the verdict is decided at {DIGITS[0]} digits",
            UNDECIDED: "the verdict is undecided"}[dec.how]


def _extended(dec: Decision, st: Staircase) -> Extended:
    """The extended-precision record of a rank test: why, and each precision's numbers."""
    c = dec.certificate
    if c is None:
        return Extended(dec.why, st.dim, dec.note)
    return Extended(dec.why, st.dim, dec.note, c.point,
                    [ExtendedRun(r.digits, r.dim, list(r.blocks), r.margin, r.neglected, r.scale) for r in c.runs],
                    [_cplx(z) for z in c.modes])


def _fmt_mode(z: list[float]) -> str:
    return f"{z[0]:.5g}" if z[1] == 0 else f"{z[0]:.5g}{z[1]:+.5g}j"


def rank_tests(A: np.ndarray, B: np.ndarray, D: np.ndarray, refine: Callable | None = None,
               point: str = "float64 value of q", cleaned: float = 0.0, *,
               options: RankOptions = DEFAULT) -> tuple[RankTest, RankTest]:
    """Controllability of ``(A0, B0)`` and observability of ``(A0, D0)`` against ``2n``.

    ``refine(d) -> (A0, B0, D0)`` in mpmath at ``d`` digits, when the model has one, is called only
    if float64 is unsure, at most once per precision.  ``cleaned``: the largest entry of A0/B0 rounded to zero;
    ``options``: what the tests compute (:class:`~armrank.core.linear.options.RankOptions`)."""
    cached: dict[int, tuple] = {}

    def at(d: int) -> tuple:
        assert refine is not None  # called only when the model can be evaluated in extended precision
        if d not in cached:
            cached[d] = refine(d)
        return cached[d]

    ctr_refine = (lambda d: at(d)[:2]) if refine else None
    obs_refine = (lambda d: (at(d)[0].T, at(d)[2].T)) if refine else None
    ctr = robust_test(A, B, "controllability", controllability_matrix(A, B), ctr_refine, point, cleaned, options=options)
    obs = robust_test(A.T, D.T, "observability", observability_matrix(A, D), obs_refine, point, cleaned, options=options)
    return ctr, obs


def _pair_scale(A: np.ndarray, B: np.ndarray) -> float:
    """``||[A B]||_2``, the scale of the clear rule (module :mod:`~armrank.core.linear.clear`)."""
    M = np.hstack([A, B]) if B.size else A
    return float(np.linalg.norm(M, 2)) if M.size else 0.0


def _cond(sv: np.ndarray) -> float:
    if sv.size == 0 or sv.min() == 0:
        return float("inf")
    return float(sv.max() / sv.min())


def _cplx(z: complex) -> list[float]:
    """A complex number as ``[re, im]`` (JSON has no complex numbers)."""
    return [float(np.real(z)) + 0.0, float(np.imag(z)) + 0.0]


def _sorted_modes(modes) -> list[list[float]]:
    return [_cplx(z) for z in sorted(np.asarray(modes, complex), key=lambda z: (round(z.real, 12), round(z.imag, 12)))]
