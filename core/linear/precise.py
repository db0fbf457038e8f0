"""``A0, B0, D0`` of each technique evaluated in mpmath at a chosen precision.

The symbolic model's expressions (``W, X, dX/dq, V(q, 0), F``, and ``dW/dq`` when the point
accelerates) are compiled once per model with ``sympy.lambdify(modules="mpmath")``; the parameters
enter as the decimals they were typed as (``mpf(repr(value))``), the operating point exactly when it
was typed exactly (``OperatingPoint.exact``) and as its float64 value otherwise.  The formulas are
the techniques' own: the reference (eq. 19, exact Jacobian), the linear technique (eq. 14-15), the
linearization (row-wise, eqs. 29-30) and the modified linear technique (eq. 25).  Numeric chains
(CRBA/RNEA on floats) have no extended-precision evaluation: :func:`supports` is false for them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mpmath
import numpy as np
import sympy as sp

from armrank.core.cache import attached
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics
from armrank.core.operating.point import OperatingPoint

__all__ = ["MpEval", "evaluate", "pair", "point_kind", "supports"]

_CACHE_KEY = "_mpmath_kernels"  # kept on model.kernels (armrank.core.cache.attached): shared by with_params copies


@dataclass(frozen=True)
class MpEval:
    """The model at one point in mpmath: ``W, X, dX, Vlin, F`` and a thunk for ``dW`` (a list of
    ``n`` matrices ``dW/dq_k``), with the point ``q`` and the input ``u`` that holds it."""

    W: mpmath.matrix
    X: mpmath.matrix
    dX: mpmath.matrix
    Vlin: mpmath.matrix
    F: mpmath.matrix
    dW: Callable[[], list]
    q: list
    u: mpmath.matrix


def supports(model: ArmDynamics) -> bool:
    """Whether the model has symbolic expressions to evaluate in extended precision (whether it is wanted is the
    caller's :class:`~armrank.core.linear.options.RankOptions`)."""
    return model.symbolic


def point_kind(point: OperatingPoint) -> str:
    """``exact as typed`` (integers and pi), ``decimals as typed`` (some coordinate a decimal, evaluated as that
    decimal) or ``float64 value of q`` (a point found numerically)."""
    if point.exact is None:
        return "float64 value of q"
    return "exact as typed" if all(x.exact for x in point.exact) else "decimals as typed"


def pair(tid: str, model, point: OperatingPoint, io: IO, digits: int) -> tuple[mpmath.matrix, mpmath.matrix, mpmath.matrix]:
    """``(A0, B0, D0)`` of technique ``tid`` at the current mpmath precision."""
    ev = evaluate(model, point, io, digits)
    n = model.n
    S = _mp(io.input_map(model))
    blocks = {"reference": _reference, "linear": _linear, "linearization": _rowwise, "modified_linear": _modified}[tid]
    A21, A22, Bq = blocks(ev, S)
    A0 = mpmath.zeros(2 * n, 2 * n)
    B0 = mpmath.zeros(2 * n, S.cols)
    for i in range(n):
        A0[i, n + i] = 1
        for j in range(n):
            A0[n + i, j] = A21[i, j]
            A0[n + i, n + j] = A22[i, j]
        for c in range(S.cols):
            B0[n + i, c] = Bq[i, c]
    return A0, B0, output_matrix(model, ev, io)


def evaluate(model, point: OperatingPoint, io: IO, digits: int) -> MpEval:
    """The model's quantities at the point, at the current mpmath precision."""
    k = _kernels(model)
    q = _point(point, digits)
    p = [mpmath.mpf(repr(float(model.params[s]))) for s in model.param_symbols] or [mpmath.mpf(0)]
    X = k["X"](q, p)
    u = _held_input(model, X, io)
    return MpEval(k["W"](q, p), X, k["dX"](q, p), k["Vlin"](q, p), k["F"](q, p),
                  lambda: [k["dW"][i](q, p) for i in range(model.n)], q, u)


def output_matrix(model, ev: MpEval, io: IO) -> mpmath.matrix:
    """``D0`` (rows ``e_i`` for ``qi``, ``e_(n+i)`` for ``dqi``, ``[J(q0) 0]`` for ``ee``)."""
    n = model.n
    rows = []
    for s in io.sensed:
        if s == "ee":
            J = _kernels(model)["J"](ev.q, [mpmath.mpf(repr(float(model.params[x]))) for x in model.param_symbols] or [mpmath.mpf(0)])
            rows += [[J[r, c] for c in range(n)] + [0] * n for r in range(J.rows)]
        else:
            e = [0] * (2 * n)
            e[(n if s.startswith("dq") else 0) + int(s.lstrip("dq")) - 1] = 1
            rows.append(e)
    D = mpmath.zeros(len(rows), 2 * n)
    for i, r in enumerate(rows):
        for j, v in enumerate(r):
            D[i, j] = v
    return D


# -- the techniques' blocks (A21, A22, Bq) ---------------------------------------------------

def _accel(ev: MpEval) -> mpmath.matrix:
    return mpmath.lu_solve(ev.W, ev.u - ev.X)


def _negligible(v: mpmath.matrix, X: mpmath.matrix) -> bool:
    """An acceleration or residual at the round-off of the working precision (an equilibrium held
    exactly, evaluated at ``cos(pi/2) ~ 10^-digits``): its ``dW`` term is below what any rank split
    resolves, and ``dW`` (``n^3`` entries) is not compiled for it."""
    scale = max([mpmath.mpf(1)] + [abs(X[i]) for i in range(X.rows)])
    return all(abs(v[i]) <= scale * mpmath.mpf(10) ** (10 - mpmath.mp.dps) for i in range(v.rows))


def _reference(ev: MpEval, S):
    """eq. (19): ``A21 = W^-1 (-dX - dW a0)``, ``A22 = -W^-1 (V + F)``, ``Bq = W^-1 S``."""
    Winv = mpmath.inverse(ev.W)
    a0 = _accel(ev)
    r = -ev.dX
    if not _negligible(a0, ev.X):
        dW = ev.dW()
        for k in range(len(dW)):
            col = dW[k] * a0
            for i in range(r.rows):
                r[i, k] -= col[i]
    return Winv * r, -Winv * (ev.Vlin + ev.F), Winv * S


def _linear(ev: MpEval, S):
    """eqs. (14)-(15): ``A21 = -W^-1 dX/dq(q0)``."""
    Winv = mpmath.inverse(ev.W)
    return -Winv * ev.dX, -Winv * (ev.Vlin + ev.F), Winv * S


def _rowwise(ev: MpEval, S):
    """eqs. (29)-(30): row ``i`` divided by ``W_ii``, other accelerations held at zero."""
    n = ev.W.rows
    d = [ev.W[i, i] for i in range(n)]
    r = ev.u - ev.X
    A21, A22, Bq = mpmath.zeros(n, n), mpmath.zeros(n, n), mpmath.zeros(n, S.cols)
    dW = None if _negligible(r, ev.X) else ev.dW()
    for i in range(n):
        for k in range(n):
            A21[i, k] = -ev.dX[i, k] / d[i] - (r[i] / d[i] ** 2 * dW[k][i, i] if dW else 0)
            A22[i, k] = -(ev.Vlin[i, k] + ev.F[i, k]) / d[i]
        for c in range(S.cols):
            Bq[i, c] = S[i, c] / d[i]
    return A21, A22, Bq


def _modified(ev: MpEval, S):
    """eq. (25): ``A21 = -W^-1 X(q0) q0^T / (q0^T q0)``, zero at the origin (eq. 26)."""
    n = ev.W.rows
    Winv = mpmath.inverse(ev.W)
    qq = sum(x * x for x in ev.q)
    A21 = mpmath.zeros(n, n)
    if qq != 0:
        w = Winv * ev.X
        for i in range(n):
            for k in range(n):
                A21[i, k] = -w[i] * ev.q[k] / qq
    return A21, -Winv * (ev.Vlin + ev.F), Winv * S


# -- compilation and inputs -------------------------------------------------------------------

def _kernels(model) -> dict:
    """mpmath kernels of the model's expressions, compiled once and shared by its parameter copies."""
    def compile_all() -> dict:
        ps = model.param_symbols
        args = [list(model.q), list(ps) if ps else [sp.Symbol("_unused")]]

        def lam(expr):
            f = sp.lambdify(args, sp.Matrix(expr), modules="mpmath")
            return lambda q, p: mpmath.matrix(f(list(q), list(p)))

        cache = {
            "W": lam(model.W), "X": lam(model.X), "dX": lam(model.X.jacobian(model.q)),
            "Vlin": lam(model.V.xreplace({s: 0 for s in model.dq})), "F": lam(model.friction_matrix),
        }
        cache["dW"] = _LazyList(lambda k: lam(model.W.diff(model.q[k])), model.n)
        if model.ee is not None:
            cache["J"] = lam(model.ee.jacobian(model.q))
        return cache

    return attached(model.kernels, _CACHE_KEY, compile_all)


class _LazyList:
    """``dW/dq_k`` kernels compiled on first use (an equilibrium never needs them)."""

    def __init__(self, make: Callable[[int], Callable], n: int) -> None:
        self._make = make
        self._items: list[Callable | None] = [None] * n

    def __getitem__(self, k: int) -> Callable:
        item = self._items[k]
        if item is None:
            item = self._items[k] = self._make(k)
        return item


def _held_input(model, X: mpmath.matrix, io: IO) -> mpmath.matrix:
    """``u0 = S tau`` with the motor torques ``tau = S^-1 X`` kept on the actuated motors only."""
    from armrank.core.model.io import actuation_matrix

    S = _mp(actuation_matrix(model))
    tau = mpmath.lu_solve(S, X)
    for j in range(model.n):
        if j not in io.actuated:
            tau[j] = 0
    return S * tau


def _point(point: OperatingPoint, digits: int) -> list:
    exact = point.exact
    if exact is not None:
        return [x.mp(digits) for x in exact]
    return [mpmath.mpf(float(x)) for x in np.asarray(point.q, dtype=float)]


def _mp(M: np.ndarray) -> mpmath.matrix:
    out = mpmath.zeros(*M.shape)
    for i in range(M.shape[0]):
        for j in range(M.shape[1]):
            out[i, j] = mpmath.mpf(repr(float(M[i, j])))
    return out
