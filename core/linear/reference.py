"""The reference: exact Jacobian linearization of ``z' = f(z, u)`` about ``(q0, 0, u0)``.

``f = [z2; W^-1 (u - V z2 - F z2 - X)]`` (eq. 19).  Differentiating ``W a = r`` gives
``da/dq_k = W0^-1 (dr/dq_k - dW/dq_k a0)`` with ``a0 = W0^-1 r0``; at ``z2 = 0`` the Coriolis
terms are quadratic in ``z2`` and drop out of ``dr/dq``.  This is the ground truth every
technique is compared against.
"""

from __future__ import annotations

import numpy as np

from armrank.core.linear.common import assemble, check_inertia, output_matrix
from armrank.core.linear.details import TechniqueExtras
from armrank.core.linear.info import REFERENCE
from armrank.core.linear.options import DEFAULT, RankOptions
from armrank.core.linear.result import Step, TechniqueResult
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics
from armrank.core.model.stacked import StackedDynamics
from armrank.core.operating.point import OperatingPoint
from armrank.core.text import vector


def reference(model: ArmDynamics, point: OperatingPoint, io: IO, *, options: RankOptions = DEFAULT) -> TechniqueResult:
    """The exact Jacobian of eq. (19) at ``(q0, 0, u0)``, its rank tests (6)-(7) under ``options``."""
    ev = model.eval(point.q)
    warn = check_inertia(ev, point.label)
    Winv = np.linalg.inv(ev.W)
    a0 = Winv @ (point.u - ev.X)
    dr_dq = -ev.dX
    # the dW term is multiplied by a0: exactly zero at an equilibrium, where dW is not evaluated
    A21 = Winv @ (dr_dq - np.einsum("ijk,j->ik", ev.dW, a0)) if np.any(a0) else Winv @ dr_dq
    A22 = -Winv @ (ev.Vlin + ev.F)
    Bq = Winv @ io.input_map(model)
    res = assemble(REFERENCE, A21, A22, Bq, output_matrix(model, point, io), io, model, point, options=options)
    res.warnings += warn
    res.extras = TechniqueExtras(acceleration_at_point=a0)
    res.steps = [
        Step("(19)", "explicit model z2' = W^-1(z1)(u - V(z1,z2) z2 - F z2 - X(z1))",
             r"explicit model $\dot{z}_2 = W^{-1}(z_1) \left(u - V(z_1, z_2) z_2 - F z_2 - X(z_1)\right)$"),
        Step("", "A0 = df/dz and B0 = df/du at (q0, 0, u0), exact derivatives",
             r"$A_0 = \partial f / \partial z$ and $B_0 = \partial f / \partial u$ at $(q_0, 0, u_0)$, exact derivatives"),
    ]
    if np.abs(a0).max() > 1e-9:
        res.warnings.append(
            f"the arm accelerates at the point (z2' = {vector(a0, 4)}): "
            "the linearization describes a trajectory, not an equilibrium"
        )
    return res


def reference_blocks(st: StackedDynamics, U: np.ndarray, S: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``A21, A22, Bq`` of :func:`reference` at a stack of points (shapes ``(N, n, n)``, ``(N, n, m)``), the same
    formulas on stacked arrays: ``A21 = W0^-1 (-dX/dq - dW/dq a0)``, ``A22 = -W0^-1 (Vlin + F)``, ``Bq = W0^-1 S``."""
    Winv = np.linalg.inv(st.W)
    a0 = np.einsum("pij,pj->pi", Winv, U - st.X)
    dr_dq = -st.dX
    A21 = Winv @ (dr_dq - np.einsum("pijk,pj->pik", st.dW, a0)) if np.any(a0) else Winv @ dr_dq
    return A21, -Winv @ (st.Vlin + st.F), Winv @ S
