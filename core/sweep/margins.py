"""The margins of a sweep's rank tests: how far each verdict is from flipping.

Per technique and rank test a grid point records the verdict, the rank and

- ``sigma_min``: the smallest of the 2n singular values of the Kalman matrix ``C0`` / ``O0``
  (eqs. 6-7), the quantity whose rank the paper reads (scale-dependent, tiny for long chains);
- ``staircase`` (when the rank test ran one): the smallest singular value of the full-rank blocks
  of the staircase form that decided the verdict;
- ``pbh``: the PBH margin ``min over eigenvalues s of A0 of sigma_min([A0 - s I, B0])`` (and of
  ``[A0 - s I; D0]`` for observability): zero exactly where the test fails, less sensitive to the
  conditioning of the Kalman matrix;
- with the metric ``distance``, ``tau`` and ``tau_lower``: the bracket of the distance to
  uncontrollability (unobservability) of :func:`~armrank.core.linear.distance.distance`, of which the
  PBH margin is only an upper bound;

and, when the model has an end effector, ``lel_sigma_min``, the smallest singular value of the
end-effector Jacobian ``J(q)`` (where theorem LEL of Kreutz loses rank).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from armrank.core.linear.distance import Distance
from armrank.core.linear.result import RankTest
from armrank.core.sweep.roundoff import kalman_error, lel_error, pbh_error, staircase_error, to_quanta


@dataclass(frozen=True, slots=True)  # slots: a 10^6-point sweep holds 10^6 of each
class TestMargins:
    """One rank test at one grid point: the verdict and its margins (see the module docstring)."""

    full: bool
    rank: int
    method: str
    sigma_min: float  # smallest of the 2n singular values of C0 / O0 (eqs. 6-7)
    pbh: float  # min over the eigenvalues s of A0 of sigma_min([A0 - sI, B0]) (or [A0 - sI; D0])
    staircase: float | None = None  # smallest singular value of the staircase blocks, when one ran
    tau: float | None = None  # the distance to losing the rank, upper bound (metric "distance")
    tau_lower: float | None = None  # its certified lower bound


    @classmethod
    def from_json(cls, d: dict, prefix: str) -> TestMargins | None:
        if f"{prefix}_full" not in d:
            return None
        return cls(bool(d[f"{prefix}_full"]), int(d[f"{prefix}_rank"]), str(d[f"{prefix}_method"]),
                   float(d[f"{prefix}_sigma_min"]), float(d[f"{prefix}_pbh"]), d.get(f"{prefix}_staircase"),
                   d.get(f"{prefix}_tau"), d.get(f"{prefix}_tau_lower"))


TEST_PREFIXES = {"ctrb": "controllability", "obsv": "observability"}
MARGIN_NAMES = {"pbh": "margin (PBH)", "staircase": "staircase margin", "sigma_min": "smallest singular value of the Kalman matrix",
                "full": "verdict (1 = full rank)", "rank": "rank", "tau": "distance (tau, upper bound)",
                "tau_lower": "distance (tau, certified lower bound)"}


def metric_name(key: str) -> str:
    """The words for a flat metric key: ``ctrb_pbh`` -> ``controllability margin (PBH)``,
    ``lel_sigma_min`` -> ``smallest singular value of J(q) (LEL)``; an unknown key is returned as is.
    Margins are singular values of matrices that mix the units of positions and velocities (1/s, 1/s^2
    and the inputs' units), so they are compared on a log scale, not read as a physical quantity."""
    if key == "lel_sigma_min":
        return "smallest singular value of J(q) (LEL)"
    if key == "equilibrium":
        return "equilibrium (1 = yes)"
    prefix, _, rest = key.partition("_")
    if prefix in TEST_PREFIXES and rest in MARGIN_NAMES:
        return f"{TEST_PREFIXES[prefix]} {MARGIN_NAMES[rest]}"
    return key


@dataclass(frozen=True, slots=True)
class TechniquePoint:
    """One technique at one grid point: not applicable (with the reason) or its rank tests."""

    applicable: bool
    reason: str | None = None
    controllability: TestMargins | None = None
    observability: TestMargins | None = None


    @classmethod
    def from_json(cls, d: dict) -> TechniquePoint:
        if not d.get("applicable"):
            return cls(False, d.get("reason"))
        return cls(True, None, TestMargins.from_json(d, "ctrb"), TestMargins.from_json(d, "obsv"))

    def metric(self, key: str) -> float | None:
        """A flat key such as ``ctrb_pbh`` or ``obsv_full`` as a number (None when not recorded)."""
        prefix, _, name = key.partition("_")
        test = getattr(self, TEST_PREFIXES[prefix]) if prefix in TEST_PREFIXES else None
        v = None if test is None else getattr(test, name, None)
        return None if v is None else float(v)


def pbh_margin(A: np.ndarray, M: np.ndarray, observe: bool) -> float:
    """``min_s sigma_min([A - s I, B])`` (or of ``[A - s I; D]``) over the eigenvalues s of A."""
    N = A.shape[0]
    if M.size == 0:
        return 0.0
    lam = np.linalg.eigvals(A)
    shifted = A[None, :, :] - lam[:, None, None] * np.eye(N)[None]
    Mb = np.broadcast_to(M.astype(complex), (lam.size,) + M.shape)
    P = np.concatenate([shifted, Mb], axis=1 if observe else 2)
    return float(np.linalg.svd(P, compute_uv=False)[:, -1].min())


def margins_of(t: RankTest, A: np.ndarray, M: np.ndarray, observe: bool, with_distance: bool = False) -> TestMargins:
    """The margins of rank test ``t`` of ``(A, M)``: the test's own PBH and staircase margins when it computed
    them, else the PBH margin computed here; with ``with_distance`` also ``tau`` and ``tau_lower``.  The singular-value
    margins are written to the digits their error bounds leave (:mod:`~armrank.core.sweep.roundoff`), as the batched
    path writes them."""
    sv = np.asarray(t.singular_values, float)
    N = t.required
    d = t.details
    pbh = None if d.pbh is None else d.pbh.margin  # the rank test's own PBH, when it ran one
    stair = None if d.staircase is None else d.staircase.margin  # smallest singular value of the staircase blocks
    K = (N, N * (M.shape[0] if observe else M.shape[1]))  # the shape of C0 (of O0's transpose)
    sigma = float(sv[N - 1]) if sv.size >= N else 0.0
    sigma = float(to_quanta(sigma, kalman_error(float(sv.max()) if sv.size else 0.0, K)))
    pbh_v = float(pbh) if pbh is not None else pbh_margin(A, M, observe)
    return TestMargins(
        full=bool(t.full),
        rank=int(t.rank),
        method=t.method,
        sigma_min=sigma,
        pbh=float(to_quanta(pbh_v, pbh_error(A, M, observe))),
        staircase=float(to_quanta(float(stair), staircase_error(A, M))) if stair is not None else None,
        **(distance_bracket(d.distance, A, M, observe) if with_distance else {}),
    )


def distance_bracket(d: Distance | None, A: np.ndarray, M: np.ndarray, observe: bool) -> dict:
    """``tau`` and ``tau_lower`` of a test: the rank test's own bracket, or computed on ``(A, B)`` (``(A^T, D^T)``)."""
    if d is None or not (_finite(d.upper) and _finite(d.lower)):
        from armrank.core.linear.distance import distance

        t = distance(A.T, M.T) if observe else distance(A, M)
        return {"tau": t.upper, "tau_lower": float(t.lower or 0.0)}
    return {"tau": float(d.upper), "tau_lower": float(d.lower or 0.0)}


def lel_sigma_min(J: np.ndarray) -> float:
    """Smallest singular value of the end-effector Jacobian (zero when it has more rows than columns), to the digits
    its error ``max(shape) eps sigma_max(J)`` leaves (:mod:`~armrank.core.sweep.roundoff`)."""
    if J.shape[0] > J.shape[1]:
        return 0.0
    sv = np.linalg.svd(J, compute_uv=False)
    return float(to_quanta(float(sv.min()), lel_error(float(sv.max()), J.shape)))


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
