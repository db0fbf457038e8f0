"""Shared assembly of ``A0 = [[0, I], [A21, A22]]``, ``B0 = [0; Bq]`` and the rank tests."""

from __future__ import annotations

import numpy as np

from armrank.core.errors import ComputationError
from armrank.core.linear.info import TechniqueInfo
from armrank.core.linear.options import DEFAULT, RankOptions
from armrank.core.linear.rank import rank_tests
from armrank.core.linear.result import TechniqueResult
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics, EvaluatedDynamics
from armrank.core.operating.point import OperatingPoint

COND_WARN = 1e10  # condition number of W(q0) above which every technique warns
COND_SINGULAR = 1e14  # ... and above which W is treated as singular (no technique is evaluated)


def output_matrix(model: ArmDynamics, point: OperatingPoint, io: IO) -> np.ndarray:
    """``D0``: rows ``e_i`` for ``qi``, ``e_(n+i)`` for ``dqi``, ``[J(q0) 0]`` for ``ee``."""
    n = model.n
    rows: list[np.ndarray] = []
    for s in io.sensed:
        if s == "ee":
            J = end_effector_jacobian(model, point.q)
            for r in J:
                rows.append(np.concatenate([r, np.zeros(n)]))
        elif s.startswith("dq"):
            e = np.zeros(2 * n)
            e[n + int(s[2:]) - 1] = 1.0
            rows.append(e)
        else:
            e = np.zeros(2 * n)
            e[int(s[1:]) - 1] = 1.0
            rows.append(e)
    return np.array(rows).reshape(len(rows), 2 * n)


def end_effector_jacobian(model: ArmDynamics, q0: np.ndarray) -> np.ndarray:
    """``J(q0) = dh/dq`` of the model's end effector (ComputationError when it has none)."""
    if model.ee is None:
        raise ComputationError(f"model {model.name!r} has no end-effector kinematics")
    return np.asarray(model.ee_jacobian(np.asarray(q0, dtype=float)), dtype=float)


def check_inertia(ev: EvaluatedDynamics, label: str) -> list[str]:
    """Warn when ``W(q0)`` is singular or ill-conditioned (its inverse is used by every technique)."""
    c = np.linalg.cond(ev.W)
    if not np.isfinite(c) or c > COND_SINGULAR:
        raise ComputationError(f"W(q) is singular at {label} (condition number {c:.3g}, above {COND_SINGULAR:g}); "
                               "W^-1 does not exist")
    if c > COND_WARN:
        return [f"W(q) is ill-conditioned at {label}: condition number {c:.3g} (warned above {COND_WARN:g}); "
                f"W^-1, and every A0, B0 built from it, may have lost about {np.log10(c):.0f} of 16 significant digits"]
    return []


def assemble(
    info: TechniqueInfo, A21: np.ndarray, A22: np.ndarray, Bq: np.ndarray, D0: np.ndarray, io: IO,
    model: ArmDynamics | None = None, point: OperatingPoint | None = None, *, options: RankOptions = DEFAULT,
) -> TechniqueResult:
    """``A0, B0`` from the blocks and the rank tests; with ``model`` and ``point`` the rank tests can
    re-decide in extended precision (:mod:`~armrank.core.linear.precise`) where float64 is unsure, unless
    ``options.float64_only``."""
    n = A21.shape[0]
    if not (np.all(np.isfinite(A21)) and np.all(np.isfinite(A22)) and np.all(np.isfinite(Bq)) and np.all(np.isfinite(D0))):
        raise ComputationError(f"{info.title}: A0/B0/D0 are not finite at this point (overflow); no result is given")
    # round-off is cleaned block by block: a huge A21 must not wipe out the exact identity block
    A0 = np.block([[np.zeros((n, n)), np.eye(n)], [clean(A21), clean(A22)]])
    B0 = np.vstack([np.zeros((n, Bq.shape[1])), clean(Bq)])
    if not options.rank_tests:  # the input-precision probe: the matrices only
        return TechniqueResult(info.id, info.title, info.equations, True, "", A0, B0, D0)
    cleaned = max(rounded_away(A21), rounded_away(A22), rounded_away(Bq))  # a rank test must know what it did not see
    refine, kind = _refiner(info.id, model, point, io, options)
    with np.errstate(over="ignore", invalid="ignore"):
        ctr, obs = rank_tests(A0, B0, D0, refine, kind, cleaned=cleaned, options=options)
    if not (np.all(np.isfinite(ctr.matrix)) and np.all(np.isfinite(obs.matrix))):
        raise ComputationError(f"{info.title}: the controllability/observability matrix overflows (entries of A0 up to "
                               f"{np.abs(A0).max():.3g}); no rank is given")
    return TechniqueResult(info.id, info.title, info.equations, True, "", A0, B0, D0, ctr, obs)


def _refiner(tid: str, model, point, io: IO, options: RankOptions) -> tuple:
    """``(refine, point kind)`` for :func:`rank_tests`: the technique's ``(A0, B0, D0)`` in mpmath (none when
    ``options.float64_only``: sweeps, the input-precision probe)."""
    if options.float64_only or model is None or point is None or not model.symbolic:  # floats only (no sympy, no mpmath imported)
        return None, "float64 value of q"
    from armrank.core.linear import precise

    if not precise.supports(model):
        return None, "float64 value of q"
    return (lambda d: precise.pair(tid, model, point, io, d)), precise.point_kind(point)


CLEAN = 1e-13  # entries below this fraction of their block's scale (at least 1) are round-off for :func:`clean`


def _small(M: np.ndarray) -> np.ndarray:
    scale = max(1.0, float(np.abs(M).max())) if M.size else 1.0
    return np.abs(M) < CLEAN * scale


def clean(M: np.ndarray) -> np.ndarray:
    """Round-off below 1e-13 of the matrix scale to exact zero, and -0 to 0."""
    M = np.array(M, dtype=float)
    M[_small(M)] = 0.0
    return M + 0.0


def rounded_away(M: np.ndarray) -> float:
    """The largest entry :func:`clean` sets to zero in ``M`` (0 when it keeps them all): a real coupling this small,
    a very light link's, is lost with the round-off, and the rank test then has to say so."""
    M = np.asarray(M, dtype=float)
    small = np.abs(M[_small(M)]) if M.size else np.zeros(0)
    return float(small.max()) if small.size else 0.0
