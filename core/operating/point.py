"""Operating points: where a technique evaluates the model, and the input that holds it there."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from armrank.core.errors import InputError
from armrank.core.model.io import IO, actuation_matrix, motor_torques
from armrank.core.model.protocol import ArmDynamics
from armrank.core.numbers import Number, parse_number

HOLD_TOL = 1e-9


@dataclass
class OperatingPoint:
    """``z = (q, 0)`` with joint input ``u`` (length n, zero on joints without a motor).

    ``equilibrium`` is true when ``X(q) = u`` exactly (to HOLD_TOL) with u supported on the
    actuated joints; ``free_equilibrium`` when it is one with ``u = 0`` (the paper's eq. 5).
    ``exact`` holds the coordinates as typed (``pi/2`` stays pi/2 for an evaluation at more than
    float64 precision); it is ``None`` for points found by a numerical solve (equilibria).
    """

    label: str
    q: np.ndarray
    u: np.ndarray
    X: np.ndarray
    equilibrium: bool
    free_equilibrium: bool
    warnings: list[str] = field(default_factory=list)
    exact: tuple[Number, ...] | None = None


def q_pattern(n: int) -> str:
    """The allowed form of a point of ``n`` joints: ``q=v1``, ``q=v1,v2``, ``q=v1,v2,v3``, ``q=v1,...,v6`` (the TUI's point dialog says the same)."""
    return "q=" + (",".join(f"v{i}" for i in range(1, n + 1)) if n <= 3 else f"v1,...,v{n}")


def operating_point(model: ArmDynamics, q, io: IO, label: str | None = None,
                    exact: tuple[Number, ...] | None = None) -> OperatingPoint:
    """The point ``q`` with the input that holds it, ``u0 = X(q)``, where the motors can supply it."""
    q = np.asarray(q, dtype=float)
    if q.shape != (model.n,):
        raise InputError("at", f"operating point has {q.size} coordinates, the arm has {model.n} joints",
                         q_pattern(model.n))
    if not np.all(np.isfinite(q)):
        raise InputError("at", "operating point must be finite numbers")
    X = model.eval(q).X
    scale = max(1.0, float(np.abs(X).max()))
    X = np.where(np.abs(X) <= 1e-13 * scale, 0.0, X) + 0.0  # round-off at exact equilibria (cos(pi/2))
    # the motors supply generalized forces S tau (S: motor torques -> generalized forces); the point is
    # held when the torques tau = S^-1 X that balance gravity vanish on the motors that are absent
    tau = motor_torques(model, X)
    tau = np.where(np.abs(tau) <= 1e-13 * scale, 0.0, tau)
    passive = [j for j in range(model.n) if j not in io.actuated]
    unheld = [j for j in passive if abs(tau[j]) > HOLD_TOL * scale]
    tau[passive] = 0.0
    u = actuation_matrix(model) @ tau + 0.0  # no negative zeros in reports
    u = np.where(np.abs(u) <= 1e-13 * scale, 0.0, u) + 0.0
    free = bool(np.all(np.abs(X) <= HOLD_TOL * scale))
    label = label or ("origin" if not np.any(q) else "q=" + ",".join(f"{v:g}" for v in q))
    op = OperatingPoint(label, q, u, X, equilibrium=not unheld, free_equilibrium=free, exact=exact)
    xs = _vec(X)
    if unheld:
        op.warnings.append(
            f"{label} is not an equilibrium and cannot be held: X(q) = {xs} needs torque/force at joint(s) "
            f"{', '.join(str(j + 1) for j in unheld)}, which have no motor; the techniques are evaluated "
            f"there with u0 = {_vec(u)} (the motors' share) and describe a moving arm"
        )
    elif not free:
        op.warnings.append(
            f"{label} is not an equilibrium at u = 0 (the paper's eq. 5 evaluates at z = 0, u = 0): "
            f"X(q) = {xs}; the input u0 = X(q) = {_vec(u)} holds the arm there, and armrank linearizes about (q, 0, u0)"
        )
    return op


def held_inputs(model: ArmDynamics, X: np.ndarray, io: IO) -> tuple[np.ndarray, np.ndarray]:
    """:func:`operating_point`'s ``u0`` and equilibrium flag for a stack of points, from their gravity
    vectors ``X`` (shape ``(N, n)``): the same rules, vectorized over the points (sweeps)."""
    X = np.asarray(X, dtype=float)
    scale = np.maximum(1.0, np.abs(X).max(axis=1, initial=0.0))[:, None]
    X = np.where(np.abs(X) <= 1e-13 * scale, 0.0, X) + 0.0
    S = actuation_matrix(model)
    tau = X.copy() if model.actuation is None else np.linalg.solve(S, X.T).T
    tau = np.where(np.abs(tau) <= 1e-13 * scale, 0.0, tau)
    passive = [j for j in range(model.n) if j not in io.actuated]
    unheld = (np.abs(tau[:, passive]) > HOLD_TOL * scale).any(axis=1) if passive else np.zeros(X.shape[0], dtype=bool)
    tau[:, passive] = 0.0
    u = tau @ S.T + 0.0
    return np.where(np.abs(u) <= 1e-13 * scale, 0.0, u) + 0.0, ~unheld


@dataclass(frozen=True)
class Origin:
    """``--at origin``: every joint at zero (exact)."""

    def __str__(self) -> str:
        return "origin"


@dataclass(frozen=True)
class Configuration:
    """``--at q=v1,...,vn``: the coordinates as typed (``pi/2`` stays exact, a decimal is a measurement)."""

    q: tuple[Number, ...]

    def __str__(self) -> str:
        return "q=" + ",".join(x.text for x in self.q)


@dataclass(frozen=True)
class Equilibrium:
    """``--at equilibrium:K``: the K-th equilibrium as ``armrank equilibria`` lists it."""

    index: int

    def __str__(self) -> str:
        return f"equilibrium:{self.index}"


At = Origin | Configuration | Equilibrium
AT_GRAMMAR = "origin | equilibrium:K | q=v1,v2,..."


def parse_point(text: str | At) -> At:
    """The operating point ``text`` names (``origin | q=v1,...,vn | equilibrium:K``), read once; the number of
    coordinates is checked against the arm by :func:`point_at`."""
    if isinstance(text, Origin | Configuration | Equilibrium):
        return text
    if not isinstance(text, str):
        raise InputError("at", f"{text!r} is not an operating point", AT_GRAMMAR)
    s = text.strip()
    if s == "origin":
        return Origin()
    if s.startswith("q="):
        return Configuration(parse_coordinates(s))
    if s.startswith("equilibrium:"):
        k = s.split(":", 1)[1].strip()
        if not k.isdigit():
            raise InputError("at", f"bad equilibrium index in {text!r}", "equilibrium:K with K from `armrank equilibria`")
        return Equilibrium(int(k))
    raise InputError("at", f"cannot read {text!r}", AT_GRAMMAR)


def point_at(at: At, model: ArmDynamics, io: IO) -> OperatingPoint:
    """The operating point ``at`` of ``model`` with the input that holds it (typed coordinates kept exact)."""
    if isinstance(at, Origin):
        zero = tuple(Number("0", 0.0) for _ in range(model.n))
        return operating_point(model, np.zeros(model.n), io, "origin", exact=zero)
    if isinstance(at, Configuration):
        if len(at.q) != model.n:
            raise InputError("at", f"operating point has {len(at.q)} coordinates, the arm has {model.n} joints",
                             q_pattern(model.n))
        return operating_point(model, np.array([x.value for x in at.q]), io, exact=at.q)
    from armrank.core.operating.equilibria import find_equilibria

    eqs = find_equilibria(model, io)
    if not eqs.points:
        raise InputError("at", f"no isolated equilibria listed for {model.name}: {eqs.message}")
    k = at.index
    if not 0 <= k < len(eqs.points):
        raise InputError("at", f"equilibrium index {k} out of range", f"0..{len(eqs.points) - 1}")
    p = eqs.points[k]
    return operating_point(model, p.q, io, f"equilibrium:{k} ({p.label})", exact=p.exact)


def parse_at(text: str | At, model: ArmDynamics, io: IO) -> OperatingPoint:
    """``point_at(parse_point(text), ...)``: the point a text names on ``model``."""
    return point_at(parse_point(text), model, io)


def parse_coordinates(text: str) -> tuple[Number, ...]:
    """The coordinates of ``q=v1,...,vn``, each a typed number; an empty one is refused, not skipped."""
    parts = text.strip().removeprefix("q=").split(",")
    allowed = "q=v1,...,vn with numbers or pi expressions, one per joint"
    out = []
    for i, part in enumerate(parts):
        if not part.strip():
            raise InputError("at", f"cannot read {text!r}: coordinate {i + 1} is empty", allowed)
        try:
            out.append(parse_number(part, "at"))
        except InputError as e:
            raise InputError("at", f"cannot read {text!r}: coordinate {i + 1}: {e.message}", allowed) from None
    return tuple(out)


def exact_text(x: float, denominators: int = 12) -> str:
    """``x`` as an exact expression when it is a multiple ``k pi / d`` (``d <= denominators``) to 12 digits
    (``1.5707963267948966`` -> ``pi/2``), a whole number as itself, else its shortest decimal."""
    from fractions import Fraction

    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    f = Fraction(x / np.pi).limit_denominator(denominators)
    if f != 0 and abs(float(f) * np.pi - x) <= 1e-12 * abs(x):
        k, d = f.numerator, f.denominator
        head = "pi" if k == 1 else "-pi" if k == -1 else f"{k}*pi"
        return head if d == 1 else f"{head}/{d}"
    return repr(float(x))


def exact_hint(q) -> str:
    """The point ``q`` as a user would type it exactly: ``q=pi/2,-pi/2``."""
    return "q=" + ",".join(exact_text(float(v)) for v in np.asarray(q, dtype=float))


def _vec(v: np.ndarray) -> str:
    return "[" + ", ".join(f"{x:.6g}" for x in v) + "]"
