"""Rank tests of the controllability and observability matrices (eqs. 6-7, 16-17, 27-28).

The Kalman matrices come from python-control (``control.ctrb`` / ``control.obsv``).  The rank is
read from the singular values with numpy's default tolerance ``sigma_max * max(shape) * eps``;
the tolerance and the gap ``sigma_r / sigma_(r+1)`` are reported with it.
"""

from __future__ import annotations

import numpy as np

from .result import RankTest

SMALL_GAP = 1e3  # a rank decided with sigma_r / sigma_(r+1) below this is flagged


def controllability_matrix(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``C0 = [B0 A0B0 ... A0^(2n-1) B0]`` (eq. 6)."""
    import control

    if B.shape[1] == 0:
        return np.zeros((A.shape[0], 0))
    return np.asarray(control.ctrb(A, B), dtype=float)


def observability_matrix(A: np.ndarray, D: np.ndarray) -> np.ndarray:
    """``O0 = [D0; D0A0; ...; D0A0^(2n-1)]`` (eq. 7)."""
    import control

    if D.shape[0] == 0:
        return np.zeros((0, A.shape[0]))
    return np.asarray(control.obsv(A, D), dtype=float)


def svd_rank(M: np.ndarray, required: int, kind: str) -> RankTest:
    """Numerical rank from the singular values, numpy's default tolerance."""
    if M.size == 0:
        sv = np.zeros(0)
        return RankTest(kind, M, 0, required, required == 0, sv, 0.0, "svd", None)
    sv = np.linalg.svd(M, compute_uv=False)
    tol = float(sv.max() * max(M.shape) * np.finfo(float).eps) if sv.size else 0.0
    r = int(np.sum(sv > tol))
    gap = None
    if 0 < r < sv.size:
        gap = float(sv[r - 1] / sv[r]) if sv[r] > 0 else float("inf")
    t = RankTest(kind, M, r, required, r >= required, sv, tol, "svd", gap)
    if gap is not None and gap < SMALL_GAP:
        t.warnings.append(
            f"{kind} rank {r} decided with a small singular-value gap: "
            f"sigma_{r} = {sv[r - 1]:.3e}, sigma_{r + 1} = {sv[r]:.3e} (ratio {gap:.3g}), tolerance {tol:.3e}"
        )
    return t


def rank_tests(A: np.ndarray, B: np.ndarray, D: np.ndarray) -> tuple[RankTest, RankTest]:
    """Controllability and observability tests of ``(A0, B0, D0)`` against ``2n``."""
    N = A.shape[0]
    return (
        svd_rank(controllability_matrix(A, B), N, "controllability"),
        svd_rank(observability_matrix(A, D), N, "observability"),
    )
