"""Peer implementations the benchmark runs on the same arms as armrank (dev-only).

The planar n-link chain: identical uniform rods (m, l, lc = l/2, I = m l^2 / 12 about the centre),
vertical plane, relative joint angles, q = 0 hanging straight down; linearized at that
equilibrium with every joint driven.  The KanesMethod peers also run in absolute link angles (each link
oriented from the ground frame: far smaller expressions, the formulation whose 3.95 s issue 25 quotes), and
their A, B are brought back to the relative angles armrank uses.
"""

from __future__ import annotations

import time

import numpy as np


def _chain_bodies(n: int, m: float, l: float, lagrange: bool = False, absolute: bool = False):
    import sympy as sp
    from sympy.physics import mechanics as me

    q = me.dynamicsymbols(f"q1:{n + 1}")
    u = [qi.diff() for qi in q] if lagrange else me.dynamicsymbols(f"u1:{n + 1}")
    T = me.dynamicsymbols(f"T1:{n + 1}")
    g = sp.Symbol("g")
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    frames, bodies, loads = [], [], []
    prev_frame, prev_point = N, O
    for i in range(n):
        base = N if absolute else prev_frame  # absolute: q[i] is link i's angle from the ground frame
        Fi = base.orientnew(f"L{i + 1}", "Axis", [q[i], N.z])
        Fi.set_ang_vel(base, u[i] * N.z)
        Ci = prev_point.locatenew(f"C{i + 1}", -l / 2 * Fi.y)
        Ci.v2pt_theory(prev_point, N, Fi)
        Pi = prev_point.locatenew(f"P{i + 1}", -l * Fi.y)
        Pi.v2pt_theory(prev_point, N, Fi)
        I = me.inertia(Fi, 0, 0, m * l**2 / 12)
        bodies.append(me.RigidBody(f"B{i + 1}", Ci, Fi, m, (I, Ci)))
        loads.append((Ci, -m * g * N.y))
        loads.append((Fi, T[i] * N.z))
        if i > 0:
            loads.append((prev_frame, -T[i] * N.z))
        frames.append(Fi)
        prev_frame, prev_point = Fi, Pi
    return q, u, T, g, bodies, loads, N, O


def to_relative(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A, B in absolute link angles -> relative joint angles: theta = S q with S lower triangular ones, for the
    angles and the rates alike (x_abs = diag(S, S) x_rel); the torques are the same inputs."""
    n = A.shape[0] // 2
    S = np.kron(np.eye(2), np.tril(np.ones((n, n))))
    return np.linalg.solve(S, A @ S), np.linalg.solve(S, B)


def _kane_derive(n: int, m: float, l: float, absolute: bool):
    """The chain's Kane equations as a practitioner writes them (q' = u): the ``KanesMethod`` and its symbols."""
    from sympy.physics import mechanics as me

    q, u, T, g, bodies, loads, N, _ = _chain_bodies(n, m, l, absolute=absolute)
    kdes = [qi.diff() - ui for qi, ui in zip(q, u, strict=True)]
    km = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=kdes)
    km.kanes_equations(bodies, loads)
    return km, q, u, T, g


def kane(n: int, m: float = 0.3, l: float = 0.3, g0: float = 9.81, absolute: bool = False) -> dict:
    """KanesMethod derive + linearize at hanging-down (sympy 1.14: new_method is a deprecated no-op)."""
    import sympy as sp

    t0 = time.perf_counter()
    km, q, u, T, g = _kane_derive(n, m, l, absolute)
    t1 = time.perf_counter()
    op = {**{qi: 0 for qi in q}, **{ui: 0 for ui in u}, **{ui.diff(): 0 for ui in u}, **{Ti: 0 for Ti in T}}
    A, B = km.linearize(A_and_B=True, op_point=op, simplify=False)[:2]
    vals = {g: g0}
    A = np.array(sp.Matrix(A).xreplace(vals).evalf(), dtype=float)
    B = np.array(sp.Matrix(B).xreplace(vals).evalf(), dtype=float)
    if absolute:
        A, B = to_relative(A, B)
    t2 = time.perf_counter()
    return {"A": A, "B": B, "derive_s": t1 - t0, "linearize_s": t2 - t1, "total_s": t2 - t0}


def kane_jacobian(n: int, m: float = 0.3, l: float = 0.3, g0: float = 9.81, absolute: bool = False) -> dict:
    """KanesMethod derive, then the linearization a practitioner writes by hand: the Jacobians of
    ``forcing_full`` in the state and the torques and ``mass_matrix_full``, all at the point, solved in numpy.
    Faster than ``km.linearize`` (13 s against 18-21 s whole process at n = 6 in relative angles, 2.8 s against
    4.0 s in absolute ones, on the bench machine)."""
    import sympy as sp

    t0 = time.perf_counter()
    km, q, u, T, g = _kane_derive(n, m, l, absolute)
    t1 = time.perf_counter()
    op = {**{qi: 0 for qi in q}, **{ui: 0 for ui in u}, **{Ti: 0 for Ti in T}, g: g0}
    x = sp.Matrix([*q, *u])
    forcing = km.forcing_full

    def at_point(X):
        return np.array(X.xreplace(op).evalf(), dtype=float)

    M = at_point(km.mass_matrix_full)
    A = np.linalg.solve(M, at_point(forcing.jacobian(x)))
    B = np.linalg.solve(M, at_point(forcing.jacobian(sp.Matrix(T))))
    if absolute:
        A, B = to_relative(A, B)
    t2 = time.perf_counter()
    return {"A": A, "B": B, "derive_s": t1 - t0, "linearize_s": t2 - t1, "total_s": t2 - t0}


def lagrange(n: int, m: float = 0.3, l: float = 0.3, g0: float = 9.81) -> dict:
    """LagrangesMethod derive + linearize at hanging-down."""
    import sympy as sp
    from sympy.physics import mechanics as me

    t0 = time.perf_counter()
    q, u, T, g, bodies, loads, N, O = _chain_bodies(n, m, l, lagrange=True)
    for b in bodies:
        b.potential_energy = b.mass * g * b.masscenter.pos_from(O).dot(N.y)
    L = me.Lagrangian(N, *bodies)
    lm = me.LagrangesMethod(L, q, forcelist=[ld for ld in loads if not isinstance(ld[0], me.Point)], frame=N)
    lm.form_lagranges_equations()
    t1 = time.perf_counter()
    qd = [qi.diff() for qi in q]
    op = {**{qi: 0 for qi in q}, **{v: 0 for v in qd}, **{v.diff(): 0 for v in qd}, **{Ti: 0 for Ti in T}}
    A, B = lm.linearize(q_ind=q, qd_ind=qd, A_and_B=True, op_point=op, simplify=False)[:2]
    vals = {g: g0}
    A = np.array(sp.Matrix(A).xreplace(vals).evalf(), dtype=float)
    B = np.array(sp.Matrix(B).xreplace(vals).evalf(), dtype=float)
    t2 = time.perf_counter()
    return {"A": A, "B": B, "derive_s": t1 - t0, "linearize_s": t2 - t1, "total_s": t2 - t0}


def ctrb_matrix_rank(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> dict:
    """python-control ctrb/obsv + numpy.linalg.matrix_rank with its default tolerance."""
    import control

    t0 = time.perf_counter()
    rc = int(np.linalg.matrix_rank(control.ctrb(A, B)))
    ro = int(np.linalg.matrix_rank(control.obsv(A, C)))
    return {"ctrb_rank": rc, "obsv_rank": ro, "time_s": time.perf_counter() - t0}


def exact_chain_controllable(n: int, joint1_only: bool, m=("3", "10"), l=("3", "10"), g=("981", "100")) -> bool:
    """Exact rational certificate for the hanging chain of identical uniform rods.

    In absolute angles (a change of coordinates that preserves controllability) the
    linearization at hanging-down is ``q'' = K q + M^-1 b u`` with ``M = [alpha_ij]`` and
    ``K = -M^-1 diag(beta)`` of eq. (9) (signs for hanging down), and a torque at joint 1 enters as
    ``b = e1`` in both coordinate sets.  ``(A, B)`` is controllable iff the Krylov matrix
    ``[c, Kc, ..., K^(n-1) c]`` of ``c = M^-1 b`` has rank n, computed over the rationals.
    """
    from sympy import Rational
    from sympy.polys.domains import QQ
    from sympy.polys.matrices import DomainMatrix

    if not joint1_only:
        return True  # B = [0; M^-1] with M invertible: [B AB] already has rank 2n
    mm, ll, gg = Rational(*m), Rational(*l), Rational(*g)
    J = mm * ll**2 / 12
    lc = ll / 2

    def alpha(i, j):
        i, j = min(i, j), max(i, j)
        if i == j:
            return J + mm * lc**2 + ll**2 * mm * (n - 1 - i)
        return mm * ll * lc + ll * ll * mm * (n - 1 - j)

    beta = [(mm * lc + ll * mm * (n - 1 - i)) * gg for i in range(n)]
    from sympy import Matrix, diag, eye

    def dm(X):
        return DomainMatrix.from_Matrix(X).convert_to(QQ)

    M = dm(Matrix(n, n, lambda i, j: alpha(i, j)))
    Minv = M.inv()
    K = -(Minv * dm(diag(*beta)))
    c = Minv * dm(eye(n)[:, 0])
    cols = [c]
    for _ in range(n - 1):
        cols.append(K * cols[-1])
    Kry = cols[0].hstack(*cols[1:])
    return Kry.rank() == n
