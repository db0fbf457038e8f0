"""Equilibria of an arm: where ``X(q) = u`` can hold it at rest (Lee 2005, eqs. 38-41).

The *free* equilibria (motors off, ``u = 0``) solve ``X(q) = 0``.  For the arms armrank builds,
``X`` is the gradient of a potential that separates in the link directions: the sines and
cosines in ``X`` have linear arguments ``phi = T q + c`` (for example ``q1``, ``q1 + q2``), and
``X = T^T G(phi)`` with each ``G_k`` depending on ``phi_k`` alone.  Each ``G_k = 0`` is solved on
one period (two roots, "down" where the potential has a minimum along ``phi_k``, "up" where it has
a maximum), which gives Lee's eight equilibria for three links and ``2^n`` for an ``n``-link
chain; past :data:`CAP` only the first ones are listed and the count is given.

Which configurations can be *held* depends on the motors: with every joint actuated, any
``q`` (``u0 = X(q)``); with some joints passive, the family ``X_j(q) = 0`` for each passive ``j``
(dimension = number of motors where the passive equations are independent); with none,
only the free equilibria.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from armrank.core.model.io import IO, actuation_matrix
from armrank.core.model.protocol import ArmDynamics, has_expressions
from armrank.core.model.symbolic import ArmModel
from armrank.core.numbers import Number

CAP = 64  # most points listed; beyond it the count is reported


@dataclass
class EqPoint:
    """One equilibrium: ``q`` (float64) and its label; ``exact`` the same coordinates as typed numbers when
    every link direction sits at a multiple of pi/2 (gravity torques ``a cos phi`` or ``b sin phi``: the
    hanging and upright points), so a rank decision at it is made at the point itself, not at its doubles."""

    q: np.ndarray
    label: str
    exact: tuple[Number, ...] | None = None


@dataclass
class Equilibria:
    """The free equilibria (``X(q) = 0``) found, and what the actuation can hold.

    ``count`` is the number of free equilibria per period of the joint angles (None when there
    are infinitely many or they were not enumerated); ``isolated`` says whether the listed points
    are isolated solutions of ``X(q) = 0``; ``held`` describes the configurations the motors can
    hold (all, a family, or only the free equilibria).
    """

    points: list[EqPoint]
    count: int | None
    isolated: bool
    message: str
    held: str = ""
    family_dim: int | None = None
    free_coordinates: list[str] = field(default_factory=list)  # directions X(q) does not depend on, e.g. 'q1'


def find_equilibria(model: ArmDynamics, io: IO | None = None) -> Equilibria:
    if not has_expressions(model):  # a numeric chain (URDF, or --engine numeric/auto past the threshold)
        from armrank.core.errors import InputError

        raise InputError("at", f"equilibria are enumerated from the symbolic X(q); {model.name!r} was built by the numeric engine",
                         "equilibrium:K with the symbolic engine, or a typed point q=v1,...,vn")
    io = io or IO.default(model.n)
    n = model.n
    Xn = model.numeric(model.X).applyfunc(lambda e: sp.nsimplify(e, rational=False) if e.is_number else e)
    sep = _separate(model, Xn)
    passive = [j for j in range(n) if j not in io.actuated]
    if sep is None:
        pts, count, isolated, free = [], None, False, []
        core = ("X(q) is not of the separable form the enumerator handles "
                "(sines and cosines of independent linear combinations of the rotational joints, prismatic joints absent from X); "
                "pick a point with --at q=...")
    else:
        pts, count, isolated, free, core = _enumerate(model, sep)
    S = model.actuation  # motor torques -> generalized forces; the motors balance S^-1 X
    held, dim = _held(model, Xn if S is None else (S.inv() * Xn).applyfunc(sp.expand), io, passive, pts)
    return Equilibria(pts, count, isolated, core + " " + held, held, dim, free)


# ----------------------------------------------------------------------------- separation

def _linear_part(arg: sp.Expr, q: list[sp.Symbol]):
    """``arg = row . q + c`` with rational row, or None."""
    row = []
    for s in q:
        c = sp.diff(arg, s)
        if not c.is_number:
            return None
        row.append(sp.nsimplify(c))
    c0 = sp.simplify(arg - sum(r * s for r, s in zip(row, q, strict=True)))
    if c0.free_symbols:
        return None
    return row, c0


def _separate(model: ArmModel, Xn: sp.Matrix):
    """Find ``T`` with ``X = T^T G(T q)`` and each ``G_k`` a function of ``phi_k`` alone."""
    q = model.q
    n = len(q)
    forms: list[list] = []
    for e in Xn:
        for a in e.atoms(sp.sin, sp.cos):
            lp = _linear_part(a.args[0], q)
            if lp is None:
                return None
            row = lp[0]
            first = next((x for x in row if x != 0), None)
            if first is None:
                continue
            if first < 0:
                row = [-x for x in row]
            if row not in forms and [-x for x in row] not in forms:
                forms.append(row)
    # prismatic coordinates must not appear outside trigonometric arguments (X polynomial in them)
    trig_free = Xn.applyfunc(lambda e: e.replace(lambda x: isinstance(x, (sp.sin, sp.cos)), lambda x: sp.Symbol("_t")))
    for _j, s in enumerate(q):
        if any(s in e.free_symbols for e in trig_free):
            return None
    # link order: a chain's directions are q1, q1 + q2, ... (relative) or q1, q2, ... (absolute)
    forms.sort(key=lambda r: (max(j for j, x in enumerate(r) if x != 0), [abs(x) for x in r]))
    rows = list(forms)
    # complete with unit vectors for coordinates no form involves (free directions)
    M = sp.Matrix(rows) if rows else sp.zeros(0, n)
    if M.rows and M.rank() != M.rows:
        return None
    for j in range(n):
        if len(rows) == n:
            break
        cand = sp.Matrix(rows + [[1 if k == j else 0 for k in range(n)]])
        if cand.rank() == len(rows) + 1:
            rows.append([1 if k == j else 0 for k in range(n)])
    if len(rows) > n:
        return None
    T = sp.Matrix(rows)
    if T.rank() < n:
        return None
    phi = list(sp.symbols(f"_phi1:{n + 1}", real=True))
    qsub = dict(zip(q, T.inv() * sp.Matrix(phi), strict=True))
    G = (T.T.inv() * Xn.xreplace(qsub)).applyfunc(lambda e: sp.expand(sp.expand_trig(sp.expand(e))) if e != 0 else e)
    # collapse sin/cos of sums back: evaluate G_k numerically along phi_k only
    for k, gk in enumerate(G):
        if gk.free_symbols - {phi[k]}:
            gk2 = sp.simplify(gk)
            if gk2.free_symbols - {phi[k]}:
                return None
            G[k] = gk2
    return T, phi, G, len(forms)


def _quarter_turns(gk: sp.Expr, ph: sp.Symbol) -> bool:
    """Whether ``G_k = a cos phi`` or ``b sin phi`` exactly (no constant): its roots are multiples of pi/2."""
    e = sp.expand(gk)
    a, b = e.coeff(sp.cos(ph)), e.coeff(sp.sin(ph))
    rest = sp.expand(e - a * sp.cos(ph) - b * sp.sin(ph))
    return rest == 0 and not (a.has(ph) or b.has(ph)) and (a == 0) != (b == 0)


def _roots(gk: sp.Expr, ph: sp.Symbol) -> list[tuple[float, str]] | None:
    """Roots of ``G_k(phi) = a cos phi + b sin phi + c`` on (-pi, pi], with 'down'/'up'; None: identically 0."""
    f = sp.lambdify(ph, gk, "math")
    a = (f(0.0) - f(math.pi)) / 2
    c = (f(0.0) + f(math.pi)) / 2
    b = f(math.pi / 2) - c
    for t in (0.3, 1.7, -2.2):  # the form must be exact
        if abs(a * math.cos(t) + b * math.sin(t) + c - f(t)) > 1e-9 * (1 + abs(a) + abs(b) + abs(c)):
            raise ValueError("not of the form a cos + b sin + c")
    r = math.hypot(a, b)
    scale = 1.0 + abs(c)
    if r <= 1e-12 * scale and abs(c) <= 1e-12:
        return None
    if r <= 1e-12 * scale or abs(c) > r:
        return []
    base = math.atan2(b, a)  # a cos + b sin = r cos(phi - base)
    d = math.acos(max(-1.0, min(1.0, -c / r)))
    out: list[tuple[float, str]] = []
    for phi0 in (base + d, base - d):
        p = math.remainder(phi0, 2 * math.pi)
        if p <= -math.pi + 1e-12:
            p += 2 * math.pi
        if any(abs(p - o[0]) < 1e-9 for o in out):
            continue
        dG = -a * math.sin(p) + b * math.cos(p)  # d G_k / d phi = second derivative of the potential
        out.append((p, "down" if dG > 0 else ("up" if dG < 0 else "flat")))
    out.sort(key=lambda t: (t[1] != "down", t[0]))
    return out


def _enumerate(model: ArmModel, sep):
    T, phi, G, nforms = sep
    n = model.n
    per: list[list[tuple[float, str]]] = []
    free: list[int] = []
    constant_nonzero: list[int] = []
    quarter = True  # every root a multiple of pi/2 (then the points are exact)
    try:
        for k in range(n):
            r = _roots(G[k], phi[k])
            if r is not None and r:
                quarter = quarter and _quarter_turns(G[k], phi[k])
            if r is None:
                per.append([(0.0, "any")])
                free.append(k)
            elif not r:
                constant_nonzero.append(k)
                per.append([])
            else:
                per.append(r)
    except ValueError:
        return [], None, False, [], "X(q) is not a sum of sines and cosines the enumerator can solve; pick a point with --at q=..."
    Tf = np.array(T.tolist(), dtype=float)
    Tinv = np.linalg.inv(Tf)
    c = np.zeros(n)
    if constant_nonzero:
        names = ", ".join(_form_name(T.row(k)) for k in constant_nonzero)
        return [], 0, True, [], (f"X(q) = 0 has no solution: the gravity term along {names} never vanishes "
                                 f"(X = {_fmt_X(model)}), so the arm has no equilibrium with the motors off.")
    count = 1
    for r in per:
        count *= len(r)
    pts = []
    Tinv_exact = T.inv() if quarter else None
    for combo in itertools.islice(itertools.product(*per), CAP):
        ph = np.array([x[0] for x in combo])
        qv = Tinv @ (ph - c)
        qv = np.array([_wrap(v) if model.joint_types[j] == "R" else v for j, v in enumerate(qv)]) + 0.0
        words = [x[1] for k, x in enumerate(combo) if k not in free]
        label = "-".join(words) if words else "any"
        exact = _exact_point(Tinv_exact, ph, model.joint_types) if Tinv_exact is not None else None
        if exact is not None:
            qv = np.array([x.value for x in exact]) + 0.0
        pts.append(EqPoint(qv, label, exact))
    isolated = not free
    if free:
        coords = ", ".join(_form_name(T.row(k)) for k in free)
        msg = (f"X(q) = 0 leaves {coords} free (no gravity torque depends on it): the free equilibria are not isolated; "
               f"listed with {'it' if len(free) == 1 else 'them'} at 0.")
        count_out = None
    else:
        msg = (f"{count} free equilibria (X(q) = 0, motors off)"
               + (f"; the first {CAP} are listed" if count > CAP else "")
               + ", each link direction at a root of its gravity torque (down: potential minimum, up: maximum).")
        count_out = count
    return pts, count_out, isolated, [_form_name(T.row(k)) for k in free], msg


def _exact_point(Tinv: sp.Matrix, ph: np.ndarray, joint_types) -> tuple[Number, ...] | None:
    """``q = T^-1 phi`` exactly, each ``phi_k`` a multiple of pi/2, the revolute joints wrapped to (-pi, pi]."""
    quarters = [round(float(p) / (math.pi / 2)) for p in ph]
    if any(abs(float(p) - k * math.pi / 2) > 1e-9 for p, k in zip(ph, quarters, strict=True)):
        return None
    out = []
    for j in range(Tinv.rows):
        r = sp.Rational(sum((Tinv[j, k] * sp.Rational(quarters[k], 2) for k in range(Tinv.cols)), sp.Integer(0)))  # units of pi
        if joint_types[j] == "R":
            r = r - 2 * sp.floor((r + 1) / 2)  # into [-1, 1)
            if r == -1:
                r = sp.Integer(1)
        elif r != 0:
            return None  # a prismatic coordinate is never a multiple of pi
        out.append(_pi_number(r))
    return tuple(out)


def _pi_number(r: sp.Rational) -> Number:
    """``r pi`` as a typed number: ``0``, ``pi``, ``-pi/2``, ``3*pi/4``."""
    if r == 0:
        return Number("0", 0.0)
    k, d = int(r.p), int(r.q)
    head = "pi" if k == 1 else "-pi" if k == -1 else f"{k}*pi"
    text = head if d == 1 else f"{head}/{d}"
    return Number(text, float(k) * math.pi / d + 0.0)


def _held(model: ArmModel, Xn: sp.Matrix, io: IO, passive: list[int], pts: list[EqPoint]) -> tuple[str, int | None]:
    n = model.n
    if not passive:
        return "Every joint has a motor: every configuration q can be held, with u0 = X(q).", n
    if len(passive) == n:
        return "No joint has a motor: only the free equilibria can be held.", 0
    name = "X" if model.actuation is None else "tau"  # tau = S^-1 X: the motor torques
    shown = {z: sp.Symbol(f"q{k + 1}") for k, z in enumerate(model.q)}  # the joints' names, not the model's z1_k
    eqs = ", ".join(f"{name}{j + 1}(q) = {sp.sstr(_round(Xn[j]).xreplace(shown))}" for j in passive)
    act = ", ".join(str(j + 1) for j in io.actuated)
    dims = set()
    for p in pts[:8]:
        dX = np.linalg.solve(actuation_matrix(model), model.eval(p.q).dX)[passive, :]
        dims.add(n - int(np.linalg.matrix_rank(dX)))
    dim = dims.pop() if len(dims) == 1 else None
    fam = f"a {dim}-dimensional family" if dim is not None else "a family"
    return (f"Joint(s) {', '.join(str(j + 1) for j in passive)} have no motor: the arm can be held where {eqs} "
            f"({fam} of configurations; motors on joint(s) {act} supply u0 = X(q) there, and choose the point on it).", dim)


def _round(e: sp.Expr) -> sp.Expr:
    return e.xreplace({f: sp.Float(f, 6) for f in e.atoms(sp.Float)})


def _fmt_X(model: ArmModel) -> str:
    return "[" + ", ".join(sp.sstr(_round(e)) for e in model.numeric(model.X)) + "]"


def _form_name(row) -> str:
    terms = []
    for j, c in enumerate(row):
        if c == 0:
            continue
        s = f"q{j + 1}"
        terms.append(s if c == 1 else (f"-{s}" if c == -1 else f"{c}*{s}"))
    return " + ".join(terms).replace("+ -", "- ")


def _wrap(v: float) -> float:
    w = math.remainder(v, 2 * math.pi)
    if w <= -math.pi + 1e-12:
        w += 2 * math.pi
    return 0.0 if abs(w) < 1e-15 else w
