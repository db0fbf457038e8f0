"""The linearization technique (eqs. 4-7), in the row-wise form of eqs. (29)-(30) and (40)-(41).

The paper solves row ``i`` of ``W z2' + V z2 + X = u`` for ``z2i'`` alone,
``F_(n+i) = (u_i - sum_(j != i) W_ij z2j' - (V z2)_i - X_i) / W_ii``, and takes the Jacobian of
``F`` in ``z`` and ``u`` at the point.  The accelerations of the other joints are not states, so
they contribute nothing to ``A0`` or ``B0``: the inertial coupling ``W_ij`` is lost, and
``B0 = [0; diag(1 / W_ii)]``.  That is the technique as the paper computes it (the gains ``1 / W_ii(0)`` printed in eqs. 31
and 42); the reference shows what the coupling changes.
"""

from __future__ import annotations

import numpy as np

from armrank.core.linear.common import assemble, check_inertia, output_matrix
from armrank.core.linear.details import TechniqueExtras
from armrank.core.linear.info import LINEARIZATION
from armrank.core.linear.options import DEFAULT, RankOptions
from armrank.core.linear.result import Step, TechniqueResult, rank_step
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics, EvaluatedDynamics
from armrank.core.model.stacked import StackedDynamics
from armrank.core.operating.point import OperatingPoint


def _rowwise(ev: EvaluatedDynamics, u: np.ndarray, S: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    d = np.diag(ev.W).copy()
    r = u - ev.X  # residual at z2 = 0, other accelerations held at zero
    A21 = (-ev.dX) / d[:, None]
    if np.any(r):  # (r / d^2) dW_ii/dq_k; exactly zero at an equilibrium, where dW is not evaluated
        A21 = A21 - (r / d**2)[:, None] * ev.dW_diag  # (n, n): d W_ii / d q_k
    A22 = -(ev.Vlin + ev.F) / d[:, None]
    Bq = S / d[:, None]
    return A21, A22, Bq


def linearization(model: ArmDynamics, point: OperatingPoint, io: IO, *, options: RankOptions = DEFAULT) -> TechniqueResult:
    """The row-wise Jacobian (5), (29)-(30) at the point, its rank tests (6)-(7) under ``options``."""
    ev = model.eval(point.q)
    warn = check_inertia(ev, point.label)
    if np.any(np.diag(ev.W) == 0):
        return TechniqueResult(LINEARIZATION.id, LINEARIZATION.title, LINEARIZATION.equations, False,
                               "a diagonal inertia term W_ii(q0) is zero: row i cannot be solved for z2i'")
    S = io.input_map(model)
    A21, A22, Bq = _rowwise(ev, point.u, S)
    res = assemble(LINEARIZATION, A21, A22, Bq, output_matrix(model, point, io), io, model, point, options=options)
    res.warnings += warn
    # the paper evaluates at u = 0 (eq. 5); say whether that would change A0
    A21_u0, _, _ = _rowwise(ev, np.zeros(model.n), S)
    diff = float(np.abs(A21_u0 - A21).max())
    res.extras = TechniqueExtras(max_abs_diff_A0_at_u_zero=diff)
    if diff > 1e-12 * max(1.0, float(np.abs(A21).max())):
        res.warnings.append(
            f"evaluated at u = 0 as eq. (5) prints, A0 would differ from A0 at u0 by up to {diff:.4g}"
        )
    off = ev.W - np.diag(np.diag(ev.W))
    if np.abs(off).max() > 0:
        res.warnings.append(
            "the row-wise Jacobian drops the inertial coupling W_ij (i != j) of W(q0) "
            f"(largest |W_ij| = {np.abs(off).max():.4g}): B0 = [0; diag(1/W_ii)] instead of [0; W^-1]"
        )
    res.steps = [
        Step("(3)-(4)", "F(z1, z2) = [z1' - z2; W z2' + V z2 + X] = tau, solved row by row for z2i' as in (29)-(30)",
             r"$F(z_1, z_2) = \begin{bmatrix} \dot{z}_1 - z_2 \\ W \dot{z}_2 + V z_2 + X \end{bmatrix} = \tau$, "
             r"solved row by row for $\dot{z}_{2i}$ as in (29)-(30)"),
        Step("(5)", "A0 = dF/dz, B0 = dF/du at the operating point; the other rows' accelerations are not states",
             r"$A_0 = \partial F / \partial z$, $B_0 = \partial F / \partial u$ at the operating point; "
             "the other rows' accelerations are not states"),
        rank_step("(6)-(7)"),
    ]
    return res


def linearization_blocks(st: StackedDynamics, U: np.ndarray, S: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``A21, A22, Bq`` of :func:`linearization` (the row-wise eqs. 29-30) at a stack of points; every
    ``W_ii`` must be nonzero (the caller leaves other points to the pointwise technique)."""
    d = np.einsum("pii->pi", st.W)[:, :, None]
    r = U - st.X
    A21 = -st.dX / d
    if np.any(r):
        A21 = A21 - (r[:, :, None] / d**2) * np.einsum("piik->pik", st.dW)
    return A21, -(st.Vlin + st.F) / d, S[None] / d
