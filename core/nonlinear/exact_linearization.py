"""Local exact linearization and decoupling of the end effector (Kreutz 1987, theorem LEL).

(Over 500 lines: the theorem's test, its singular configurations and the closed-loop check that verifies the
feedback (21)-(22) are one result, LELResult.)

For ``M(q) q'' + V(q, q') = tau`` with output ``y = h(q) in R^m`` (armrank: ``W z2' + V z2 + F z2 + X
= u``, ``y = model.ee``) and ``J = dh/dq``, theorem LEL says: the arm can be exactly linearized
and decoupled, ``y'' = u``, near ``q'`` iff ``m <= n`` and ``rank J(q') = m``; the feedback is

    tau = W(q) xi + (V(q, q') q' + F q' + X(q))              (21)
    J(q) xi = -J'(q, q') q' + u                               (22)

(for ``m = n``: ``xi = J^-1 (u - J' q')``, eq. 23; for ``m < n`` armrank takes the minimum-norm
solution ``xi = J^T (J J^T)^-1 (u - J' q')``).  The theorem's system (20) has ``tau in R^n``: with a
passive joint it does not apply.

The singular configurations (where ``J`` loses rank) are where every ``m x m`` minor of ``J``
vanishes; the minors are computed and simplified symbolically (``m = n``: ``det J = 0`` is also
solved), for at most ``MAX_MINORS`` minors.  The closed-loop check integrates the arm under the
feedback with scipy's ``solve_ivp`` and compares ``y(t)`` with ``y(0) + y'(0) t + int int u``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from math import comb
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from armrank.core.cache import LRU
from armrank.core.errors import ComputationError
from armrank.core.model.io import IO
from armrank.core.model.numeric import NumericChainModel
from armrank.core.model.protocol import ArmDynamics, has_expressions
from armrank.core.nonlinear.outcome import NotComputed
from armrank.core.operating.point import OperatingPoint

if TYPE_CHECKING:  # annotations only: the numeric engine never imports sympy
    from armrank.core.model.symbolic import ArmModel

MAX_MINORS = 28
MAX_MINOR_TERMS = 400  # a minor's expanded terms above which its simplification (seconds per hundred terms) is not tried
MAX_SOLVED_TERMS = 2  # a square J's determinant is solved for q_n when it is a + b trig(...) at most
MAX_SYMBOLIC_N = 4  # general minors (DH, m > 2) need trigsimp, whose cost grows steeply with n
RTOL, ATOL = 1e-10, 1e-12


FD_STEP = 1e-5  # numeric chains: central difference of the exact (complex-step) J along q' for J' q'


Kernel = Callable[..., np.ndarray]


@dataclass
class SingularConfigurations:
    """Where ``J = dh/dq`` loses rank: the ``m x m`` minors set to zero (``listed`` when they were
    simplified), and for ``m = n`` the solutions of ``det J = 0`` in the last joint."""

    condition: str
    equations: list[str] = field(default_factory=list)
    solutions: list[str] | None = None
    listed: bool = False
    reason: str | None = None  # why the minors were not listed
    solutions_note: str | None = None


@dataclass(frozen=True)
class ClosedLoopCheck:
    """The arm integrated under the feedback (21)-(22) against ``y(t) = y(0) + y'(0) t + int int u``."""

    integrator: str
    input: str
    a: np.ndarray
    w: np.ndarray
    t_final: float
    stopped_near_singularity: bool
    initial_q: np.ndarray
    initial_dq: np.ndarray
    samples: int
    max_abs_error_y: float
    max_abs_error_dy: float
    max_abs_residual_y_ddot_minus_u: float
    min_jacobian_singular_value: float
    ok: bool
    ran: Literal[True] = True


@dataclass(frozen=True)
class ClosedLoopSkipped:
    """The closed-loop check did not run (theorem LEL does not hold at the point)."""

    reason: str
    ran: Literal[False] = False


@dataclass(frozen=True)
class LELResult:
    """Theorem LEL at the operating point for ``y = h(q)``: ``lel`` when ``m <= n``, ``rank J(q0) = m``
    and every joint has a motor; ``feedback_tau``, ``feedback_xi`` are eqs. (21)-(23) as text."""

    output: str
    output_expr: list[str]
    output_dim: int
    n: int
    jacobian: np.ndarray
    jacobian_singular_values: np.ndarray
    jacobian_tolerance: float
    jacobian_rank: int
    rank_condition: bool
    theorem_applies: bool
    lel: bool
    reason: str
    feedback_tau: str
    feedback_xi: str
    method: str
    singular_configurations: SingularConfigurations
    closed_loop_check: ClosedLoopCheck | ClosedLoopSkipped | None
    computed: Literal[True] = True


def _kinematics(model: ArmDynamics) -> tuple[Kernel, Kernel, Kernel]:
    """Numeric kernels ``h(q)``, ``J(q)`` and ``J'(q, q') q'`` with the parameter values substituted.

    Numeric chains: ``h`` and ``J`` exact (forward kinematics, complex step), ``J' q' = (J(q + e q') -
    J(q - e q')) q' / (2 e)`` with ``e = FD_STEP`` (truncation ~ e^2, round-off ~ 1e-16 / e: about 1e-10)."""
    if not has_expressions(model):
        jac = model.tip_jacobian if isinstance(model, NumericChainModel) else model.ee_jacobian  # one-off points: uncached

        def Jdq_num(q, v):
            q, v = np.asarray(q, float), np.asarray(v, float)
            return (jac(q + FD_STEP * v) - jac(q - FD_STEP * v)) @ v / (2 * FD_STEP)

        return model.ee_position, model.ee_jacobian, Jdq_num
    import sympy as sp

    from armrank.core.model.symbolic import lambdify_numpy

    built = _symbolic_parts(model)  # shared by every model with this h(q): a parameter edit re-uses it
    h, J = built["h"], built["J"]
    ps = list(model.param_symbols)
    p = [float(model.params[s]) for s in ps]
    m, n = J.shape

    def kernel(name):  # each kernel lambdified on first use (parameters are arguments): the rank test needs only J
        if name not in built:
            if name == "fh":
                built[name] = lambdify_numpy([model.q, ps], h)
            elif name == "fJ":
                built[name] = lambdify_numpy([model.q, ps], J)
            else:
                dq = sp.Matrix(model.dq)
                Jd_dq = (J * dq).jacobian(model.q) * dq  # (dJ/dt) q' = sum_k dJ/dq_k q'_k q'
                built[name] = lambdify_numpy([model.q, model.dq, ps], Jd_dq)
        return built[name]

    def hq(q):
        return np.array(kernel("fh")(list(q), p), dtype=float).reshape(m)

    def Jq(q):
        return np.array(kernel("fJ")(list(q), p), dtype=float).reshape(m, n)

    def Jdq(q, v):
        return np.array(kernel("fJd")(list(q), list(v), p), dtype=float).reshape(m)

    return hq, Jq, Jdq


_PARTS_MAX = 32
_PARTS: LRU[tuple, dict] = LRU("armrank.core.nonlinear.exact_linearization.parts", _PARTS_MAX)
"""(h(q), q, parameter symbols) -> J, lambdified kernels, singular configurations (shared, filled in as used)."""


def _symbolic_parts(model: ArmModel) -> dict:
    """The symbolic pieces of theorem LEL that do not depend on parameter values, built once per ``h(q)``."""
    h = model.ee
    if h is None:
        raise ComputationError(f"model {model.name!r} has no end-effector kinematics")
    key = (tuple(h), tuple(model.q), tuple(model.param_symbols))
    parts = _PARTS.get(key)
    if parts is None:
        from armrank.core.model.derivative import jacobian

        parts = {"h": h, "J": jacobian(h, model.q)}
        _PARTS.put(key, parts)
    return parts


def linearizing_feedback(model: ArmDynamics) -> tuple[Kernel, Kernel, Kernel, Kernel]:
    """``tau(q, q', u)`` of eqs. (21)-(22) for the model's end effector (all joints actuated)."""
    hq, Jq, Jdq = _kinematics(model)
    parts = _feedback_parts(model, Jq, Jdq)

    def tau(q, dq, u):
        return parts(q, dq, u)[0]

    return tau, hq, Jq, Jdq


def _feedback_parts(model: ArmDynamics, Jq: Kernel, Jdq: Kernel) -> Callable[..., tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """``(tau, W(q), b)`` at ``(q, q', u)``: the torque of eqs. (21)-(22) with the mass matrix and the bias
    ``b = V q' + F q' + X`` it is made of, so the closed loop's ``W^-1 (tau - b)`` (eq. 19) needs no second evaluation."""
    n = model.n
    mass, bias = model.mass_matrix, model.bias

    def parts(q, dq, u):
        J = Jq(q)
        rhs = np.asarray(u, float) - Jdq(q, dq)
        if J.shape[0] == n:  # noqa: SIM108 - one branch per equation of the paper, each with its reference
            xi = np.linalg.solve(J, rhs)  # eq. (23)
        else:
            xi = J.T @ np.linalg.solve(J @ J.T, rhs)  # minimum-norm solution of (22)
        W, b = mass(q), bias(q, dq)
        return W @ xi + b, W, b  # eq. (21)

    return parts


def accel_under_feedback(parts: Callable[..., tuple[np.ndarray, np.ndarray, np.ndarray]]) -> Callable[..., np.ndarray]:
    """``q''(q, q', u)`` of the arm under the feedback ``parts`` (:func:`_feedback_parts`): ``model.accel(q, q',
    tau)`` with the ``W`` and ``b`` the feedback computed, the same arithmetic (``solve(W, tau - b)``, eq. 19;
    tests/test_exact_linearization.py checks it bit for bit) with one evaluation of each instead of two."""

    def accel(q, dq, u):
        tau, W, b = parts(q, dq, u)
        return np.linalg.solve(W, tau - b)

    return accel


def simplify_minor(d):
    """A minor of ``J`` in canonical trigonometric form: products of sines and cosines turned into
    sines and cosines of sums (``fu.TR8``), expanded, grouped per trigonometric factor.

    An identity transformation, like ``trigsimp``, but linear in the number of terms, so the minors
    of a 6-link chain stay affordable; for n <= 4 it prints what ``factor(trigsimp(.))`` prints."""
    import sympy as sp
    from sympy.simplify.fu import TR8

    from armrank.core.arms.lagrange import tidy

    return sp.factor_terms(tidy(TR8(sp.expand(d))))


def _minor_2x2(a: Any, b: Any, c: Any, e: Any) -> Any:  # sympy expressions (sympy is imported inside)
    """``a e - b c`` in the form of :func:`simplify_minor`, by the product-to-sum formulas applied
    term by term (``sin x cos y = (sin(x + y) + sin(x - y)) / 2`` ...), without expanding the whole
    product; ``None`` when a term is not ``coefficient * sin|cos(linear argument)``."""
    import sympy as sp

    def terms(x):
        out = []
        for t in sp.Add.make_args(sp.expand(x)):
            coeff, trig = t.as_independent(sp.sin, sp.cos, as_Add=False)
            if trig == 1:
                out.append((coeff, None, None))
            elif isinstance(trig, (sp.sin, sp.cos)):
                out.append((coeff, type(trig), trig.args[0]))
            else:
                return None
        return out

    ts = [terms(x) for x in (a, e, b, c)]
    if any(t is None for t in ts):
        return None
    groups: dict = {}

    def add(coeff, fn, arg):
        v = fn(arg) if fn is not None else sp.S.One
        cf, trig = v.as_independent(sp.sin, sp.cos, as_Add=False)
        if trig != 0 and cf != 0:
            groups.setdefault(trig, []).append(coeff * cf)

    S, C = sp.sin, sp.cos
    for sign, (P, Q) in ((1, (ts[0], ts[1])), (-1, (ts[2], ts[3]))):
        for c1, f1, x1 in P:
            for c2, f2, x2 in Q:
                k = sign * c1 * c2
                if f1 is None or f2 is None:
                    f, x = (f2, x2) if f1 is None else (f1, x1)
                    add(k, f, x)
                elif f1 is S and f2 is S:  # sin x sin y = (cos(x - y) - cos(x + y)) / 2
                    add(k / 2, C, x1 - x2)
                    add(-k / 2, C, x1 + x2)
                elif f1 is C and f2 is C:
                    add(k / 2, C, x1 - x2)
                    add(k / 2, C, x1 + x2)
                else:  # sin x cos y = (sin(x + y) + sin(x - y)) / 2
                    xs, xc = (x1, x2) if f1 is S else (x2, x1)
                    add(k / 2, S, xs + xc)
                    add(k / 2, S, xs - xc)
    out = []
    for trig in sorted(groups, key=sp.default_sort_key):
        cf = sp.expand(sp.Add(*groups[trig]))
        if cf != 0:
            out.append(sp.factor_terms(cf) * trig)
    return sp.factor_terms(sp.Add(*out))


def expanded_det(sub):
    """``expand(det sub)`` by sympy (``Matrix.det``, its ``dotprodsimp``, then ``expand``): the reference of
    :func:`_general_minor`, and its path for entries that are not trigonometric polynomials over QQ."""
    import sympy as sp

    return sp.expand(sub.det())


def _general_minor(sub, q: list) -> tuple[int, Callable[[], Any]]:
    """``(terms, value)`` of a minor: the number of terms of ``expand(det sub)`` (what ``MAX_MINOR_TERMS`` caps)
    and a function giving ``det sub`` (for :func:`simplify_minor`), both from :mod:`trigpoly` (the Leibniz formula in
    polynomial rings, product-to-sum as it goes) when the entries are trigonometric polynomials over QQ, else by
    :func:`expanded_det`.  ``simplify_minor`` of either value prints the same (tests/test_trigpoly.py)."""
    import sympy as sp

    from armrank.core.nonlinear import trigpoly

    terms = trigpoly.expanded_term_count(sub, q)
    if terms is None:
        full = expanded_det(sub)
        return len(sp.Add.make_args(full)), lambda: full

    def value():
        d = trigpoly.trig_det(sub, q)
        return expanded_det(sub) if d is None else d

    return terms, value


def singular_configurations(model: ArmDynamics) -> SingularConfigurations:
    """Where ``J = dh/dq`` loses rank: every ``m x m`` minor zero (symbolic, simplified; computed once per ``h(q)``)."""
    m = model.ee_dim
    out = SingularConfigurations(f"rank J < {m} iff every {m} x {m} minor of J = dh/dq vanishes")
    if not has_expressions(model):
        out.reason = "the numeric engine has no symbolic J(q); analyse with --engine symbolic to list the minors"
        return out
    import copy

    parts = _symbolic_parts(model)
    if "singular" not in parts:
        parts["singular"] = _singular_minors(parts["J"], model, out)
    return copy.deepcopy(parts["singular"])


def _singular_minors(J, model: ArmModel, out: SingularConfigurations) -> SingularConfigurations:
    from itertools import combinations

    import sympy as sp

    m, n = J.shape
    if m > n:
        out.condition = f"J is {m} x {n} with m > n: rank J < m everywhere"
        out.reason = "every configuration is singular for this output"
        return out
    count = comb(n, m)
    if n > MAX_SYMBOLIC_N and m != 2:  # 2 x 2 minors go by product-to-sum (simplify_minor) at any n
        out.reason = (f"not listed: the symbolic simplification of the {count} minors is limited to n <= "
                         f"{MAX_SYMBOLIC_N} joints (its cost grows steeply); the rank at the point is still decided numerically")
        return out
    if count > MAX_MINORS:
        out.reason = f"{count} minors of size {m} (cap {MAX_MINORS}); not listed"
        return out
    from armrank.core.nonlinear import trigpoly

    minors = []
    fast = trigpoly.minors_2xn(J, model.q) if m == 2 else None
    for index, cols in enumerate(combinations(range(n), m)):
        sub = J[:, list(cols)]
        d = fast[index] if fast is not None else _minor_2x2(sub[0, 0], sub[0, 1], sub[1, 0], sub[1, 1]) if m == 2 else None
        if d is None:
            terms, value = _general_minor(sub, model.q)
            if terms > MAX_MINOR_TERMS:
                out.equations, out.reason = [], (f"not listed: a {m} x {m} minor has {terms} terms before simplification (cap "
                                                 f"{MAX_MINOR_TERMS}); the rank at the point is still decided numerically")
                return out
            d = simplify_minor(value())
        minors.append(d)
        out.equations.append(f"{sp.sstr(d)} = 0")
    out.listed = True
    if m == n:
        from armrank.core.arms.lagrange import trig_pairs

        terms = len(trig_pairs(minors[0]))
        if terms > MAX_SOLVED_TERMS:
            out.solutions = None
            out.solutions_note = (f"not solved: the minor has {terms} trigonometric terms (sympy.solve is tried on at most "
                                  f"{MAX_SOLVED_TERMS}; its cost explodes beyond)")
            return out
        try:
            var = model.q[-1]
            sols = sp.solve(minors[0], var)
            out.solutions = [f"{var} = {sp.sstr(s)}" for s in sols]
            if sols:
                out.solutions_note = "principal solutions of sympy.solve; add multiples of the period where trigonometric"
        except (NotImplementedError, ValueError):
            out.solutions = None
    return out


def closed_loop_check(model: ArmDynamics, point: OperatingPoint, t_final: float = 1.0) -> ClosedLoopCheck:
    """Integrate the arm under the feedback (21)-(22) and compare ``y(t)`` with the double integral of ``u``.

    ``u_i(t) = a_i sin(w_i t)`` so that ``y_i(t) = y_i(0) + (y_i'(0) + a_i / w_i) t - a_i / w_i^2 sin(w_i t)``.
    Starts at the operating point with a nonzero joint velocity; stops if ``J`` nears a singularity.
    """
    from scipy.integrate import solve_ivp

    hq, Jq, Jdq = _kinematics(model)
    accel = accel_under_feedback(_feedback_parts(model, Jq, Jdq))
    n = model.n
    m = model.ee_dim
    a = np.array([0.3 * (-1) ** i / (1 + 0.5 * i) for i in range(m)])
    w = np.array([2.0 + i for i in range(m)])
    q0 = np.asarray(point.q, float)
    dq0 = np.array([0.2 * (-1) ** i for i in range(n)])

    def u(t):
        return a * np.sin(w * t)

    def rhs(t, z):
        q, dq = z[:n], z[n:]
        return np.concatenate([dq, accel(q, dq, u(t))])

    def near_singular(t, z):
        sv = np.linalg.svd(Jq(z[:n]), compute_uv=False)
        return sv[-1] / sv[0] - 1e-3

    near_singular.terminal = True  # type: ignore[attr-defined]  # solve_ivp reads the event's attribute
    sol = solve_ivp(rhs, (0.0, t_final), np.concatenate([q0, dq0]), method="DOP853", rtol=RTOL, atol=ATOL,
                    dense_output=False, events=near_singular, t_eval=np.linspace(0.0, t_final, 201))
    y0 = hq(q0)
    dy0 = Jq(q0) @ dq0
    errs, derrs, res, smin = [], [], [], np.inf
    for t, z in zip(sol.t, sol.y.T, strict=True):
        q, dq = z[:n], z[n:]
        pred = y0 + (dy0 + a / w) * t - a / w**2 * np.sin(w * t)
        dpred = dy0 + a / w - a / w * np.cos(w * t)
        J = Jq(q)
        errs.append(np.abs(hq(q) - pred).max())
        derrs.append(np.abs(J @ dq - dpred).max())
        ddq = accel(q, dq, u(t))
        res.append(np.abs(J @ ddq + Jdq(q, dq) - u(t)).max())
        smin = min(smin, float(np.linalg.svd(J, compute_uv=False)[-1]))
    stopped = sol.status == 1
    return ClosedLoopCheck(
        integrator=f"scipy solve_ivp DOP853, rtol {RTOL:g}, atol {ATOL:g}",
        input="u_i(t) = a_i sin(w_i t)",
        a=a,
        w=w,
        t_final=float(sol.t[-1]),
        stopped_near_singularity=bool(stopped),
        initial_q=q0,
        initial_dq=dq0,
        samples=len(sol.t),
        max_abs_error_y=float(max(errs)),
        max_abs_error_dy=float(max(derrs)),
        max_abs_residual_y_ddot_minus_u=float(max(res)),
        min_jacobian_singular_value=smin,
        ok=bool(sol.success and max(errs) < 1e-6 and not stopped),
    )


def exact_linearization(model: ArmDynamics, point: OperatingPoint, io: IO, check: bool = True) -> LELResult | NotComputed:
    """Theorem LEL at the operating point for ``y = model.ee``."""
    if model.ee is None:
        return NotComputed(f"the {model.kind} model {model.name!r} has no end-effector kinematics h(q)")
    n = model.n
    m = model.ee_dim
    _h, Jq, _Jd = _kinematics(model)
    J0 = Jq(point.q)
    sv = np.linalg.svd(J0, compute_uv=False)
    tol = float(max(J0.shape) * np.finfo(float).eps * (sv.max() if sv.size else 0.0))
    r = int(np.sum(sv > tol))
    passive = [j + 1 for j in range(n) if j not in io.actuated]
    condition = m <= n and r == m
    applies = not passive
    if not applies:
        reason = (f"theorem LEL is for tau in R^n (system 20); joint(s) {', '.join(map(str, passive))} have no motor, "
                  "so the feedback (21) cannot be applied")
    elif m > n:
        reason = f"m = {m} outputs > n = {n} joints: J cannot be onto"
    elif r < m:
        reason = f"rank J(q0) = {r} < m = {m}: q0 is a singular configuration"
    else:
        reason = f"m = {m} <= n = {n} and rank J(q0) = {m}: y'' = u by the feedback (21)-(22)"
    lel = bool(condition and applies)
    singular = singular_configurations(model)
    loop: ClosedLoopCheck | ClosedLoopSkipped | None = None
    if check and lel:
        loop = closed_loop_check(model, point)
    elif check:
        loop = ClosedLoopSkipped("theorem LEL does not hold at the point: " + reason)
    return LELResult(
        output="ee",
        output_expr=model.ee_outputs(),
        output_dim=m,
        n=n,
        jacobian=J0,
        jacobian_singular_values=sv,
        jacobian_tolerance=tol,
        jacobian_rank=r,
        rank_condition=bool(condition),
        theorem_applies=applies,
        lel=lel,
        reason=reason,
        feedback_tau="W(q) xi + V(q, dq) dq + F dq + X(q)  (eq. 21)",
        feedback_xi=("J(q) xi = -J'(q, dq) dq + u  (eq. 22); xi = J^-1 (u - J' dq)  (eq. 23)" if m == n else
                     "J(q) xi = -J'(q, dq) dq + u  (eq. 22); minimum-norm xi = J^T (J J^T)^-1 (u - J' dq)"),
        method="Kreutz 1987, theorem LEL (eqs. 21-23)",
        singular_configurations=singular,
        closed_loop_check=loop,
    )

