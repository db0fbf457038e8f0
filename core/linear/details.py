"""The typed records a rank test and a technique carry besides their verdict (issue "One contract").

A :class:`~armrank.core.linear.result.RankTest` holds one :class:`RankDetails`: each test's own numbers
(the staircase, PBH, the Kalman SVD of eqs. 6-7), the distance bracket, the extended-precision runs, the
verdict at the input's precision and the modes it moves.  A
:class:`~armrank.core.linear.result.TechniqueResult` holds one :class:`TechniqueExtras`.  ``None`` is an
absent record; the canonical JSON (:mod:`armrank.reports.canonical`) writes a record's fields under the
same keys as before, an absent one not at all.

Every record is frozen: a verdict re-decided at the input's precision gets a new :class:`RankDetails`
(:func:`dataclasses.replace`), never an edited one.  Lists are kept where the JSON has lists (the record is
read-only by convention, as the earlier ``Staircase`` and ``Pbh`` of :mod:`~armrank.core.linear.rank`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from armrank.core.linear.distance import Distance

__all__ = ["Distance", "Extended", "ExtendedRun", "InputPrecision", "KalmanTest", "MovedMode", "OriginProbe", "Pbh",
           "PbhMode", "PriorVerdict", "RankDetails", "StaircaseTest", "TechniqueExtras"]


@dataclass(frozen=True)
class StaircaseTest:
    """The staircase that decides the rank (SLICOT AB01ND; on ``(A0^T, D0^T)`` for observability): ``dim`` the
    controllable (observable) dimension, ``modes`` the uncontrollable (unobservable) eigenvalues as ``[re, im]``,
    ``rounded_away`` the largest entry of A0/B0 set to zero before the test, ``full`` whether ``dim = 2n``."""

    routine: str
    dim: int
    blocks: list[int]
    modes: list[list[float]]
    tolerance: float
    margin: float
    neglected: float
    rounded_away: float
    full: bool


@dataclass(frozen=True)
class PbhMode:
    """An eigenvalue where ``[lambda I - A, B]`` loses rank, as ``[re, im]``."""

    eigenvalue: list[float]
    rank: int
    deficiency: int


@dataclass(frozen=True)
class Pbh:
    """The PBH test, ``rank [lambda I - A0, B0] = 2n`` at every eigenvalue: ``full``, the failing eigenvalues
    (``modes``), the smallest singular value found over the eigenvalues (``margin``, ``None`` without
    eigenvalues) and the tolerance at that eigenvalue."""

    full: bool
    modes: list[PbhMode]
    margin: float | None
    tolerance: float
    eigenvalues_tested: int


@dataclass(frozen=True)
class KalmanTest:
    """The rank of the Kalman matrix ``C0`` (eq. 6) or ``O0`` (eq. 7) with numpy's default tolerance, as reported."""

    rank: int
    full: bool
    tolerance: float
    gap: float | None


@dataclass(frozen=True)
class MovedMode:
    """A mode the verdict loses (``eigenvalue`` as ``[re, im]``) and the states (0-based) it lives in."""

    eigenvalue: list[float]
    states: list[int]


@dataclass(frozen=True)
class ExtendedRun:
    """The staircase of one extended-precision run (:mod:`~armrank.core.linear.certify`) at ``digits`` digits."""

    digits: int
    dim: int
    blocks: list[int]
    margin: float | None
    neglected: float | None
    scale: float


@dataclass(frozen=True)
class Extended:
    """Why float64's staircase was not enough (``why``), its dimension (``float64_dim``), a ``note`` and, when the
    model could be evaluated in mpmath, the point as evaluated, each run and the modes at 50 digits (else ``None``)."""

    why: list[str]
    float64_dim: int
    note: str
    point: str | None = None
    runs: list[ExtendedRun] | None = None
    modes: list[list[float]] | None = None


@dataclass(frozen=True)
class PriorVerdict:
    """The verdict before the input's precision re-decided it."""

    rank: int
    decision: str | None


@dataclass(frozen=True)
class InputPrecision:
    """The verdict at the input's precision (module :mod:`~armrank.core.linear.inputs`): the inputs known to 16
    digits (``inexact``; ``failed``: not propagated), the round-off part and the whole ``perturbation`` delta, the
    ``decisive`` upper bound of the distance, whether the verdict ``holds`` and is ``proved`` to; when it does not
    hold, the verdict ``before`` and the dimension and modes within delta."""

    inexact: tuple[str, ...]
    failed: tuple[str, ...]
    roundoff: float
    perturbation: float
    decisive: float | None
    holds: bool
    proved: bool
    before: PriorVerdict | None = None
    dim: int | None = None
    modes: list[list[float]] | None = None


@dataclass(frozen=True)
class RankDetails:
    """A rank test's own numbers (module :mod:`~armrank.core.linear.rank`): which test decided (``decided_by``) and
    how (``decision``, one of :data:`~armrank.core.linear.rank.DECISIONS`), the three tests, the distance bracket,
    the modes lost, the extended-precision runs and the input-precision check.  A bare Kalman test
    (:func:`~armrank.core.linear.rank.svd_rank`) has none of them."""

    decided_by: str | None = None
    decision: str | None = None
    staircase: StaircaseTest | None = None
    pbh: Pbh | None = None
    kalman_svd: KalmanTest | None = None
    distance: Distance | None = None
    modes_moved: list[MovedMode] | None = None
    extended: Extended | None = None
    input_precision: InputPrecision | None = None


@dataclass(frozen=True)
class OriginProbe:
    """Whether ``-W^-1 X H(z1)`` (eq. 24) is bounded near ``z1 = 0``: its largest norm at each radius, ``X(0)``,
    ``bounded`` (``X(0) = 0``) and, when bounded, the spread of its norm over directions at ``|z1| = 1e-6``."""

    radii: list[float]
    max_norm_per_radius: list[float]
    X0: np.ndarray
    bounded: bool
    direction_spread: float | None


@dataclass(frozen=True)
class TechniqueExtras:
    """What a technique computes beside ``A0, B0, D0`` (not in the JSON): the linear technique's ``G0 = dX/dz1(q0)``
    (eq. 15), the modified linear technique's treatment of ``H(z1)`` (eq. 26) and its probe at the origin, the
    linearization's change of ``A0`` at ``u = 0`` (eq. 5) and the reference's acceleration ``W0^-1 (u0 - X(q0))``."""

    G0: np.ndarray | None = None
    h_treatment: str | None = None
    h_at_origin: OriginProbe | None = None
    max_abs_diff_A0_at_u_zero: float | None = None
    acceleration_at_point: np.ndarray | None = None
