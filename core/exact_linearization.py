"""Local exact linearization and decoupling of the end effector (Kreutz 1987, theorem LEL).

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

from math import comb

import numpy as np

from .model import ArmModel
from .oppoint import IO, OperatingPoint

MAX_MINORS = 28
MAX_SYMBOLIC_N = 4  # trigsimp of the minors (planar chain, measured): 0.5 s at n = 3, 4 s at n = 4, 120 s at n = 6
RTOL, ATOL = 1e-10, 1e-12


FD_STEP = 1e-6  # numeric models: central difference of J(q) along q' (error ~ step^2)


def _is_symbolic(model) -> bool:
    return getattr(model, "symbolic", True)


def _numeric_kinematics(model):
    """``h(q)``, ``J(q)`` (exact, complex step) and ``J'(q, q') q'`` (central difference of ``J``
    along ``q'``) of a numeric chain (URDF), which has no symbolic ``h``."""

    def hq(q):
        return np.asarray(model.ee_position(np.asarray(q, float)), float)

    def Jq(q):
        return np.asarray(model.ee_jacobian(np.asarray(q, float)), float)

    def Jdq(q, v):
        q, v = np.asarray(q, float), np.asarray(v, float)
        s = FD_STEP / max(1.0, float(np.abs(v).max()))
        return (Jq(q + s * v) - Jq(q - s * v)) @ v / (2 * s)

    return hq, Jq, Jdq


def _kinematics(model: ArmModel):
    """Numeric kernels ``J(q)`` and ``J'(q, q') q'`` with the parameter values substituted."""
    if not _is_symbolic(model):
        return _numeric_kinematics(model)
    import sympy as sp

    h = model.numeric(model.ee)
    J = h.jacobian(model.q)
    dq = sp.Matrix(model.dq)
    Jd_dq = (J * dq).jacobian(model.q) * dq  # (dJ/dt) q' = sum_k dJ/dq_k q'_k q'
    fh = sp.lambdify([model.q], h, modules="numpy", cse=True)
    fJ = sp.lambdify([model.q], J, modules="numpy", cse=True)
    fJd = sp.lambdify([model.q, model.dq], Jd_dq, modules="numpy", cse=True)
    m, n = J.shape

    def hq(q):
        return np.array(fh(list(q)), dtype=float).reshape(m)

    def Jq(q):
        return np.array(fJ(list(q)), dtype=float).reshape(m, n)

    def Jdq(q, v):
        return np.array(fJd(list(q), list(v)), dtype=float).reshape(m)

    return hq, Jq, Jdq


def linearizing_feedback(model: ArmModel):
    """``tau(q, q', u)`` of eqs. (21)-(22) for the model's end effector (all joints actuated)."""
    hq, Jq, Jdq = _kinematics(model)
    n = model.n
    if not _is_symbolic(model):
        def bias(q, dq):
            return np.asarray(model.bias(q, dq), float)

        def mass(q):
            return np.asarray(model.mass_matrix(q), float)
    else:
        k = model.kernels
        p = np.array([model.params[s] for s in model.param_symbols], dtype=float)

        def bias(q, dq):
            return np.asarray(k.h(np.asarray(q, float), np.asarray(dq, float), p), dtype=float).reshape(n)

        def mass(q):
            return np.asarray(k.W(np.asarray(q, float), p), dtype=float)

    def tau(q, dq, u):
        J = Jq(q)
        rhs = np.asarray(u, float) - Jdq(q, dq)
        if J.shape[0] == n:
            xi = np.linalg.solve(J, rhs)  # eq. (23)
        else:
            xi = J.T @ np.linalg.solve(J @ J.T, rhs)  # minimum-norm solution of (22)
        return mass(q) @ xi + bias(q, dq)  # eq. (21)

    return tau, hq, Jq, Jdq


def singular_configurations(model: ArmModel) -> dict:
    """Where ``J = dh/dq`` loses rank: every ``m x m`` minor zero (symbolic, simplified)."""
    if not _is_symbolic(model):
        return {"condition": f"rank J < {model.ee.shape[0]} iff every minor of J = dh/dq of that size vanishes", "equations": [],
                "solutions": None, "listed": False,
                "reason": "numeric model (URDF): no symbolic h(q), so the minors are not listed; `armrank sweep --metric lel` maps them"}
    import sympy as sp
    from itertools import combinations

    J = model.ee.jacobian(model.q)
    m, n = J.shape
    out: dict = {"condition": f"rank J < {m} iff every {m} x {m} minor of J = dh/dq vanishes", "equations": [],
                 "solutions": None, "listed": False, "reason": None}
    if m > n:
        out["condition"] = f"J is {m} x {n} with m > n: rank J < m everywhere"
        out["reason"] = "every configuration is singular for this output"
        return out
    count = comb(n, m)
    if n > MAX_SYMBOLIC_N:
        out["reason"] = (f"not listed: the symbolic simplification of the {count} minors is limited to n <= "
                         f"{MAX_SYMBOLIC_N} joints (its cost grows steeply); the rank at the point is still decided numerically")
        return out
    if count > MAX_MINORS:
        out["reason"] = f"{count} minors of size {m} (cap {MAX_MINORS}); not listed"
        return out
    minors = []
    for cols in combinations(range(n), m):
        d = sp.factor(sp.trigsimp(J[:, list(cols)].det()))
        minors.append(d)
        out["equations"].append(f"{sp.sstr(d)} = 0")
    out["listed"] = True
    if m == n:
        try:
            var = model.q[-1]
            sols = sp.solve(minors[0], var)
            out["solutions"] = [f"{var} = {sp.sstr(s)}" for s in sols]
            if sols:
                out["solutions_note"] = "principal solutions of sympy.solve; add multiples of the period where trigonometric"
        except (NotImplementedError, ValueError):
            out["solutions"] = None
    return out


def closed_loop_check(model: ArmModel, point: OperatingPoint, t_final: float = 1.0) -> dict:
    """Integrate the arm under the feedback (21)-(22) and compare ``y(t)`` with the double integral of ``u``.

    ``u_i(t) = a_i sin(w_i t)`` so that ``y_i(t) = y_i(0) + (y_i'(0) + a_i / w_i) t - a_i / w_i^2 sin(w_i t)``.
    Starts at the operating point with a nonzero joint velocity; stops if ``J`` nears a singularity.
    """
    from scipy.integrate import solve_ivp

    tau, hq, Jq, Jdq = linearizing_feedback(model)
    n = model.n
    m = model.ee.shape[0]
    a = np.array([0.3 * (-1) ** i / (1 + 0.5 * i) for i in range(m)])
    w = np.array([2.0 + i for i in range(m)])
    q0 = np.asarray(point.q, float)
    dq0 = np.array([0.2 * (-1) ** i for i in range(n)])

    def u(t):
        return a * np.sin(w * t)

    def rhs(t, z):
        q, dq = z[:n], z[n:]
        return np.concatenate([dq, model.accel(q, dq, tau(q, dq, u(t)))])

    def near_singular(t, z):
        sv = np.linalg.svd(Jq(z[:n]), compute_uv=False)
        return sv[-1] / sv[0] - 1e-3

    near_singular.terminal = True
    sol = solve_ivp(rhs, (0.0, t_final), np.concatenate([q0, dq0]), method="DOP853", rtol=RTOL, atol=ATOL,
                    dense_output=False, events=near_singular, t_eval=np.linspace(0.0, t_final, 201))
    y0 = hq(q0)
    dy0 = Jq(q0) @ dq0
    errs, derrs, res, smin = [], [], [], np.inf
    for t, z in zip(sol.t, sol.y.T):
        q, dq = z[:n], z[n:]
        pred = y0 + (dy0 + a / w) * t - a / w**2 * np.sin(w * t)
        dpred = dy0 + a / w - a / w * np.cos(w * t)
        J = Jq(q)
        errs.append(np.abs(hq(q) - pred).max())
        derrs.append(np.abs(J @ dq - dpred).max())
        ddq = model.accel(q, dq, tau(q, dq, u(t)))
        res.append(np.abs(J @ ddq + Jdq(q, dq) - u(t)).max())
        smin = min(smin, float(np.linalg.svd(J, compute_uv=False)[-1]))
    stopped = sol.status == 1
    return {
        "ran": True,
        "integrator": f"scipy solve_ivp DOP853, rtol {RTOL:g}, atol {ATOL:g}",
        "input": "u_i(t) = a_i sin(w_i t)",
        "a": a,
        "w": w,
        "t_final": float(sol.t[-1]),
        "stopped_near_singularity": bool(stopped),
        "initial_q": q0,
        "initial_dq": dq0,
        "samples": len(sol.t),
        "max_abs_error_y": float(max(errs)),
        "max_abs_error_dy": float(max(derrs)),
        "max_abs_residual_y_ddot_minus_u": float(max(res)),
        "min_jacobian_singular_value": smin,
        "ok": bool(sol.success and max(errs) < 1e-6 and not stopped),
    }


def exact_linearization(model: ArmModel, point: OperatingPoint, io: IO, check: bool = True) -> dict:
    """Theorem LEL at the operating point for ``y = model.ee`` (a plain, JSON-ready dict)."""
    if model.ee is None:
        return {"computed": False, "reason": f"the {model.kind} model {model.name!r} has no end-effector kinematics h(q)"}
    n = model.n
    m = int(model.ee.shape[0])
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
    out = {
        "computed": True,
        "output": "ee",
        "output_expr": [str(e) for e in model.ee] if _is_symbolic(model) else [f"tip {a}" for a in model.ee.labels],
        "output_dim": m,
        "n": n,
        "jacobian": J0,
        "jacobian_singular_values": sv,
        "jacobian_tolerance": tol,
        "jacobian_rank": r,
        "rank_condition": bool(condition),
        "theorem_applies": applies,
        "lel": bool(condition and applies),
        "reason": reason,
        "feedback": {
            "tau": "W(q) xi + V(q, dq) dq + F dq + X(q)  (eq. 21)",
            "xi": ("J(q) xi = -J'(q, dq) dq + u  (eq. 22); xi = J^-1 (u - J' dq)  (eq. 23)" if m == n else
                   "J(q) xi = -J'(q, dq) dq + u  (eq. 22); minimum-norm xi = J^T (J J^T)^-1 (u - J' dq)"),
        },
        "method": "Kreutz 1987, theorem LEL (eqs. 21-23)",
        "singular_configurations": singular_configurations(model),
        "closed_loop_check": None,
    }
    if check and out["lel"]:
        out["closed_loop_check"] = closed_loop_check(model, point)
    elif check:
        out["closed_loop_check"] = {"ran": False, "reason": "theorem LEL does not hold at the point: " + reason}
    return out
