"""Verdicts at the input's precision: how far the inputs, as typed, let ``A0, B0, D0`` move.

A typed decimal (``0.5``, ``1.5707963267948966``), a float found by a solver or read from a grid or a URDF
is known to one unit in its 16th digit: relative ``eps = 2^-52``.  Integers, ``pi`` and their arithmetic
(``pi/2``, ``1/3``) are exact, and so is a parameter whose value is a whole number.  A verdict of full
rank stands only if every arm within that precision of the input has it:

``delta = sum over inexact inputs x of eps |x| ||d[A0 B0]/dx||_2  +  (N + m) eps ||[A0 B0]||_2``

(``[A0; D0]`` for observability), the derivatives taken by central differences of the technique
itself, the last term the round-off of computing ``A0, B0`` in float64.  The decisive number is an
upper bound of the distance to losing rank, ``min(PBH margin, distance bracket's upper bound)``
(a ``sigma_min([A0 - sI, B0])`` at some ``s``).  When it is at or below ``delta``, an arm within the
input's precision is uncontrollable (unobservable, on the dual pair): the verdict becomes *deficient at
the input's precision*, and its rank counts the singular values at or below ``delta`` at each
eigenvalue (:func:`~armrank.core.linear.rank.at_input_precision`).

The derivatives cost ``2`` technique evaluations per inexact input, so they are taken only where
the decisive number is below :data:`PROBE` times ``||[A0 B0]||``: above it no input within 16 digits
reaches it unless ``A0`` moves by more than ``PROBE / (eps k) ~ 4e9 / k`` times its own size per
relative change of one of the ``k`` inputs.

The probe runs the technique itself at the moved inputs with :data:`~armrank.core.linear.options.PROBE` (float64
only, no rank tests): only those runs' ``A0, B0, D0`` are read.  A technique never probes (the analysis does,
:func:`~armrank.core.analysis.analyze.at_input_precision`), so a probe's run cannot probe again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from armrank.core.linear.clear import CLEAR, is_clear
from armrank.core.linear.options import PROBE as PROBE_OPTIONS
from armrank.core.linear.rank import decisive
from armrank.core.linear.registry import TechniqueFn
from armrank.core.linear.result import TechniqueResult
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics
from armrank.core.operating.point import OperatingPoint, operating_point

EPS = float(np.finfo(float).eps)
PROBE = CLEAR  # decisive number / ||[A0 B0]|| at or below which the inputs' perturbation is propagated (module clear)
STEP = 1e-6  # relative step of the central differences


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
    """``delta`` for both tests of ``r``: the technique ``run`` at each inexact input moved by ``+-STEP``
    (relative), with ``options=PROBE`` (float64 only, the matrices without their rank tests)."""
    A, B, D = r.system()
    N, m, p = A.shape[0], B.shape[1], D.shape[0]
    round_c = (N + m) * EPS * _pair_norm(A, B)
    round_o = (N + p) * EPS * _pair_norm(A.T, D.T)
    dc = do = 0.0
    names, failed = [], []
    for x in inexact_inputs(model, point):
        h = STEP * max(abs(x.value), 1.0 if x.name.startswith("q") else 0.0)
        try:
            lo, hi = (_system(run, model, point, io, x, x.value + s * h) for s in (-1.0, 1.0))
        except Exception:  # noqa: BLE001 - a probe off a singular W or out of a spec's range: that input is not propagated
            failed.append(x.name)
            continue
        dA, dB, dD = ((b - a) / (2 * h) for a, b in zip(lo, hi, strict=True))
        dc += x.uncertainty * _pair_norm(dA, dB)
        do += x.uncertainty * _pair_norm(dA.T, dD.T)
        names.append(x.name)
    return Perturbation(dc + round_c, do + round_o, round_c, round_o, tuple(names), tuple(failed))


def _system(run: TechniqueFn, model: ArmDynamics, point: OperatingPoint, io: IO, x: Inexact,
            value: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(A0, B0, D0)`` of ``run`` with input ``x`` at ``value``, float64 only and without distances."""
    if x.name.startswith("q") and x.name[1:].isdigit():
        q = np.array(point.q, dtype=float)
        q[int(x.name[1:]) - 1] = value
        m, at = model, operating_point(model, q, io, "probe")
    else:
        m = model.with_params({x.name: value})
        at = operating_point(m, point.q, io, "probe")
    return run(m, at, io, options=PROBE_OPTIONS).system()
