"""Dynamics from geometry by Lagrange's equations: ``W(q) q'' + V(q, q') q' + F q' + X(q) = u``.

(Over 500 lines, one concept: the geometry of a planar, DH or spatial chain to W, V, X by Lagrange's
equations, with its simplifications; splitting by chain kind would repeat the energy terms.)

``W = sum_i (m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i)`` (kinetic energy ``q'^T W q' / 2``),
``X = dP/dq`` for the potential ``P``, ``V_ij = sum_k c_ijk q'_k`` with the Christoffel symbols
``c_ijk = (dW_ij/dq_k + dW_ik/dq_j - dW_jk/dq_i) / 2`` (so ``W' - 2V`` is skew-symmetric), and
viscous friction ``F = d^2 Delta / dq'^2`` from Lee's dissipation function (Lee 2005, eq. 31):
``Delta = 1/2 sum_i b_i v_i^2`` where ``v_i`` is the joint's relative rate (``relative``) or the
link's absolute angular rate (``absolute``; a prismatic joint always uses its sliding rate).

Planar chains: link ``i`` has direction angle ``phi_i`` (a linear form in q).  A rotational
joint sets ``phi_i = phi_(i-1) + q_i`` (relative angles) or ``phi_i = q_i`` (absolute angles);
a prismatic joint keeps ``phi_i = phi_(i-1)`` and slides the link along it by ``q_i``; a fixed
``offset`` adds to ``phi_i``.  ``phi = 0`` points along the zero reference (horizontal, hanging
down or upright), and the velocity Gram products use ``e(a).e(b) = cos(a - b)``,
``e(a).e_perp(b) = sin(a - b)``, which keeps ``W`` in the legible ``cos(q2 + q3)`` form without a
general ``trigsimp``.  DH chains use homogeneous transforms (standard DH: ``A_i = Rz(theta_i) Tz(d_i)
Tx(a_i) Rx(alpha_i)``; gravity along ``-z0``) on polynomials in the joint angles' cosines and sines, reduced
term by term modulo ``sin^2 + cos^2 = 1``, the fixed twists and offsets by their exact values.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, cast

import sympy as sp
from sympy.simplify.fu import TR8

from armrank.core.arms.spec import ArmSpec
from armrank.core.cache import memo
from armrank.core.model.derivative import derivative
from armrank.core.model.pose import Skeleton
from armrank.core.model.symbolic import ArmModel, JointType, joint_symbols

LEGIBLE_N = 5  # above this, V's coefficients are grouped by trig term but not factored (speed)
Z0 = {"horizontal": 0, "down": -sp.pi / 2, "up": sp.pi / 2}


def derive(spec: ArmSpec) -> ArmModel:
    """The :class:`ArmModel` of a spec (kind ``derived``), with the spec's values as parameters."""
    if spec.kind == "planar":
        s = _planar(tuple(spec.joint_types), spec.plane, spec.angles, spec.zero, spec.friction_model,
                    tuple(_exact_angle(lk.offset) for lk in spec.links))
        values = _planar_values(spec, s.symbols)
        assert s.rows is not None  # a planar derivation records its link directions
        actuation = motor_map(s.rows, spec.joint_types, spec.torques)
    else:
        key = tuple(_dh_key(lk) for lk in spec.links)
        s = Derivation(**_dh(key, spec.gravity != 0))
        values = dh_values(spec)
        actuation = None  # DH joint variables are the joints' own (relative) coordinates
    W, V, X, F, ee = s.W, s.V, s.X, s.F, s.ee
    params = {sym: values[sym.name] for sym in s.all_symbols}
    info = {sym.name: s.info[sym.name] for sym in s.all_symbols}
    labels = [lk.label or s.labels[i] for i, lk in enumerate(spec.links)]
    notes = list(s.notes) + ["derived by Lagrange's equations from the spec's geometry"]  # no timing: the JSON is a function of the input
    return ArmModel(
        name=spec.name,
        kind="derived",
        source=s.source,
        joint_types=cast(list[JointType], list(spec.joint_types)),  # the spec's validator admits only R and P
        q=s.q,
        dq=s.dq,
        W=W,
        V=V,
        X=X,
        params=params,
        friction=F,
        ee=ee,
        param_info=info,
        notes=notes,
        joint_labels=labels,
        actuation=actuation,
        skeleton=s.skeleton,
    )


def motor_map(rows: list[list[int]], joints: list[str], torques: str) -> sp.Matrix | None:
    """``S``, the generalized forces of unit motor torques (virtual work): a motor at joint ``i``
    drives its relative rate ``v_i = grad(v_i) . dq`` (``phi_i - phi_(i-1)`` for R, the slide ``q_i``
    for P), so column ``i`` of ``S`` is ``grad(v_i)``.  ``None`` (the identity) for relative angles
    and for Lee's link torques (``torques = "link"``, eq. 29: ``u_i`` acts on ``phi_i`` directly)."""
    n = len(joints)
    if torques == "link":
        return None
    S = sp.zeros(n, n)
    for i in range(n):
        before = rows[i - 1] if i > 0 else [0] * n
        grad = [1 if k == i else 0 for k in range(n)] if joints[i] == "P" else [rows[i][k] - before[k] for k in range(n)]
        for k in range(n):
            S[k, i] = grad[k]
    return None if sp.eye(n) == S else S


# ----------------------------------------------------------------------------- common pieces

def christoffel_V(W: sp.Matrix, q: list[sp.Symbol], dq: list[sp.Symbol],
                  pairs: list[list[list[tuple[sp.Expr, sp.Expr]]]] | None = None,
                  ring_pairs: tuple[Any, list] | None = None) -> sp.Matrix:
    """``V_ij = sum_k c_ijk dq_k``, ``c_ijk = (dW_ij/dq_k + dW_ik/dq_j - dW_jk/dq_i) / 2``.

    Computed term by term on ``W``'s (trigonometric factor, expanded coefficient) pairs (:func:`trig_pairs`, or
    ``pairs`` when the caller has them: :func:`_planar_inertia` builds ``W`` from them), so the large
    cancellations happen within one trigonometric group at a time (much faster than expanding
    whole entries for long chains).  ``ring_pairs`` (``QQ[parameters, q, dq]`` and the pairs' coefficients in it, as
    :func:`_in_ring` makes them) skips that conversion when the caller summed ``W`` in that ring."""
    n = len(q)
    light = n > LEGIBLE_N
    trig_diff: dict = {}

    def d_trig(t: sp.Expr, k: int):
        key = (t, k)
        if key not in trig_diff:
            d = derivative(t, q[k])
            trig_diff[key] = None if d == 0 else d.as_independent(sp.sin, sp.cos, as_Add=False)
        return trig_diff[key]

    if ring_pairs is not None:
        return _christoffel_in_ring(*ring_pairs, q, dq, d_trig, light)
    if pairs is None:
        pairs = [[trig_pairs(W[i, j]) for j in range(n)] for i in range(n)]

    in_ring = _in_ring(pairs, q, dq)
    if in_ring is not None:
        return _christoffel_in_ring(*in_ring, q, dq, d_trig, light)

    def dW(i: int, j: int, k: int) -> dict:
        out: dict = {}
        for trig, coeff in pairs[i][j]:
            if q[k] in coeff.free_symbols:
                out.setdefault(trig, []).append(sp.diff(coeff, q[k]))
            dt = d_trig(trig, k) if trig != 1 else None
            if dt is not None:
                out.setdefault(dt[1], []).append(coeff * dt[0])
        return out

    cache: dict = {}

    def D(i, j, k):
        if (i, j, k) not in cache:
            cache[(i, j, k)] = dW(i, j, k)
        return cache[(i, j, k)]

    return _assembled_V(n, D, lambda cs, k, sign: sp.Add(*(sign * c * dq[k] / 2 for c in cs)),
                        lambda terms: sp.expand(sp.Add(*terms)), light)


def _assembled_V(n: int, D: Callable, term: Callable, total: Callable, light: bool) -> sp.Matrix:
    """``V_ij`` from the Christoffel parts ``D(i, j, k)`` (``{trig: coefficient}`` of ``dW_ij/dq_k``): per
    trigonometric factor, ``total`` of ``term(c, k, +-1)`` (``+-c dq_k / 2``) over ``D(i,j,k) + D(i,k,j) - D(j,k,i)``,
    the sum's expression (factored up to :data:`LEGIBLE_N` joints) times the factor, in sorted order.  One loop for
    both arithmetics of :func:`christoffel_V` (sympy's expressions, the polynomial ring's)."""
    V = sp.zeros(n, n)
    for i in range(n):
        for j in range(n):
            groups: dict = {}
            for k in range(n):
                for sign, part in ((1, D(i, j, k)), (1, D(i, k, j)), (-1, D(j, k, i))):
                    for trig, c in part.items():
                        groups.setdefault(trig, []).append(term(c, k, sign))
            out = []
            for trig in sorted(groups, key=sp.default_sort_key):
                e = total(groups[trig])
                if e != 0:
                    out.append((e if light else sp.factor_terms(e)) * trig)
            V[i, j] = sp.Add(*out)
    return V


def _ring_of(exprs: list[sp.Expr], extra: tuple = ()) -> Any | None:
    """``QQ[their symbols]`` (sympy.polys.rings) when every one of ``exprs`` is a polynomial with rational
    coefficients (no float, no radical, no function), else ``None`` (sympy's own path)."""
    from sympy.polys.domains import QQ
    from sympy.polys.rings import PolyRing

    if any(e.has(sp.Float) or not e.is_polynomial() for e in exprs):
        return None
    gens = sorted(set().union(set(extra), *(e.free_symbols for e in exprs)), key=sp.default_sort_key)
    R = PolyRing(gens, QQ) if gens else None
    try:
        for e in exprs:
            if R is not None:
                R.from_expr(e)
    except (ValueError, sp.PolynomialError, sp.CoercionFailed):
        return None
    return R


def _in_ring(pairs: list, q: list[sp.Symbol], dq: list[sp.Symbol]) -> tuple[Any, list] | None:
    """``QQ[parameters, q, dq]`` (sympy.polys.rings) and ``pairs`` with their coefficients in it, when every one is a
    polynomial with rational coefficients (no float, no radical); else ``None``."""
    from sympy.polys.domains import QQ
    from sympy.polys.rings import PolyRing

    coeffs = [c for row in pairs for cell in row for _, c in cell]
    if any(c.has(sp.Float) or not c.is_polynomial() for c in coeffs):
        return None
    gens = sorted(set().union(*(c.free_symbols for c in coeffs), q, dq), key=sp.default_sort_key)
    R = PolyRing(gens, QQ)
    try:
        return R, [[[(t, R.from_expr(c)) for t, c in cell] for cell in row] for row in pairs]
    except (ValueError, sp.PolynomialError, sp.CoercionFailed):
        return None


def _christoffel_in_ring(R: Any, rp: list, q: list[sp.Symbol], dq: list[sp.Symbol], d_trig: Callable, light: bool) -> sp.Matrix:
    """:func:`christoffel_V`'s sums with the coefficients in the polynomial ring ``R`` (sums of dicts of monomials,
    no expression built and expanded per term): each group's ``as_expr()`` is the ``expand`` of the same sum, the
    same canonical expression (tests/test_geometry.py)."""
    from sympy.polys.domains import QQ

    n = len(q)
    qg = [R.from_expr(x) for x in q]
    qi = [R.gens.index(g) for g in qg]
    half = QQ(1, 2)
    dqm = [next(iter(R.from_expr(x).monoms())) for x in dq]  # dq_k as a monomial (exponent vector)
    present = [[[{i for m in c.monoms() for i, e in enumerate(m) if e} for _, c in cell] for cell in row] for row in rp]
    cache: dict = {}
    factors: dict = {}

    def dt_ring(trig: sp.Expr, k: int):
        if (trig, k) not in factors:
            dt = d_trig(trig, k) if trig != 1 else None
            factors[(trig, k)] = None if dt is None else (
                (QQ.from_sympy(dt[0]), True) if dt[0].is_Rational else (R.from_expr(dt[0]), False), dt[1])
        return factors[(trig, k)]

    def D(i: int, j: int, k: int) -> dict:
        if (i, j, k) not in cache:
            out: dict = {}
            for (trig, coeff), gens in zip(rp[i][j], present[i][j], strict=True):
                if qi[k] in gens:
                    out[trig] = out.get(trig, R.zero) + coeff.diff(qg[k])
                dt = dt_ring(trig, k)
                if dt is not None:
                    (f, ground), t = dt
                    out[t] = out.get(t, R.zero) + (coeff.mul_ground(f) if ground else coeff * f)
            cache[(i, j, k)] = out
        return cache[(i, j, k)]

    return _assembled_V(n, D, lambda c, k, sign: c.mul_term((dqm[k], half if sign > 0 else -half)),
                        lambda terms: sum(terms, R.zero).as_expr(), light)


def factored(p: Any) -> sp.Expr:
    """``sympy.factor_terms(p.as_expr())`` of a polynomial ``p`` of a ring over QQ (sympy.polys.rings), the same
    expression, computed on ``p``'s coefficients and exponents instead of its terms as expressions (factor_terms'
    ``gcd_terms`` was a third of a 6-link derivation): its steps in its order, ``as_content_primitive(clear=False)``,
    the common sign, ``gcd_terms(isprimitive=True)`` (the least power of each generator, the rational content kept
    out only where no coefficient would be left whole), then sympy's own ``_keep_coeff``.  A single term goes to
    factor_terms itself; tests/test_geometry.py compares the two on every coefficient of the planar chains."""
    from math import gcd, lcm

    from sympy.core.mul import _keep_coeff

    terms = p.terms()
    if len(terms) < 2:
        return sp.factor_terms(p.as_expr())
    R = p.ring
    QQ = R.domain
    coeffs = [c for _, c in terms]
    con = QQ(gcd(*(int(c.numerator) for c in coeffs)), lcm(*(int(c.denominator) for c in coeffs)))
    if con.denominator != 1 and any((c / con.numerator).denominator == 1 for c in coeffs):  # clear=False
        con = QQ(con.numerator)
    prim = [c / con for c in coeffs]
    if all(c < 0 for c in prim):
        con, prim = -con, [-c for c in prim]
    g = QQ(gcd(*(int(c.numerator) for c in prim)), lcm(*(int(c.denominator) for c in prim)))  # Term.gcd's coefficient
    if g.denominator != 1 and any((c / g.numerator).denominator == 1 for c in prim):
        g = QQ(g.numerator)
    low = tuple(min(e) for e in zip(*(m for m, _ in terms), strict=True))
    numer = R.from_dict({tuple(a - b for a, b in zip(m, low, strict=True)): c / g for (m, _), c in zip(terms, prim, strict=True)})
    common = sp.Mul(*[x ** e for x, e in zip(R.symbols, low, strict=True) if e])
    inner = _keep_coeff(sp.Rational(int(g.numerator), int(g.denominator)), common * numer.as_expr(), clear=False)
    return _keep_coeff(sp.Rational(int(con.numerator), int(con.denominator)), inner, clear=False, sign=True)


def trig_pairs(e: sp.Expr) -> list[tuple[sp.Expr, sp.Expr]]:
    """``e`` as (trigonometric factor, coefficient) pairs, one per trigonometric factor."""
    groups: dict = {}
    for t in sp.Add.make_args(sp.expand(e)):
        coeff, trig = t.as_independent(sp.sin, sp.cos, as_Add=False)
        groups.setdefault(trig, []).append(coeff)
    return [(trig, sp.Add(*cs)) for trig, cs in groups.items()]


def tidy(e: sp.Expr) -> sp.Expr:
    """Expand, group the terms by their trigonometric factor and pull common factors out of each
    coefficient, so entries print legibly (``g*(l1*m2 + lc1*m1)*sin(z1_1)``).  Linear-time, unlike
    ``collect``/``trigsimp`` on the whole expression."""
    e = sp.expand(e)
    if e == 0:
        return sp.S.Zero
    groups: dict[sp.Expr, list[sp.Expr]] = {}
    for t in sp.Add.make_args(e):
        coeff, trig = t.as_independent(sp.sin, sp.cos, as_Add=False)
        groups.setdefault(trig, []).append(coeff)
    out = []
    for trig in sorted(groups, key=sp.default_sort_key):
        c = sp.Add(*groups[trig])
        out.append(sp.factor_terms(c) * trig)
    return sp.Add(*out)


def _exact_angle(x: float) -> sp.Expr:
    """A float angle as an exact multiple of pi when it is one (denominator <= 12), else a Float."""
    if x == 0:
        return sp.S.Zero
    r = sp.Rational(x / float(sp.pi)).limit_denominator(12)
    if abs(float(r) * float(sp.pi) - x) < 1e-12:
        return r * sp.pi
    return sp.Float(x)


def _friction(vs: list[list], b: list[sp.Symbol]) -> sp.Matrix:
    """``F = sum_i b_i grad(v_i) grad(v_i)^T`` for rates ``v_i = grad(v_i) . dq`` (Lee eq. 31)."""
    n = len(b)
    F = sp.zeros(n, n)
    for i, g in enumerate(vs):
        for r in range(n):
            for c in range(n):
                F[r, c] += b[i] * g[r] * g[c]
    return F


# ----------------------------------------------------------------------------- planar chains

@dataclass(frozen=True)
class PlanarSymbols:
    """The parameters of a planar chain, per link: mass, length, centre of mass, inertia, friction; and ``g``."""

    m: list[sp.Symbol]
    l: list[sp.Symbol]
    lc: list[sp.Symbol]
    I: list[sp.Symbol]
    b: list[sp.Symbol]
    g: sp.Symbol


@dataclass(frozen=True)
class Derivation:
    """What Lagrange's equations give for one geometry (``W, V, F, X`` of eq. 1 and the tip ``h(q)``),
    with the parameter symbols, their descriptions, the joint labels and notes of the model."""

    q: list[sp.Symbol]
    dq: list[sp.Symbol]
    W: sp.Matrix
    V: sp.Matrix
    X: sp.Matrix
    F: sp.Matrix
    ee: sp.Matrix
    all_symbols: list[sp.Symbol]
    symbols: Any  # PlanarSymbols for planar chains, the DH chain's own table otherwise
    info: dict[str, str]
    labels: list[str]
    notes: list[str]
    source: str
    rows: list[list[int]] | None = None  # planar chains: link i's absolute angle is rows[i] . q (+ offset)
    skeleton: Skeleton | None = None  # where the joints, centres of mass and tip are (for drawings)


_ZERO_REF = {"horizontal": "from the horizontal", "down": "from hanging down", "up": "from upright"}


@memo(maxsize=64)
def _planar(joints: tuple[str, ...], plane: str, angles: str, zero: str, friction_model: str, offsets: tuple) -> Derivation:
    n = len(joints)
    q, dq = joint_symbols(n)
    sy = _planar_symbols(n)
    rows, phi = _link_directions(joints, angles, offsets, q)
    L = [sy.l[i] + (q[i] if joints[i] == "P" else 0) for i in range(n)]  # reach of link i (joint to next joint)
    Lc = [sy.lc[i] + (q[i] if joints[i] == "P" else 0) for i in range(n)]  # joint to centre of mass
    W, pairs, ring_pairs = _planar_inertia(sy, q, dq, rows, phi, L, Lc)
    V = christoffel_V(W, q, dq, pairs, ring_pairs)
    X = _planar_gravity(sy, q, phi, L, Lc, Z0[zero]) if plane == "vertical" else sp.zeros(n, 1)
    ee = _planar_tip(phi, L, Z0[zero])
    skeleton = _planar_skeleton(joints, phi, L, Lc, Z0[zero], plane)
    F = _friction(_friction_rates(joints, rows, friction_model), sy.b)
    ref = _ZERO_REF[zero]
    return Derivation(
        q=q, dq=dq, W=W, V=V, X=X, F=F, ee=ee,
        all_symbols=sy.m + sy.l + sy.lc + sy.I + sy.b + ([sy.g] if plane == "vertical" else []),
        symbols=sy,
        info=_planar_info(joints, sy, friction_model),
        labels=_planar_labels(joints, angles, ref),
        notes=[
            f"Derived from geometry: planar chain {''.join(joints)} in a {plane} plane, {angles} joint angles {ref}, "
            f"{friction_model} viscous friction (Lee 2005, eq. 31).",
            "V from the Christoffel symbols of W, so dW/dt - 2V is skew-symmetric.",
        ],
        rows=rows,
        skeleton=skeleton,
        source=f"derived by Lagrange from geometry (planar {''.join(joints)}, {plane} plane, {angles} angles {ref})",
    )


def _planar_symbols(n: int) -> PlanarSymbols:
    return PlanarSymbols(
        m=list(sp.symbols(f"m1:{n + 1}", positive=True)),
        l=list(sp.symbols(f"l1:{n + 1}", positive=True)),
        lc=list(sp.symbols(f"lc1:{n + 1}", nonnegative=True)),
        I=list(sp.symbols(f"I1:{n + 1}", nonnegative=True)),
        b=list(sp.symbols(f"b1:{n + 1}", nonnegative=True)),
        g=sp.Symbol("g", nonnegative=True),
    )


def _link_directions(joints: tuple[str, ...], angles: str, offsets: tuple, q: list[sp.Symbol]) -> tuple[list[list[int]], list[sp.Expr]]:
    """``phi_i = rows[i] . q + const_i``, the direction of each link: a rotational joint adds ``q_i`` to
    the previous direction (relative angles) or sets it (absolute), a prismatic one keeps it."""
    n = len(joints)
    rows: list[list[int]] = []
    const: list[sp.Expr] = []
    prev_row, prev_c = [0] * n, sp.S.Zero
    for i, jt in enumerate(joints):
        row = list(prev_row)
        if jt == "R":
            if angles == "absolute":
                row = [0] * n
                c0 = sp.S.Zero
            else:
                c0 = prev_c
            row[i] = 1
        else:
            c0 = prev_c
        c = c0 + offsets[i]
        rows.append(row)
        const.append(c)
        prev_row, prev_c = row, c
    phi = [sum((rows[i][k] * q[k] for k in range(n)), sp.S.Zero) + const[i] for i in range(n)]
    return rows, phi


def _com_terms(k: int, q: list[sp.Symbol], rows: list[list[int]], L: list, Lc: list) -> list[tuple[list, str, int]]:
    """Velocity of the centre of mass of link ``k`` as (coefficient vector over q, kind, link) terms:
    ``d/dq_j [L_s e(phi_s)] = dL_s/dq_j e(phi_s) + L_s dphi_s/dq_j e_perp(phi_s)``."""
    n = len(q)
    terms = []
    for s in range(k + 1):
        reach = Lc[k] if s == k else L[s]
        terms.append(([derivative(reach, q[j]) for j in range(n)], "e", s))
        terms.append(([reach * rows[s][j] for j in range(n)], "p", s))
    return terms


def _unit_dot(phi: list[sp.Expr], k1: str, s1: int, k2: str, s2: int) -> sp.Expr:
    """``e(a).e(b) = cos(a - b)``, ``e(a).e_perp(b) = sin(a - b)`` for the link directions ``phi``."""
    d = phi[s1] - phi[s2]
    if k1 == k2:
        return sp.cos(d)
    return sp.sin(d) if k1 == "e" else -sp.sin(d)


def _planar_inertia(sy: PlanarSymbols, q: list[sp.Symbol], dq: list[sp.Symbol], rows: list[list[int]], phi: list[sp.Expr],
                    L: list, Lc: list) -> tuple[sp.Matrix, list | None, tuple[Any, list] | None]:
    """``W = sum_k (m_k Jv_k^T Jv_k + I_k Jw_k^T Jw_k)``, each entry accumulated per trigonometric
    factor so that each group is expanded on its own; with each entry's (factor, expanded coefficient) pairs,
    :func:`trig_pairs` of the entry, for :func:`christoffel_V`: in ``QQ[parameters, q, dq]`` (``ring_pairs``, ``pairs``
    ``None``) when the coefficients are polynomials over QQ, else as expressions (``ring_pairs`` ``None``)."""
    n = len(q)
    dots: dict = {}

    def split_dot(k1, s1, k2, s2):
        key = (k1, s1, k2, s2)
        if key not in dots:
            dots[key] = _unit_dot(phi, k1, s1, k2, s2).as_independent(sp.sin, sp.cos, as_Add=False)
        return dots[key]

    groups: list[list[dict]] = [[{} for _ in range(n)] for _ in range(n)]
    for k in range(n):
        terms = [t for t in _com_terms(k, q, rows, L, Lc) if any(x != 0 for x in t[0])]
        for i in range(n):
            for j in range(i, n):
                gij = groups[i][j]
                for c1, k1, s1 in terms:
                    if c1[i] == 0:
                        continue
                    for c2, k2, s2 in terms:
                        if c2[j] == 0:
                            continue
                        c, trig = split_dot(k1, s1, k2, s2)
                        if c != 0:
                            gij.setdefault(trig, []).append(sy.m[k] * c1[i] * c2[j] * c)
                if rows[k][i] and rows[k][j]:
                    gij.setdefault(sp.S.One, []).append(sy.I[k] * rows[k][i] * rows[k][j])
    R = _ring_of([c for row in groups for cell in row for cs in cell.values() for c in cs], extra=(*q, *dq))
    W = sp.zeros(n, n)
    pairs: list[list[list[tuple[sp.Expr, Any]]]] = [[[] for _ in range(n)] for _ in range(n)]
    for i in range(n):
        for j in range(i, n):
            out = []
            for trig in sorted(groups[i][j], key=sp.default_sort_key):
                if R is not None:  # the same expressions as below (tests/test_geometry.py), in a fifth of the time
                    p = sum((R.from_expr(t) for t in groups[i][j][trig]), R.zero)
                    if p:
                        out.append(factored(p) * trig)
                        pairs[i][j].append((trig, p))
                    continue
                c = sp.expand(sp.Add(*groups[i][j][trig]))
                if c != 0:
                    out.append(sp.factor_terms(c) * trig)
                    pairs[i][j].append((trig, c))
            W[i, j] = W[j, i] = sp.Add(*out)
            pairs[j][i] = pairs[i][j]
    return (W, None, (R, pairs)) if R is not None else (W, pairs, None)


def _planar_gravity(sy: PlanarSymbols, q: list[sp.Symbol], phi: list[sp.Expr], L: list, Lc: list, z0: sp.Expr) -> sp.Matrix:
    """``X = dP/dq`` for the potential ``P = g sum_k m_k y_k`` (height of each centre of mass, y up;
    the zero reference ``z0`` rotates the chain)."""
    n = len(q)

    def up(s: int) -> sp.Expr:
        return sp.sin(phi[s] + z0)

    # dP/dq_i term by term (d(L_s up_s)/dq_i = dL_s/dq_i up_s + L_s dup_s/dq_i): the same expression as sympy's diff
    # of the whole sum, which walks its tree once per joint (two thirds of the gravity's time at 6 links)
    ups = [up(s) for s in range(n)]

    def d(e: sp.Expr, i: int) -> sp.Expr:
        return derivative(e, q[i])

    def dP(i: int) -> sp.Expr:
        return sy.g * sum((sy.m[k] * (sum((d(L[s], i) * ups[s] + L[s] * d(ups[s], i) for s in range(k)), sp.S.Zero)
                                      + d(Lc[k], i) * ups[k] + Lc[k] * d(ups[k], i)) for k in range(n)), sp.S.Zero)

    ring = _gravity_in_ring(sy, q, ups, L, Lc, d)
    return ring if ring is not None else sp.Matrix([tidy(dP(i)) for i in range(n)])


def _gravity_in_ring(sy: PlanarSymbols, q: list[sp.Symbol], ups: list[sp.Expr], L: list, Lc: list,
                     d: Callable) -> sp.Matrix | None:
    """:func:`_planar_gravity`'s ``tidy(dP/dq_i)`` with each trigonometric factor's coefficient summed in
    ``QQ[g, m, l, lc, q]``: ``g sum_k m_k (sum_(s<k) d(L_s up_s) + d(Lc_k up_k))``, every ``d(.)`` a ring polynomial
    times ``+-1`` or an integer times sympy's canonical ``sin``/``cos`` factor, then :func:`factored` per factor, the
    factors sorted as ``tidy`` sorts them: the same expressions (tests/test_geometry.py).  ``None`` when a factor's
    number is not rational (sympy's path)."""
    from sympy.polys.domains import QQ
    from sympy.polys.rings import PolyRing

    n = len(q)
    R = PolyRing(sorted({sy.g, *sy.m, *sy.l, *sy.lc, *q}, key=sp.default_sort_key), QQ)

    def split(e: sp.Expr) -> tuple[Any, sp.Expr] | None:  # e = number * trig factor
        cf, trig = e.as_independent(sp.sin, sp.cos, as_Add=False)
        return (QQ.from_sympy(cf), trig) if cf.is_Rational else None

    derivatives = [[d(u, i) for i in range(n)] for u in ups]
    up_or_none = [split(u) for u in ups]
    dup_or_none = [[split(du) if du != 0 else (QQ(0), sp.S.One) for du in row] for row in derivatives]
    up = [x for x in up_or_none if x is not None]
    dup = [[x for x in row if x is not None] for row in dup_or_none]
    if len(up) < n or any(len(row) < n for row in dup):
        return None
    Lr, Lcr = [R.from_expr(x) for x in L], [R.from_expr(x) for x in Lc]
    g, m = R.from_expr(sy.g), [R.from_expr(x) for x in sy.m]
    rows = []
    for i in range(n):
        groups: dict = {}  # trig factor -> its coefficient in R
        for k in range(n):
            for s in range(k + 1):  # d(L_s up_s)/dq_i = dL_s/dq_i up_s + L_s dup_s/dq_i (Lc_k for s = k)
                length, lr = (L[s], Lr[s]) if s < k else (Lc[k], Lcr[k])
                dl = d(length, i)
                parts = [(g * m[k] * lr, dup[s][i])] + ([(g * m[k] * R.from_expr(dl), up[s])] if dl != 0 else [])
                for coeff, (number, trig) in parts:
                    if number:
                        groups[trig] = groups.get(trig, R.zero) + coeff.mul_ground(number)
        out = [factored(groups[t]) * t for t in sorted(groups, key=sp.default_sort_key) if groups[t]]
        rows.append(sp.Add(*out))
    return sp.Matrix(rows)


def _planar_tip(phi: list[sp.Expr], L: list, z0: sp.Expr) -> sp.Matrix:
    """The tip ``h(q) = (across, up)`` in the plane."""
    n = len(phi)
    return sp.Matrix([sum((L[s] * sp.cos(phi[s] + z0) for s in range(n)), sp.S.Zero),
                      sum((L[s] * sp.sin(phi[s] + z0) for s in range(n)), sp.S.Zero)])


def _planar_skeleton(joints: tuple[str, ...], phi: list[sp.Expr], L: list, Lc: list, z0: sp.Expr, plane: str) -> Skeleton:
    """The chain in the base ``x-z`` plane (``x`` across, ``z`` up, as :func:`_planar_tip`): joint ``i`` at the end of
    links ``1 .. i-1``, link ``i`` along ``e(phi_i) = (cos, 0, sin)(phi_i + z0)`` with reach ``L_i`` and its centre of
    mass at ``Lc_i``; R joints turn about ``-y`` (a positive angle turns ``x`` towards ``z``), P joints slide along
    their link.  Gravity along ``-z`` in a vertical plane, along ``y`` (perpendicular to the drawing) in a horizontal one."""
    n = len(joints)

    def e(s: int) -> list[sp.Expr]:
        return [sp.cos(phi[s] + z0), sp.S.Zero, sp.sin(phi[s] + z0)]

    origins, at = [], [sp.S.Zero] * 3
    coms = []
    for i in range(n):
        origins.append(list(at))
        coms.append([at[c] + Lc[i] * e(i)[c] for c in range(3)])
        at = [at[c] + L[i] * e(i)[c] for c in range(3)]
    axes = [[0, -1, 0] if joints[i] == "R" else e(i) for i in range(n)]
    return Skeleton(joints=sp.Matrix(origins), axes=sp.Matrix(axes), coms=sp.Matrix(coms), tip=sp.Matrix([at]),
                    path=sp.Matrix([*origins, at]), gravity=(0.0, 0.0, -1.0) if plane == "vertical" else (0.0, 1.0, 0.0))


def _friction_rates(joints: tuple[str, ...], rows: list[list[int]], friction_model: str) -> list[list[int]]:
    """The rate each friction acts on: ``q_i`` for a prismatic joint; ``phi_i - phi_(i-1)`` (relative)
    or ``phi_i`` (absolute) for a rotational one."""
    n = len(joints)
    vs = []
    for i in range(n):
        if joints[i] == "P":
            vs.append([1 if k == i else 0 for k in range(n)])
        elif friction_model == "absolute":
            vs.append(list(rows[i]))
        else:
            before = rows[i - 1] if i > 0 else [0] * n
            vs.append([rows[i][k] - before[k] for k in range(n)])
    return vs


def _planar_info(joints: tuple[str, ...], sy: PlanarSymbols, friction_model: str) -> dict[str, str]:
    info = {"g": "gravity acceleration [m/s^2]"}
    for i in range(len(joints)):
        u = "N m s/rad" if joints[i] == "R" else "N s/m"
        info[sy.m[i].name] = f"mass of link {i + 1} [kg]"
        info[sy.l[i].name] = f"length of link {i + 1} [m]"
        info[sy.lc[i].name] = f"joint {i + 1} to the centre of mass of link {i + 1} [m]"
        info[sy.I[i].name] = f"moment of inertia of link {i + 1} about its centre of mass [kg m^2]"
        info[sy.b[i].name] = f"viscous friction of joint {i + 1} [{u}] ({friction_model} rate, Lee eq. 31)"
    return info


def _planar_labels(joints: tuple[str, ...], angles: str, ref: str) -> list[str]:
    labels = []
    for i in range(len(joints)):
        if joints[i] == "R":
            labels.append(f"theta{i + 1} [rad], {angles}, {ref}" if (angles == "absolute" or i == 0) else f"theta{i + 1} [rad], relative")
        else:
            labels.append(f"d{i + 1} [m], slide of link {i + 1}")
    return labels


def _scalar(x: object, name: str) -> float:
    """A validated spec's planar ``length``/``com``/``inertia`` is a number (the value kept as given)."""
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise TypeError(f"{name}: a planar link needs a number here, got {x!r}")
    return x


def _rows(x: object, name: str) -> list:
    """A validated DH spec's ``com`` (3-vector) or ``inertia`` (3x3, by rows) is a list."""
    if not isinstance(x, (list, tuple)):
        raise TypeError(f"{name}: a DH link needs a list here, got {x!r}")
    return list(x)


def _planar_values(spec: ArmSpec, sy: PlanarSymbols) -> dict[str, float]:
    v = {sy.g.name: spec.gravity}
    for i, lk in enumerate(spec.links):
        v[sy.m[i].name] = lk.mass
        v[sy.l[i].name] = _scalar(lk.length, "length")
        v[sy.lc[i].name] = _scalar(lk.com, "com")
        v[sy.I[i].name] = _scalar(lk.inertia, "inertia")
        v[sy.b[i].name] = lk.friction
    return v


# ----------------------------------------------------------------------------- DH chains

def _dh_key(lk) -> tuple:
    """The structure of a DH link: joint type, exact alpha/theta, which lengths, com, inertia entries are nonzero."""
    return (
        lk.joint,
        _exact_angle(lk.alpha),
        _exact_angle(lk.theta),
        lk.a != 0,
        lk.d != 0,
        tuple(c != 0 for c in lk.com),
        tuple(tuple(x != 0 for x in row) for row in lk.inertia),
    )


@memo(maxsize=32)
def _dh(key: tuple, gravity: bool) -> dict:
    n = len(key)
    q, dq = joint_symbols(n)
    g = sp.Symbol("g", nonnegative=True)
    syms: dict[str, sp.Symbol] = {}
    info: dict[str, str] = {"g": "gravity acceleration along -z0 [m/s^2]"}

    def S(name: str, desc: str, **assume) -> sp.Symbol:
        s = sp.Symbol(name, real=True, **assume)
        syms[name] = s
        info[name] = desc
        return s

    # the joint angles' cosines and sines as symbols: every entry below is a polynomial in them, kept reduced
    # modulo s^2 + c^2 = 1 (exact and canonical, term by term; no trigsimp, whose cost explodes with twists)
    cs: list[tuple[sp.Dummy, sp.Dummy] | None] = [(sp.Dummy(f"c{i + 1}"), sp.Dummy(f"s{i + 1}")) if key[i][0] == "R" else None
                                                 for i in range(n)]
    T = sp.eye(4)
    frames = []
    m, b = [], []
    zs, os_ = [sp.Matrix([0, 0, 1])], [sp.zeros(3, 1)]
    path = [sp.zeros(3, 1)]
    angles = []
    for i, (jt, alpha, theta0, has_a, has_d, _com_nz, _inertia_nz) in enumerate(key):
        k = i + 1
        a = S(f"a{k}", f"DH a of link {k} [m]") if has_a else sp.S.Zero
        d = S(f"d{k}", f"DH d of link {k} [m]") if has_d else sp.S.Zero
        dd = d + (q[i] if jt == "P" else 0)
        pair = cs[i]
        if pair is not None:  # a revolute joint: its angle's cosine and sine symbols
            ct, st = pair
            angles.append(q[i] + theta0)
        else:
            ct, st = sp.cos(theta0), sp.sin(theta0)
        ca, sa = sp.cos(alpha), sp.sin(alpha)  # exact for the multiples of pi that _exact_angle recognises
        A = sp.Matrix([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, dd], [0, 0, 0, 1]])
        path.append(T[:3, 3] + T[:3, 2] * dd)  # along z_(i-1) by d_i, then along x_i by a_i
        T = (T * A).applyfunc(lambda e: _reduced(e, cs))
        frames.append(T)
        zs.append(T[:3, 2])
        os_.append(T[:3, 3])
        m.append(S(f"m{k}", f"mass of link {k} [kg]", nonnegative=True))
        b.append(S(f"b{k}", f"viscous friction of joint {k} [{'N m s/rad' if jt == 'R' else 'N s/m'}]", nonnegative=True))
    bodies: list[Body] = []
    P = sp.S.Zero
    coms = []
    for i, (_jt, _alpha, _theta0, _has_a, _has_d, com_nz, inertia_nz) in enumerate(key):
        k = i + 1
        rc = sp.Matrix([S(f"c{ax}{k}", f"centre of mass of link {k}, {ax} in frame {k} [m]") if nz else 0
                        for ax, nz in zip("xyz", com_nz, strict=True)])
        Ii = sp.zeros(3, 3)
        for r in range(3):
            for c in range(r, 3):
                if inertia_nz[r][c] or inertia_nz[c][r]:
                    nm = "I" + "xyz"[r] + "xyz"[c] + str(k)
                    s = S(nm, f"inertia of link {k} about its centre of mass, {'xyz'[r]}{'xyz'[c]} in frame {k} [kg m^2]",
                          **({"nonnegative": True} if r == c else {}))
                    Ii[r, c] = Ii[c, r] = s
        Ti = frames[i]
        R = Ti[:3, :3]
        pc = (R * rc + Ti[:3, 3]).applyfunc(lambda e: _reduced(e, cs))
        Jv = sp.Matrix([[_d_dq(pc[r], j, q, cs) for j in range(n)] for r in range(3)])
        coms.append(pc)
        Jw = sp.zeros(3, n)
        for j in range(i + 1):
            if key[j][0] == "R":
                Jw[:, j] = zs[j]
        bodies.append(Body(m[i], Jv, Jw, R, Ii))
        P += m[i] * g * pc[2]
    trig = {x: f(th) for pair, th in zip([p for p in cs if p is not None], angles, strict=True)
            for x, f in zip(pair, (sp.cos, sp.sin), strict=True)}
    W = _inertia_reduced(bodies, cs, n).applyfunc(lambda e: tidy(e.xreplace(trig)))
    V = christoffel_V(W, q, dq)
    X = sp.Matrix([tidy(_reduced(_d_dq(P, j, q, cs), cs).xreplace(trig)) for j in range(n)]) if gravity else sp.zeros(n, 1)
    F = sp.diag(*b)
    ee = frames[-1][:3, 3].applyfunc(lambda e: tidy(TR8(e.xreplace(trig))))  # products to sums: a1 cos(q1) + a2 cos(q1 + q2)
    order = list(syms.values()) + [s for s in m + b if s.name not in syms]
    all_symbols = list(dict.fromkeys(order))
    if gravity:
        all_symbols.append(g)
    labels = [f"theta{i + 1} [rad]" if key[i][0] == "R" else f"d{i + 1} [m]" for i in range(n)]
    for o in os_[1:]:
        path.append(o)
    path = [path[0]] + [p for pair in zip(path[1:n + 1], path[n + 1:], strict=True) for p in pair]
    def in_q(rows: list) -> sp.Matrix:  # the frames' cosine and sine symbols back to cos(q_i + theta0), sin(...)
        return sp.Matrix([list(r) for r in rows]).xreplace(trig)

    skeleton = Skeleton(joints=in_q(os_[:n]), axes=in_q(zs[:n]), coms=in_q(coms), tip=in_q([os_[n]]),
                        path=in_q(path), gravity=(0.0, 0.0, -1.0) if gravity else None)
    return {
        "q": q, "dq": dq, "W": W, "V": V, "X": X, "F": F, "ee": ee, "all_symbols": all_symbols, "symbols": syms,
        "info": info, "labels": labels,
        "notes": ["Derived from DH geometry (standard convention, joint variable adds to theta for R, to d for P); "
                  "gravity along -z0; V from the Christoffel symbols of W."],
        "source": "derived by Lagrange from DH geometry (" + "".join(k[0] for k in key) + ")",
        "skeleton": skeleton,
    }


@dataclass(frozen=True)
class Body:
    """One link's share of ``W = sum_i (m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i)``: its mass, the Jacobians of its
    centre of mass and angular velocity, its rotation and its inertia about the centre of mass (frame i)."""

    m: sp.Symbol
    Jv: sp.Matrix
    Jw: sp.Matrix
    R: sp.Matrix
    I: sp.Matrix

    def gram(self) -> sp.Matrix:
        return self.m * self.Jv.T * self.Jv + self.Jw.T * self.R * self.I * self.R.T * self.Jw


def _inertia_reduced(bodies: list[Body], cs: list, n: int) -> sp.Matrix:
    """``W`` of the bodies, each entry reduced modulo ``s_k^2 + c_k^2 = 1`` (:func:`_reduced`): in the polynomial ring
    ``QQ[s_k, c_k, parameters]`` (:func:`_inertia_in_ring`, seconds faster for twisted chains) when the entries have
    rational coefficients, else by sympy's ``expand`` (:func:`_inertia_by_expand`); the same expressions either way."""
    W = _inertia_in_ring(bodies, cs, n)
    return W if W is not None else _inertia_by_expand(bodies, cs, n)


def _inertia_by_expand(bodies: list[Body], cs: list, n: int) -> sp.Matrix:
    """``W`` summed as sympy matrices, then each entry expanded and reduced by :func:`_reduced`."""
    W = sp.zeros(n, n)
    for body in bodies:
        W += body.gram()
    return W.applyfunc(lambda e: _reduced(e, cs))


def _inertia_in_ring(bodies: list[Body], cs: list, n: int) -> sp.Matrix | None:
    """``W`` computed in ``QQ[s_k, c_k, parameters]`` (sympy.polys.rings), each entry reduced to its remainder modulo
    the Groebner basis ``{s_k^2 + c_k^2 - 1}`` (lex order, ``s_k`` first: the remainder has no ``s_k^2``, as in
    :func:`_reduced`); ``None`` when an entry is not a polynomial over QQ (a twist like ``pi/4``: ``sqrt(2)/2``; a float)."""
    from sympy.polys.domains import QQ
    from sympy.polys.rings import ring as poly_ring

    mats = [M for b in bodies for M in (b.Jv, b.Jw, b.R, b.I)]
    if any(M.has(sp.Float) for M in mats):
        return None
    pairs = [(s, c) for p in cs if p is not None for c, s in [p]]
    trig = [x for pair in pairs for x in pair]
    others = sorted(set().union(*(M.free_symbols for M in mats), (b.m for b in bodies)) - set(trig), key=sp.default_sort_key)
    R, *gens = poly_ring(trig + others, QQ)
    circle = [gens[2 * k] ** 2 + gens[2 * k + 1] ** 2 - 1 for k in range(len(pairs))]

    def ring_matrix(M: sp.Matrix) -> list[list[Any]]:
        return [[R.from_expr(M[i, j]) for j in range(M.shape[1])] for i in range(M.shape[0])]

    def mul(A: list[list[Any]], B: list[list[Any]]) -> list[list[Any]]:
        return [[sum((A[i][k] * B[k][j] for k in range(len(B))), R.zero) for j in range(len(B[0]))] for i in range(len(A))]

    def transpose(A: list[list[Any]]) -> list[list[Any]]:
        return [list(r) for r in zip(*A, strict=True)]

    try:
        W = [[R.zero] * n for _ in range(n)]
        for b in bodies:
            Jv, Jw, Rot, I = (ring_matrix(M) for M in (b.Jv, b.Jw, b.R, b.I))
            mass = R.from_expr(b.m)
            linear = mul(transpose(Jv), Jv)
            RIR = mul(mul(Rot, I), transpose(Rot))
            angular = mul(mul(transpose(Jw), RIR), Jw)
            for i in range(n):
                for j in range(n):
                    W[i][j] += mass * linear[i][j] + angular[i][j]
    except ValueError:  # PolyRing.from_expr: not a polynomial over QQ in these generators
        return None
    return sp.Matrix([[(W[i][j].rem(circle) if circle else W[i][j]).as_expr() for j in range(n)] for i in range(n)])


def _reduced(e: sp.Expr, cs: list) -> sp.Expr:
    """``e`` expanded, with every ``s_k^2`` (``s_k, c_k`` a joint angle's sine and cosine symbols) replaced by
    ``1 - c_k^2``: the remainder of ``e`` modulo ``s_k^2 + c_k^2 - 1``, unique, so equal entries print alike
    and the cancellations of the kinetic energy happen exactly, term by term."""
    e = sp.expand(e)
    cos_of = {p[1]: p[0] for p in cs if p is not None}
    if not any(x.is_Pow and x.base in cos_of and x.exp >= 2 for x in sp.preorder_traversal(e)):
        return e
    return sp.expand(e.replace(lambda x: x.is_Pow and x.base in cos_of and x.exp >= 2,
                               lambda x: x.base ** (x.exp % 2) * (1 - cos_of[x.base] ** 2) ** (x.exp // 2)))


def _d_dq(e: sp.Expr, j: int, q: list, cs: list) -> sp.Expr:
    """``de/dq_j`` of a polynomial in the angles' cosines and sines (``dc/dq = -s``, ``ds/dq = c``) and the
    sliding coordinates."""
    if cs[j] is None:
        return sp.diff(e, q[j])
    c, s = cs[j]
    return sp.expand(-s * sp.diff(e, c) + c * sp.diff(e, s))


def dh_values(spec: ArmSpec) -> dict[str, float]:
    v: dict[str, float] = {"g": spec.gravity}
    for i, lk in enumerate(spec.links):
        k = i + 1
        v[f"a{k}"] = lk.a
        v[f"d{k}"] = lk.d
        v[f"m{k}"] = lk.mass
        v[f"b{k}"] = lk.friction
        for ax, c in zip("xyz", _rows(lk.com, "com"), strict=True):
            v[f"c{ax}{k}"] = c
        inertia = _rows(lk.inertia, "inertia")
        for r in range(3):
            for c in range(3):
                v["I" + "xyz"[r] + "xyz"[c] + str(k)] = _rows(inertia[r], "inertia")[c]
    return v
