"""The paper's printed models, taken verbatim (Rubio et al. 2022) and labelled as such.

Nothing here is corrected: where a printed term looks odd (the factor 2 in the SCARA's V21 of
eq. 35, the missing off-diagonal inertia of eq. 52) it is kept, and the model's ``notes`` say so.
The combined inertias ``J13`` and ``J12`` are not defined in the paper; they are read as the
sums ``J1 + J2 + J3`` and ``J1 + J2``, the only reading under which the printed linearization
gains ``1 / W11(0)`` of eqs. (31) and (42) follow from Tables 2 and 3 (see the audit).
"""

from __future__ import annotations

import sympy as sp

from armrank.core.model.pose import Skeleton
from armrank.core.model.symbolic import ArmModel, joint_symbols

NAN = sp.nan  # a centre of mass the printed model has no mass for: not drawn


def scara() -> ArmModel:
    """SCARA of section III: W, V, X of eq. (35) with Table 2; joints R, R, P."""
    q, dq = joint_symbols(3)
    m1, m2, m3, l1, l2, J1, J2, J3, g = sp.symbols("m1 m2 m3 l1 l2 J1 J2 J3 g", positive=True)
    lc1, lc2 = l1 / 2, l2 / 2  # Table 2: half lengths
    J13 = J1 + J2 + J3
    C2, S2 = sp.cos(q[1]), sp.sin(q[1])
    k = m2 * lc2 + m3 * l2
    W = sp.zeros(3, 3)
    W[0, 0] = J13 + m1 * lc1**2 + m2 * (l1**2 + l2**2) + m3 * (l1**2 + l2**2) + 2 * l1 * C2 * k
    W[0, 1] = W[1, 0] = (m2 * lc2**2 + m3 * l2**2) + l1 * C2 * k
    W[1, 1] = J3 + (m2 * lc2**2 + m3 * l2**2)
    W[2, 2] = m3
    V = sp.zeros(3, 3)
    V[0, 0] = -2 * l1 * S2 * k * dq[1]
    V[0, 1] = -l1 * S2 * k * dq[1]
    V[1, 0] = 2 * l1 * S2 * k * dq[0]
    X = sp.Matrix([0, 0, -m3 * g])
    params = {m1: 0.3, m2: 0.3, m3: 0.3, l1: 0.3, l2: 0.3, J1: 0.0208, J2: 0.0127, J3: 0.0127, g: 9.81}
    return ArmModel(
        skeleton=_scara_skeleton(q, l1, l2, lc1, lc2),
        name="scara",
        kind="verbatim",
        paper_preset="scara",
        source="Rubio et al. 2022, eq. (35), Table 2",
        joint_types=["R", "R", "P"],
        q=q,
        dq=dq,
        W=W,
        V=V,
        X=X,
        params=params,
        param_info=_info(
            m1="mass of link 1 [kg]", m2="mass of link 2 [kg]", m3="mass of link 3 [kg]",
            l1="length of link 1 [m]", l2="length of link 2 [m]",
            J1="moment of inertia of link 1 [kg m^2]", J2="moment of inertia of link 2 [kg m^2]",
            J3="moment of inertia of link 3 [kg m^2]", g="gravity acceleration [m/s^2]",
        ),
        joint_labels=["theta1 [rad]", "theta2 [rad]", "lc3 [m]"],
        notes=[
            "Verbatim model of eq. (35); not derived from geometry and not corrected.",
            "J13 (undefined in the paper) is read as J1 + J2 + J3; lc1 = l1/2, lc2 = l2/2 (Table 2).",
            "Eq. (35) prints V21 = 2 l1 S2 (m2 lc2 + m3 l2) z21; a Lagrange derivation gives l1 S2 (...) z21. Kept as printed.",
            "X3 = -m3 g is constant, so X(0) != 0: the origin is an equilibrium only with u3 = -m3 g.",
        ],
    )


def two_link() -> ArmModel:
    """Two-link arm of section IV: W, V, X of eq. (52) with Table 3; joints R, R."""
    q, dq = joint_symbols(2)
    m2, l2, J1, J2, g = sp.symbols("m2 l2 J1 J2 g", positive=True)
    lc2 = l2 / 2
    J12 = J1 + J2
    C2, S2 = sp.cos(q[1]), sp.sin(q[1])
    a = m2 * lc2**2
    W = sp.Matrix([[J12 + a * C2, 0], [0, J2 + a]])
    V = sp.Matrix([[0, -a * S2 * dq[0]], [a * S2 * C2 * dq[0], 0]])
    X = sp.Matrix([0, m2 * g * lc2 * C2])
    params = {m2: 0.34, l2: 0.293, J1: 0.0208, J2: 0.0127, g: 9.81}
    return ArmModel(
        skeleton=_two_link_skeleton(q, l2, lc2),
        name="two-link",
        kind="verbatim",
        paper_preset="two-link",
        source="Rubio et al. 2022, eq. (52), Table 3",
        joint_types=["R", "R"],
        q=q,
        dq=dq,
        W=W,
        V=V,
        X=X,
        params=params,
        param_info=_info(
            m2="mass of link 2 [kg]", l2="length of link 2 [m]",
            J1="moment of inertia of link 1 [kg m^2]", J2="moment of inertia of link 2 [kg m^2]",
            g="gravity acceleration [m/s^2]",
        ),
        joint_labels=["theta1 [rad]", "theta2 [rad]"],
        notes=[
            "Verbatim model of eq. (52); not derived from geometry and not corrected.",
            "J12 (undefined in the paper) is read as J1 + J2; lc2 = l2/2 (Table 3).",
            "Eq. (52) has no off-diagonal inertia W12 and an inertia W11 that depends on C2 alone; "
            "it is not the Lagrangian model of a two-link arm (eq. 46 with alpha_1..3 is a second, different form).",
            "X2 = m2 g lc2 C2 gives X(0) = [0, m2 g lc2] != 0: the origin is not an equilibrium at u = 0.",
        ],
    )


def hao(n: int = 3) -> ArmModel:
    """The n-link all-rotational model of eq. (9) (Hao et al. [34]), absolute angles from upright.

    ``W = [alpha_ij C_ij]``, ``V = [-alpha_ij S_ij z2j]`` (the reading of ``-alpha_ij z2 S_ij`` that
    matches the Lagrangian of a chain in absolute angles), ``X = [-beta_i S_i]``, with
    ``lc_i = l_i / 2``.  Defaults: identical uniform rods, m = 0.3 kg, l = 0.3 m, J = m l^2 / 12.
    """
    q, dq = joint_symbols(n)
    m = sp.symbols(f"m1:{n + 1}", positive=True)
    l = sp.symbols(f"l1:{n + 1}", positive=True)
    J = sp.symbols(f"J1:{n + 1}", positive=True)
    g = sp.Symbol("g", positive=True)
    lc = [li / 2 for li in l]

    def alpha(i: int, j: int) -> sp.Expr:
        if i == j:
            return J[i] + m[i] * lc[i] ** 2 + l[i] ** 2 * sum(m[i + 1 :], sp.S.Zero)
        i, j = min(i, j), max(i, j)
        return m[j] * l[i] * lc[j] + l[i] * l[j] * sum(m[j + 1 :], sp.S.Zero)

    beta = [(m[i] * lc[i] + l[i] * sum(m[i + 1 :], sp.S.Zero)) * g for i in range(n)]
    W = sp.Matrix(n, n, lambda i, j: alpha(i, j) * sp.cos(q[j] - q[i]))
    V = sp.Matrix(n, n, lambda i, j: -alpha(i, j) * sp.sin(q[j] - q[i]) * dq[j])
    X = sp.Matrix([-beta[i] * sp.sin(q[i]) for i in range(n)])
    # tip of the last link, x horizontal, y up (angles measured from the upright vertical)
    ee = sp.Matrix([sum(l[i] * sp.sin(q[i]) for i in range(n)), sum(l[i] * sp.cos(q[i]) for i in range(n))])
    params: dict[sp.Symbol, float] = {g: 9.81}
    info = {"g": "gravity acceleration [m/s^2]"}
    for i in range(n):
        params[m[i]] = 0.3
        params[l[i]] = 0.3
        params[J[i]] = 0.3 * 0.3**2 / 12
        info[m[i].name] = f"mass of link {i + 1} [kg]"
        info[l[i].name] = f"length of link {i + 1} [m]"
        info[J[i].name] = f"moment of inertia of link {i + 1} about its centre of mass [kg m^2]"
    return ArmModel(
        skeleton=_hao_skeleton(q, l, lc),
        name="hao",
        kind="verbatim",
        paper_preset="hao",
        source="Rubio et al. 2022, eq. (9) (Hao et al. [34])",
        joint_types=["R"] * n,
        q=q,
        dq=dq,
        W=W,
        V=V,
        X=X,
        params=params,
        ee=ee,
        param_info=info,
        joint_labels=[f"theta{i + 1} [rad], absolute, from upright" for i in range(n)],
        notes=[
            "Verbatim model of eq. (9): absolute angles measured from the upright vertical, so X(0) = 0 "
            "and the origin is the (unstable) upright equilibrium.",
            "V(z1, z2) = [-alpha_ij z2 S_ij] is read as V_ij = -alpha_ij S_ij z2j.",
            "Eq. (15) writes A0 = [[0, I], [-W0^-1 V0, 0]] with V0 = diag(beta); with X = [-beta_i S_i] the exact "
            "rewriting X = -diag(beta_i sin z1i / z1i) z1 gives +W0^-1 diag(beta). armrank uses the exact rewriting.",
        ],
    )


def _scara_skeleton(q, l1, l2, lc1, lc2) -> Skeleton:
    """Figure 2's geometry as Table 2 and eq. (35) describe it: a column (height not a parameter: drawn at l1), two
    horizontal links l1, l2 turning about vertical axes by theta1 and the relative theta2 (centres of mass at lc1,
    lc2), and link 3 sliding vertically through the end of link 2, lowered by lc3 = z13 (X3 = -m3 g: the potential
    falls as lc3 grows); its length is not a parameter (drawn at l2) and its mass m3 sits on the sliding axis."""
    h, r = l1, l2
    c1, s1, c12, s12 = sp.cos(q[0]), sp.sin(q[0]), sp.cos(q[0] + q[1]), sp.sin(q[0] + q[1])
    j2 = [l1 * c1, l1 * s1, h]
    e2 = [l1 * c1 + l2 * c12, l1 * s1 + l2 * s12, h]
    top = [e2[0], e2[1], h + r / 2 - q[2]]
    tip = [e2[0], e2[1], h - r / 2 - q[2]]
    return Skeleton(
        joints=sp.Matrix([[0, 0, h], j2, e2]), axes=sp.Matrix([[0, 0, 1], [0, 0, 1], [0, 0, -1]]),
        coms=sp.Matrix([[lc1 * c1, lc1 * s1, h], [j2[0] + lc2 * c12, j2[1] + lc2 * s12, h], [e2[0], e2[1], h - q[2]]]),
        tip=sp.Matrix([tip]), path=sp.Matrix([[0, 0, 0], [0, 0, h], j2, e2, top, tip]), gravity=(0.0, 0.0, -1.0),
        note="Drawn from the geometry Table 2's parameters describe (two horizontal links l1, l2, a vertical prismatic "
             "link 3 lowered by lc3, gravity down), not from the printed equations of eq. (35); the column's height "
             "and link 3's length are not parameters and are drawn at l1 and l2.")


def _two_link_skeleton(q, l2, lc2) -> Skeleton:
    """Figure 3's geometry as eq. (52) describes it: gravity acts on joint 2 only, as ``X2 = m2 g lc2 cos(theta2)``,
    so joint 1 turns a vertical link 1 about the vertical and joint 2 raises link 2 (l2, centre of mass lc2) by
    theta2 from the horizontal; link 1's length and mass are not parameters (drawn at l2, no centre of mass)."""
    h = l2
    c1, s1, c2, s2 = sp.cos(q[0]), sp.sin(q[0]), sp.cos(q[1]), sp.sin(q[1])
    d = [c2 * c1, c2 * s1, s2]
    j2 = [0, 0, h]
    return Skeleton(
        joints=sp.Matrix([[0, 0, 0], j2]), axes=sp.Matrix([[0, 0, 1], [-s1, c1, 0]]),
        coms=sp.Matrix([[NAN, NAN, NAN], [lc2 * d[0], lc2 * d[1], h + lc2 * d[2]]]),
        tip=sp.Matrix([[l2 * d[0], l2 * d[1], h + l2 * d[2]]]),
        path=sp.Matrix([[0, 0, 0], j2, [l2 * d[0], l2 * d[1], h + l2 * d[2]]]), gravity=(0.0, 0.0, -1.0),
        note="Drawn from the geometry eq. (52) and Table 3 describe (joint 1 about the vertical, link 2 raised by theta2 "
             "from the horizontal, since X2 = m2 g lc2 C2 and X1 = 0), not from the printed equations, which are not the "
             "Lagrangian model of this geometry; link 1's length is not a parameter and is drawn at l2.")


def _hao_skeleton(q, l, lc) -> Skeleton:
    """Figure 1's n-link planar chain of eq. (9): absolute angles from the upright vertical, joint i at the end of
    links 1 .. i-1, the centre of mass of link i at lc_i = l_i / 2 along it (x across, z up, as ``ee``)."""
    n = len(q)
    origins, coms, at = [], [], [sp.S.Zero, sp.S.Zero, sp.S.Zero]
    for i in range(n):
        e = [sp.sin(q[i]), sp.S.Zero, sp.cos(q[i])]
        origins.append(list(at))
        coms.append([at[c] + lc[i] * e[c] for c in range(3)])
        at = [at[c] + l[i] * e[c] for c in range(3)]
    return Skeleton(joints=sp.Matrix(origins), axes=sp.Matrix([[0, 1, 0]] * n), coms=sp.Matrix(coms), tip=sp.Matrix([at]),
                    path=sp.Matrix([*origins, at]), gravity=(0.0, 0.0, -1.0),
                    note="Drawn from the geometry eq. (9)'s parameters describe (links l_i, centres of mass l_i / 2, absolute "
                         "angles from the upright), not from the printed equations.")


def _info(**kw: str) -> dict[str, str]:
    return dict(kw)
