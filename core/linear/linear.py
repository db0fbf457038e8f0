"""The linear technique (eqs. 8-17): an exact quasi-linear rewriting, all-rotational arms only.

The gravity vector is rewritten exactly as ``X(z1) - X(q0) = G(z1) (z1 - q0)`` with
``G(z1) = int_0^1 dX/dz1 (q0 + s (z1 - q0)) ds`` (for eq. 9 this is the familiar
``-beta_i sin z1i = -beta_i (sin z1i / z1i) z1i``), the Coriolis term ``V(z1, z2) z2`` is kept as
``V(z1, z2)`` times ``z2`` and the friction as ``F z2``.  The quasi-linear model (14),
``A = [[0, I], [-W^-1 G, -W^-1 (V + F)]]``, ``B = [0; W^-1]``, is evaluated at the point (15):
``G(q0) = dX/dz1(q0)`` and ``V(q0, 0) = 0``.  A constant ``X(q0) != 0`` cannot be written as a
matrix times ``z1 - q0``; it is carried by the holding input ``u0`` (reported as a warning).

Paper discrepancies armrank does not copy: eq. (13) identifies ``V`` with the gravity matrix
``M_a`` while eq. (47) uses the Coriolis ``V`` of eq. (46), and eq. (15)'s ``-W0^-1 V0`` with
``V0 = diag(beta)`` has the opposite sign of the exact rewriting of ``X = [-beta_i S_i]``.
"""

from __future__ import annotations

import numpy as np

from armrank.core.linear.common import assemble, check_inertia, output_matrix
from armrank.core.linear.details import TechniqueExtras
from armrank.core.linear.info import LINEAR
from armrank.core.linear.options import DEFAULT, RankOptions
from armrank.core.linear.result import Step, TechniqueResult, rank_step
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics
from armrank.core.model.stacked import StackedDynamics
from armrank.core.operating.point import OperatingPoint
from armrank.core.text import vector


def linear(model: ArmDynamics, point: OperatingPoint, io: IO, *, options: RankOptions = DEFAULT) -> TechniqueResult:
    """The quasi-linear model (14) evaluated at the point (15), its rank tests (16)-(17) under ``options``."""
    if not model.all_rotational:
        prism = [str(i + 1) for i, t in enumerate(model.joint_types) if t == "P"]
        return TechniqueResult(
            LINEAR.id, LINEAR.title, LINEAR.equations, False,
            f"the linear technique applies only to arms whose joints are all rotational (Remark 2); "
            f"joint {', '.join(prism)} is prismatic",
        )
    ev = model.eval(point.q)
    warn = check_inertia(ev, point.label)
    Winv = np.linalg.inv(ev.W)
    G0 = ev.dX  # G(q0) of the exact rewriting
    A21 = -Winv @ G0
    A22 = -Winv @ (ev.Vlin + ev.F)
    Bq = Winv @ io.input_map(model)
    res = assemble(LINEAR, A21, A22, Bq, output_matrix(model, point, io), io, model, point, options=options)
    res.warnings += warn
    if np.abs(ev.X).max() > 1e-12:
        res.warnings.append(
            f"X(q0) = {vector(ev.X, 6)} != 0 cannot be written as G(z1)(z1 - q0); "
            "it is moved into the input (u - X(q0)) before the rewriting"
        )
    a0 = Winv @ (point.u - ev.X)
    if np.abs(a0).max() > 1e-9:
        res.warnings.append("the point is not an equilibrium: the quasi-linear model (14) drops the dW/dz1 * z2' terms")
    res.extras = TechniqueExtras(G0=G0)
    res.steps = [
        Step("(8)-(9)", "W(z1) z2' + V(z1, z2) z2 + X(z1) = u with all joints rotational",
             r"$W(z_1) \dot{z}_2 + V(z_1, z_2) z_2 + X(z_1) = u$ with all joints rotational"),
        Step("(13)-(14)", "exact rewriting X(z1) - X(q0) = G(z1)(z1 - q0): A = [[0, I], [-W^-1 G, -W^-1 (V + F)]], B = [0; W^-1]",
             r"exact rewriting $X(z_1) - X(q_0) = G(z_1)(z_1 - q_0)$: "
             r"$A = \begin{bmatrix} 0 & I \\ -W^{-1} G & -W^{-1} (V + F) \end{bmatrix}$, $B = \begin{bmatrix} 0 \\ W^{-1} \end{bmatrix}$"),
        Step("(15)", "evaluated at the point: G(q0) = dX/dz1(q0), V(q0, 0) = 0",
             r"evaluated at the point: $G(q_0) = \partial X / \partial z_1 \, (q_0)$, $V(q_0, 0) = 0$"),
        rank_step("(16)-(17)"),
    ]
    return res


def linear_blocks(st: StackedDynamics, U: np.ndarray, S: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``A21, A22, Bq`` of :func:`linear` (eq. 15) at a stack of points of an all-rotational arm."""
    del U  # X(q0) is carried by the holding input: it does not enter A0
    Winv = np.linalg.inv(st.W)
    return -Winv @ st.dX, -Winv @ (st.Vlin + st.F), Winv @ S
