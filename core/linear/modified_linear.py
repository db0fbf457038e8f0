"""The modified linear technique (eqs. 18-28): the transformation ``H(z1) = (z1^T z1)^-1 z1^T``.

Eq. (24) writes ``-W^-1 X = -W^-1 X H(z1) z1``, giving the quasi-linear model (25)
``A = [[0, I], [-W^-1 X H, -W^-1 V]]``, ``B = [0; W^-1]``.  At a point ``q0 != 0`` armrank
evaluates (25) there, ``-W0^-1 X(q0) q0^T / (q0^T q0)``.  At ``z1 = 0``, where ``H`` is undefined,
eq. (26) sets the block to ``0``; armrank does the same, says so, and measures whether the
block is bounded near 0: if ``X(0) != 0`` its norm grows like ``|W0^-1 X(0)| / |z1|`` (unbounded);
if ``X(0) = 0`` it stays bounded but its limit depends on the direction of approach unless
``dX/dz1(0) = 0``.
"""

from __future__ import annotations

import numpy as np

from armrank.core.linear.common import assemble, check_inertia, output_matrix
from armrank.core.linear.details import OriginProbe, TechniqueExtras
from armrank.core.linear.info import MODIFIED_LINEAR
from armrank.core.linear.options import DEFAULT, RankOptions
from armrank.core.linear.result import Step, TechniqueResult, rank_step
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics
from armrank.core.model.stacked import StackedDynamics
from armrank.core.operating.point import OperatingPoint
from armrank.core.text import vector

PROBE_RADII = (1e-1, 1e-2, 1e-3, 1e-4)
# the two treatments of H(z1) in eq. (26), as the JSON says them and typeset
H_TREATMENT_LATEX = {"set to 0 at z1 = 0 as eq. (26) does": "set to 0 at $z_1 = 0$ as eq. (26) does",
                     "evaluated at q0 != 0, where H is defined": r"evaluated at $q_0 \neq 0$, where $H$ is defined"}


def xh_block(model: ArmDynamics, q: np.ndarray) -> np.ndarray:
    """``-W^-1(q) X(q) H(q)`` at ``q != 0``."""
    ev = model.eval(q)
    return -np.linalg.solve(ev.W, ev.X)[:, None] @ h_row(q)


def h_row(q: np.ndarray) -> np.ndarray:
    """``H(q) = (q^T q)^-1 q^T`` as a 1 x n row, computed as ``(q / |q|)^T / |q|`` so that a tiny
    ``q`` does not underflow ``q^T q`` to zero."""
    s = float(np.abs(q).max())
    r = s * float(np.linalg.norm(q / s))  # scaled: |q| itself must not underflow
    return (q / r)[None, :] / r


def probe_origin(model: ArmDynamics, seed: int = 0) -> OriginProbe:
    """Norms of ``-W^-1 X H`` at ``|z1| = r`` along fixed directions: is the term bounded at 0?  (A numeric chain is
    evaluated at all the probed points at once, :meth:`~armrank.core.model.protocol.ArmDynamics.eval_batch`.)"""
    n = model.n
    rng = np.random.default_rng(seed)
    dirs = np.vstack([np.eye(n), [v / np.linalg.norm(v) for v in rng.standard_normal((2, n))]])
    radii = (*PROBE_RADII, 1e-6)
    Q = np.vstack([r * dirs for r in radii])
    if model.symbolic:  # its point kernels are compiled already; eval_batch would compile stacked ones for this alone
        evs = [model.eval(q) for q in Q]
        W, X = np.stack([e.W for e in evs]), np.stack([e.X for e in evs])
    else:  # a numeric chain: one pass over all the points instead of one each
        st = model.eval_batch(Q)
        W, X = st.W, st.X
    blocks = -np.linalg.solve(W, X[:, :, None]) @ np.stack([h_row(q) for q in Q])
    norms = np.linalg.norm(blocks, 2, axis=(1, 2)).reshape(len(radii), len(dirs))
    X0 = model.eval(np.zeros(n)).X
    bounded = bool(np.abs(X0).max() <= 1e-12)
    spread = float(norms[-1].max() - norms[-1].min()) if bounded else None
    return OriginProbe(list(PROBE_RADII), [float(r.max()) for r in norms[:-1]], X0, bounded, spread)


def modified_linear_blocks(st: StackedDynamics, U: np.ndarray, S: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``A21, A22, Bq`` of :func:`modified_linear` (eq. 25) at a stack of points: ``A21 = -W0^-1 X(q0) H(q0)``
    where ``q0 != 0`` and 0 at the origin (eq. 26), ``A22 = -W0^-1 (Vlin + F)``, ``Bq = W0^-1 S``."""
    del U  # eq. (25) has no holding input
    Winv = np.linalg.inv(st.W)
    A21 = np.zeros(st.W.shape)
    away = np.flatnonzero(np.any(st.Q != 0, axis=1))
    if away.size:
        q = st.Q[away]
        s = np.abs(q).max(axis=1, keepdims=True)
        r = s * np.linalg.norm(q / s, axis=1, keepdims=True)  # h_row's scaled |q|
        h = (q / r) / r
        A21[away] = -(Winv[away] @ st.X[away][:, :, None]) @ h[:, None, :]
    return A21, -Winv @ (st.Vlin + st.F), Winv @ S


def modified_linear(model: ArmDynamics, point: OperatingPoint, io: IO, *, options: RankOptions = DEFAULT) -> TechniqueResult:
    """The quasi-linear model (25) at the point, ``H(z1)`` treated as eq. (26) says, its rank tests (27)-(28) under ``options``."""
    ev = model.eval(point.q)
    warn = check_inertia(ev, point.label)
    Winv = np.linalg.inv(ev.W)
    at_origin = not np.any(point.q)
    if at_origin:
        A21 = np.zeros((model.n, model.n))
    else:
        with np.errstate(over="ignore", invalid="ignore"):
            A21 = -(Winv @ ev.X)[:, None] @ h_row(point.q)
    A22 = -Winv @ (ev.Vlin + ev.F)
    Bq = Winv @ io.input_map(model)
    res = assemble(MODIFIED_LINEAR, A21, A22, Bq,
                   output_matrix(model, point, io), io, model, point, options=options)
    res.warnings += warn
    if at_origin and not options.rank_tests:  # the input-precision probe reads A0, B0, D0 only: no probe of H here
        treatment = "set to 0 at z1 = 0 as eq. (26) does"
        res.extras = TechniqueExtras(h_treatment=treatment)
    elif at_origin:
        p = probe_origin(model)
        spread = p.direction_spread or 0.0
        if p.bounded:
            how = ("bounded near 0 (X(0) = 0); its value depends on the direction of approach "
                   f"(spread {spread:.3g} at |z1| = 1e-6)" if spread > 1e-9
                   else "bounded near 0 and tends to 0")
        else:
            how = ("unbounded near 0 because X(0) = " + vector(p.X0, 6) + " != 0: "
                   + ", ".join(f"|z1| = {r:g}: {v:.4g}" for r, v in zip(p.radii, p.max_norm_per_radius, strict=True)))
        treatment = "set to 0 at z1 = 0 as eq. (26) does"
        res.extras = TechniqueExtras(h_treatment=treatment, h_at_origin=p)
        res.warnings.append(f"H(z1) = (z1^T z1)^-1 z1^T is undefined at z1 = 0; -W^-1 X H is set to 0 there as in eq. (26); the term is {how}")
        if not p.bounded or spread > 1e-9:
            res.warnings.append("the gravity term -W^-1 X of eq. (21) is discarded at the origin, so A0 ignores gravity there")
    else:
        treatment = "evaluated at q0 != 0, where H is defined"
        res.extras = TechniqueExtras(h_treatment=treatment)
    res.steps = [
        Step("(19)-(21)", "z2' = -W^-1 V z2 - W^-1 X + W^-1 u", r"$\dot{z}_2 = {-W^{-1}} V z_2 - W^{-1} X + W^{-1} u$"),
        Step("(22)-(24)", "H(z1) = (z1^T z1)^-1 z1^T, so -W^-1 X = -W^-1 X H z1",
             r"$H(z_1) = (z_1^T z_1)^{-1} z_1^T$, so $-W^{-1} X = {-W^{-1}} X H z_1$"),
        Step("(25)", "A = [[0, I], [-W^-1 X H, -W^-1 V]], B = [0; W^-1]",
             r"$A = \begin{bmatrix} 0 & I \\ -W^{-1} X H & -W^{-1} V \end{bmatrix}$, $B = \begin{bmatrix} 0 \\ W^{-1} \end{bmatrix}$"),
        Step("(26)", "evaluated at the point: " + treatment, "evaluated at the point: " + H_TREATMENT_LATEX[treatment]),
        rank_step("(27)-(28)"),
    ]
    return res
