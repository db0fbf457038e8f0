"""Verdicts at the input's precision: how far the inputs, as typed, let ``A0, B0, D0`` move.

A typed decimal (``0.5``, ``1.5707963267948966``), a float found by a solver or read from a grid or a URDF
is known to one unit in its 16th digit: relative ``eps = 2^-52``.  Integers, ``pi`` and their arithmetic
(``pi/2``, ``1/3``) are exact, and so is a parameter whose value is a whole number.  A verdict of full
rank stands only if every arm within that precision of the input has it:

``delta = sum over inexact inputs x of eps |x| ||d[A0 B0]/dx||_2  +  (N + m) eps ||[A0 B0]||_2``

(``[A0; D0]`` for observability), the derivatives taken by forward differences of the technique
itself (a step of 1e-6 of the input: a relative error of about 1e-6 in a number written to two digits), the last
term the round-off of computing ``A0, B0`` in float64.  The decisive number is an
upper bound of the distance to losing rank, ``min(PBH margin, distance bracket's upper bound)``
(a ``sigma_min([A0 - sI, B0])`` at some ``s``).  When it is at or below ``delta``, an arm within the
input's precision is uncontrollable (unobservable, on the dual pair): the verdict becomes *deficient at
the input's precision*, and its rank counts the singular values at or below ``delta`` at each
eigenvalue (:func:`~armrank.core.linear.rank.at_input_precision`).

The derivatives cost one technique evaluation per inexact input (central differences cost two: half of
``armrank analyze planar-chain --n 30``'s probes, for digits it does not print), so they are taken only where
the decisive number is below :data:`PROBE` times ``||[A0 B0]||``: above it no input within 16 digits
reaches it unless ``A0`` moves by more than ``PROBE / (eps k) ~ 4e9 / k`` times its own size per
relative change of one of the ``k`` inputs.

The probe runs the technique itself at the moved inputs with :data:`~armrank.core.linear.options.PROBE` (float64
only, no rank tests): only those runs' ``A0, B0, D0`` are read.  A technique never probes (the analysis does,
:func:`~armrank.core.analysis.analyze.at_input_precision`), so a probe's run cannot probe again.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from armrank.core.linear.clear import CLEAR, is_clear
from armrank.core.linear.options import PROBE as PROBE_OPTIONS
from armrank.core.linear.rank import decisive
from armrank.core.linear.registry import TechniqueFn
from armrank.core.linear.result import TechniqueResult
from armrank.core.model.io import IO
from armrank.core.model.numeric import NumericChainModel, evaluate_together
from armrank.core.model.protocol import ArmDynamics
from armrank.core.operating.point import OperatingPoint, operating_point

EPS = float(np.finfo(float).eps)
PROBE = CLEAR  # decisive number / ||[A0 B0]|| at or below which the inputs' perturbation is propagated (module clear)
STEP = 1e-6  # relative step of the forward differences


@dataclass(frozen=True)
class Inexact:
    """One input known to float64 only: its name (``q1``, ``m2``), value and uncertainty ``eps |value|``."""

    name: str
    value: float
    uncertainty: float


@dataclass(frozen=True)
class Perturbation:
    """What the inputs' precision allows: ``||d[A0 B0]||`` (``controllability``) and ``||d[A0; D0]||``
    (``observability``), each with the round-off of ``A0, B0, D0`` in float64 included (``roundoff_*``);
    ``inexact`` the inputs that contributed, ``failed`` the ones whose probe could not be evaluated."""

    controllability: float
    observability: float
    roundoff_controllability: float
    roundoff_observability: float
    inexact: tuple[str, ...]
    failed: tuple[str, ...] = ()


def inexact_inputs(model: ArmDynamics, point: OperatingPoint) -> list[Inexact]:
    """The coordinates of the point and the parameter values known to float64 only."""
    out = []
    for i, v in enumerate(np.asarray(point.q, dtype=float)):
        exact = point.exact is not None and point.exact[i].exact
        if v != 0.0 and not exact:
            out.append(Inexact(f"q{i + 1}", float(v), EPS * abs(float(v))))
    for name, v in model.param_values().items():
        v = float(v)
        if v != round(v):
            out.append(Inexact(name, v, EPS * abs(v)))
    return out


def _pair_norm(A: np.ndarray, B: np.ndarray) -> float:
    M = np.hstack([A, B]) if B.size else A
    return float(np.linalg.norm(M, 2)) if M.size else 0.0


def _largest_singular_value(M: np.ndarray) -> float:
    """``||M||_2`` of a derivative, for the sum of :func:`perturbations` (written to two digits): the square root of
    the largest eigenvalue of the Gram matrix of its nonzero rows or columns, whichever are fewer (relative error
    about ``N eps``; the rows of ``dA, dB`` for the positions are zero), at half the cost of its SVD."""
    M = M[np.any(M != 0, axis=1)]
    M = M[:, np.any(M != 0, axis=0)]
    if M.size == 0:
        return 0.0
    G = M @ M.T if M.shape[0] <= M.shape[1] else M.T @ M
    return float(np.sqrt(max(float(np.linalg.eigvalsh(G)[-1]), 0.0)))


def needs_probe(r: TechniqueResult) -> bool:
    """Whether the inputs' precision may matter to a verdict of ``r``: a full one close to losing rank, or one
    that float64 could not settle (extended precision then decided the pair as evaluated, or nothing did)."""
    if not r.applicable:
        return False
    A, B, D = r.system()
    for t, (P, Q) in zip(r.tests(), ((A, B), (A.T, D.T)), strict=True):
        ub = decisive(t)
        if t.full and ub is not None and not is_clear(ub, _pair_norm(P, Q)):
            return True
        if t.details.decision not in (None, "float64 staircase"):
            return True
    return False


def perturbation(run: TechniqueFn, model: ArmDynamics, point: OperatingPoint, io: IO, r: TechniqueResult) -> Perturbation:
    """``delta`` for both tests of ``r``: the technique ``run`` at each inexact input moved by ``STEP``
    (relative), with ``options=PROBE`` (float64 only, the matrices without their rank tests)."""
    return perturbations([(run, r)], model, point, io)[0]


def perturbations(probed: Sequence[tuple[TechniqueFn, TechniqueResult]], model: ArmDynamics, point: OperatingPoint,
                  io: IO) -> list[Perturbation]:
    """:func:`perturbation` of several techniques at once, in the same order of inputs: each moved input's model and
    operating point are built once and shared by every technique, so the model is evaluated there once (its
    evaluations are cached on the model) instead of once per technique.  The moved models of a numeric chain are
    evaluated together (:func:`~armrank.core.model.numeric.evaluate_together`), :func:`_together` inputs at a time,
    then dropped.  ``armrank analyze planar-chain --n 30`` probes 121 inputs for four techniques: 121 evaluations
    of the 30-link chain in five passes, 484 runs of the techniques on them."""
    sums = [_Sums.of(r) for _, r in probed]

    def failed(x: Inexact) -> None:
        for acc in sums:
            acc.failed.append(x.name)

    xs = inexact_inputs(model, point)
    per = _together(model)
    for k in range(0, len(xs), per):
        moved: list[tuple[Inexact, float, ArmDynamics]] = []
        for x in xs[k:k + per]:
            h = STEP * max(abs(x.value), 1.0 if _is_coordinate(x) else 0.0)
            try:
                moved.append((x, h, model if _is_coordinate(x) else model.with_params({x.name: x.value + h})))
            except Exception:  # noqa: BLE001 - a value out of a spec's range: that input is not propagated
                failed(x)
        if isinstance(model, NumericChainModel):
            evaluate_together([m for _, _, m in moved if m is not model and isinstance(m, NumericChainModel)], point.q)
        for x, h, m in moved:
            try:
                at = _moved_point(m, point, io, x, x.value + h)
            except Exception:  # noqa: BLE001 - a probe off a singular W: that input is not propagated
                failed(x)
                continue
            for (run, r), acc in zip(probed, sums, strict=True):
                try:
                    hi = run(m, at, io, options=PROBE_OPTIONS).system()
                except Exception:  # noqa: BLE001 - as above, for this technique
                    acc.failed.append(x.name)
                    continue
                dA, dB, dD = ((b - a) / h for a, b in zip(r.system(), hi, strict=True))
                acc.dc += x.uncertainty * _largest_singular_value(np.hstack([dA, dB]))
                acc.do += x.uncertainty * _largest_singular_value(np.vstack([dA, dD]))
                acc.names.append(x.name)
    return [acc.result() for acc in sums]


TOGETHER_BYTES = 64 * 2**20  # the moved models' evaluations held at once (dW/dq: 8 n^3 bytes each)


def _together(model: ArmDynamics) -> int:
    """How many inputs are probed together: their moved models' evaluations within :data:`TOGETHER_BYTES`."""
    return max(1, TOGETHER_BYTES // (8 * model.n ** 3))


@dataclass
class _Sums:
    """One technique's running sums of :func:`perturbations`."""

    round_c: float
    round_o: float
    dc: float = 0.0
    do: float = 0.0
    names: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)

    @classmethod
    def of(cls, r: TechniqueResult) -> _Sums:
        A, B, D = r.system()
        N, m, p = A.shape[0], B.shape[1], D.shape[0]
        return cls((N + m) * EPS * _pair_norm(A, B), (N + p) * EPS * _pair_norm(A.T, D.T))

    def result(self) -> Perturbation:
        return Perturbation(self.dc + self.round_c, self.do + self.round_o, self.round_c, self.round_o, tuple(self.names),
                            tuple(self.failed))


def _is_coordinate(x: Inexact) -> bool:
    return x.name.startswith("q") and x.name[1:].isdigit()


def _moved_point(model: ArmDynamics, point: OperatingPoint, io: IO, x: Inexact, value: float) -> OperatingPoint:
    """The operating point of ``model`` (moved already, for a parameter) with input ``x`` at ``value``."""
    if not _is_coordinate(x):
        return operating_point(model, point.q, io, "probe")
    q = np.array(point.q, dtype=float)
    q[int(x.name[1:]) - 1] = value
    return operating_point(model, q, io, "probe")
