"""The symbolic arm model ``W(z1) z2' + V(z1, z2) z2 + F z2 + X(z1) = u`` (Rubio et al., eq. 1).

An :class:`ArmModel` holds sympy expressions in the joint coordinates ``z1`` (``q``) and
velocities ``z2`` (``dq``), the parameter symbols with their numeric values, and compiled
numeric kernels for the quantities the techniques evaluate at an operating point.  The
parameter values are arguments of the kernels, so a numeric parameter edit never re-derives
or re-compiles the model.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np
import sympy as sp

from armrank.core.model.derivative import derivative, jacobian
from armrank.core.model.evaluated import Evaluated, JointType
from armrank.core.model.pose import Pose, Skeleton
from armrank.core.model.stacked import StackedDynamics

__all__ = ["ArmModel", "Evaluated", "JointType", "Kernels", "joint_symbols", "lambdify_numpy"]


def lambdify_numpy(args, expr) -> Callable:
    """``sympy.lambdify(args, expr, modules="numpy", cse=True)``: the same printer and code, without the
    ``from numpy import *`` that ``modules="numpy"`` executes (numpy 2 then imports ``numpy.f2py``,
    ``numpy.testing``, ``numpy.ma`` ..., a fifth of a second of every start-up); the printer imports
    each numpy name the code uses."""
    from sympy.printing.numpy import NumPyPrinter

    printer = NumPyPrinter({"fully_qualified_modules": False, "inline": True, "allow_unknown_functions": True, "user_functions": {}})
    return sp.lambdify(args, expr, modules=[{"I": 1j}], printer=printer, cse=True)


def joint_symbols(n: int) -> tuple[list[sp.Symbol], list[sp.Symbol]]:
    """The paper's state symbols: ``z1 = [z11 .. z1n]`` (positions) and ``z2 = [z21 .. z2n]``."""
    q = list(sp.symbols(f"z1_1:{n + 1}", real=True))
    dq = list(sp.symbols(f"z2_1:{n + 1}", real=True))
    return q, dq


@dataclass
class ArmModel:
    """Symbolic dynamics of an n-joint arm.

    ``kind`` is ``"verbatim"`` for a model typed in from the paper exactly as printed (never
    corrected) or ``"derived"`` for one obtained from geometry by Lagrange's equations.
    ``friction`` is the constant viscous friction matrix (zero when absent); it enters the
    equation as ``F z2`` beside ``V(z1, z2) z2``.
    """

    name: str
    kind: Literal["verbatim", "derived"]
    source: str
    joint_types: list[JointType]
    q: list[sp.Symbol]
    dq: list[sp.Symbol]
    W: sp.Matrix
    V: sp.Matrix
    X: sp.Matrix
    params: dict[sp.Symbol, float]
    friction: sp.Matrix | None = None
    ee: sp.Matrix | None = None  # end-effector position h(q), when the model has kinematics
    param_info: dict[str, str] = field(default_factory=dict)  # symbol name -> description/unit
    notes: list[str] = field(default_factory=list)
    joint_labels: list[str] | None = None
    engine_reason: str = ""  # why the symbolic engine built this model (armrank.core.arms.engine)
    actuation: sp.Matrix | None = None  # S: motor torques -> generalized forces (n x n); None: the identity
    paper_preset: str | None = None  # the paper's preset this model is, verbatim (set by paper_models only; the audit's key)
    skeleton: Skeleton | None = None  # the kinematics a drawing is made from (core/model/pose.py)

    engine = "symbolic"  # which engine built the model (recorded in the JSON)
    symbolic = True  # carries sympy expressions (see core/model/protocol.py)

    @property
    def n(self) -> int:
        return len(self.q)

    def param_values(self) -> dict[str, float]:
        """Parameter values by symbol name, sorted by name."""
        return {s.name: v for s, v in sorted(self.params.items(), key=lambda kv: kv[0].name)}

    @property
    def ee_dim(self) -> int:
        """Number of end-effector outputs ``m`` of ``h(q)`` (0 when the model has no kinematics)."""
        return 0 if self.ee is None else int(self.ee.shape[0])

    def ee_outputs(self) -> list[str]:
        """The expressions of ``h(q)``."""
        return [] if self.ee is None else [str(e) for e in self.ee]

    def _require_ee(self) -> sp.Matrix:
        from armrank.core.errors import ComputationError

        if self.ee is None:
            raise ComputationError(f"model {self.name!r} has no end-effector kinematics")
        return self.ee

    def ee_position(self, q) -> np.ndarray:
        """``h(q)`` with the parameter values (kernel compiled once per model, shared by ``with_params`` copies)."""
        self._require_ee()
        return np.asarray(self.kernels.ee(np.asarray(q, float), self._pvec()), dtype=float).reshape(self.ee_dim)

    def ee_jacobian(self, q) -> np.ndarray:
        """``J(q) = dh/dq`` with the parameter values, shape ``(m, n)`` (kernel compiled once per model)."""
        self._require_ee()
        return np.asarray(self.kernels.eeJ(np.asarray(q, float), self._pvec()), dtype=float).reshape(self.ee_dim, self.n)

    def pose(self, q) -> Pose | None:
        """Where the joints, centres of mass and tip are at ``q`` (None without a :class:`Skeleton`)."""
        if self.skeleton is None:
            return None
        q = np.asarray(q, float).reshape(self.n)
        return self.skeleton.pose_from_rows(q, self.kernels.skel(q, self._pvec()), self.joint_types, self.joint_labels)

    @property
    def all_rotational(self) -> bool:
        return all(t == "R" for t in self.joint_types)

    @property
    def param_symbols(self) -> list[sp.Symbol]:
        return sorted(self.params, key=lambda s: s.name)

    def param_vector(self, values: dict[str, float] | None = None) -> np.ndarray:
        """Parameter values in kernel order; ``values`` overrides by symbol name."""
        values = values or {}
        return np.array([float(values.get(s.name, self.params[s])) for s in self.param_symbols])

    def with_params(self, values: dict[str, float]) -> ArmModel:
        """A copy with some parameter values replaced (no re-derivation, kernels shared)."""
        unknown = set(values) - {s.name for s in self.params}
        if unknown:
            raise KeyError(f"unknown parameter(s) {sorted(unknown)}; known: {sorted(s.name for s in self.params)}")
        new_params = {s: float(values.get(s.name, v)) for s, v in self.params.items()}
        clone = dataclasses.replace(self, params=new_params)
        clone.__dict__["kernels"] = self.kernels  # compiled once, parameters are arguments
        return clone

    @property
    def friction_matrix(self) -> sp.Matrix:
        return self.friction if self.friction is not None else sp.zeros(self.n, self.n)

    def numeric(self, expr: sp.Expr | sp.Matrix) -> sp.Expr | sp.Matrix:
        """``expr`` with the parameter values substituted."""
        return expr.xreplace({s: sp.Float(v) for s, v in self.params.items()})

    @cached_property
    def kernels(self) -> Kernels:
        return Kernels.build(self)

    def eval(self, q0, dq0=None, values: dict[str, float] | None = None) -> LazyEval:
        """Evaluate ``W, dW/dq, X, dX/dq, V(q, 0), F`` at a configuration (dq0 ignored: z2 = 0)."""
        k = self.kernels
        p = self.param_vector(values) if values else np.array([self.params[s] for s in self.param_symbols], dtype=float)
        q0 = np.asarray(q0, dtype=float)
        return LazyEval(k, q0, p, self.n)

    def eval_batch(self, Q) -> StackedDynamics:
        """:meth:`eval` at every row of ``Q`` at once: the kernels, compiled once per model as flat lists of
        expressions, are called on arrays of points."""
        k, p = self.kernels, self._pvec()
        Q = np.asarray(Q, dtype=float).reshape(-1, self.n)
        return StackedDynamics(Q, k.stacked("W", Q, p), k.stacked("X", Q, p), lambda: k.stacked("dX", Q, p), k.stacked("Vlin", Q, p),
                               k.stacked("F", Q, p), lambda: k.stacked("dW", Q, p),
                               lambda: None if self.ee is None else k.stacked("eeJ", Q, p))

    def _pvec(self, values: dict[str, float] | None = None) -> np.ndarray:
        return self.param_vector(values) if values else np.array([self.params[s] for s in self.param_symbols], dtype=float)

    def mass_matrix(self, q, values: dict[str, float] | None = None) -> np.ndarray:
        """``W(q)``."""
        return np.asarray(self.kernels.W(np.asarray(q, float), self._pvec(values)), dtype=float)

    def bias(self, q, dq, values: dict[str, float] | None = None) -> np.ndarray:
        """``V(q, dq) dq + F dq + X(q)``."""
        h = self.kernels.h(np.asarray(q, float), np.asarray(dq, float), self._pvec(values))
        return np.asarray(h, dtype=float).reshape(self.n)

    def accel(self, q, dq, u, values: dict[str, float] | None = None) -> np.ndarray:
        """The explicit model ``z2' = W^-1 (u - V z2 - F z2 - X)`` (eq. 19), full input vector u."""
        return np.linalg.solve(self.mass_matrix(q, values), np.asarray(u, float) - self.bias(q, dq, values))


class LazyEval:
    """:class:`Evaluated` of an :class:`ArmModel` with ``dW`` (n^3 entries) evaluated, and its kernel
    compiled, only when a technique reads it; ``dW_diag[i, k] = d W_ii / d q_k`` on its own (n^2).

    At an equilibrium the techniques multiply ``dW`` by a zero acceleration, so a plain analysis
    there never builds it, which saves most of the kernel build of a long chain.
    """

    def __init__(self, k: Kernels, q0: np.ndarray, p: np.ndarray, n: int) -> None:
        self._k, self._q, self._p, self._n = k, q0, p, n
        self.W = np.asarray(k.W(q0, p), dtype=float)
        self.X = np.asarray(k.X(q0, p), dtype=float).reshape(n)
        self.dX = np.asarray(k.dX(q0, p), dtype=float).reshape(n, n)
        self.Vlin = np.asarray(k.Vlin(q0, p), dtype=float).reshape(n, n)
        self.F = np.asarray(k.F(q0, p), dtype=float).reshape(n, n)

    @cached_property
    def dW(self) -> np.ndarray:  # dW[i, j, k] = d W_ij / d q_k
        return np.asarray(self._k.dW(self._q, self._p), dtype=float).reshape(self._n, self._n, self._n)

    @cached_property
    def dW_diag(self) -> np.ndarray:
        if "dW" in self.__dict__:
            return np.stack([self.dW[i, i, :] for i in range(self._n)])
        return np.asarray(self._k.dWdiag(self._q, self._p), dtype=float).reshape(self._n, self._n)


class Kernels:
    """Numeric kernels of an :class:`ArmModel` (parameters are arguments, so ``with_params`` copies share
    them), each lambdified (with common subexpressions) on
    first use, so an analysis compiles only what its techniques evaluate: ``h`` (used by
    simulation and the closed-loop check) is never built by a plain analysis.

    ``Vlin = d(V(q, dq) dq)/d dq at dq = 0`` is ``V(q, 0)`` (the product rule: the other term is
    multiplied by ``dq = 0``), a substitution instead of a Jacobian, which would dominate the
    kernel build.  ``dW`` is built on the
    upper triangle ``i <= j`` only (``W`` is symmetric) and mirrored.
    """

    _NAMES = ("W", "dW", "X", "dX", "Vlin", "F", "dWdiag", "h", "ee", "eeJ", "skel")

    def __init__(self, m: ArmModel) -> None:
        self._m = m
        self._built: dict[str, Callable] = {}

    @classmethod
    def build(cls, m: ArmModel) -> Kernels:
        return cls(m)

    def __getattr__(self, name: str) -> Callable:
        if name.startswith("_") or name not in self._NAMES:
            raise AttributeError(name)
        f = self._built.get(name)
        if f is None:
            f = self._built[name] = getattr(self, "_make_" + name)()
        return f

    def stacked(self, name: str, Q: np.ndarray, p: np.ndarray) -> np.ndarray:
        """Kernel ``name`` (``W X dX Vlin F dW eeJ``) at the ``N`` rows of ``Q``: shape ``(N,) + its shape``.

        Compiled once (on first use) from the flat list of its entries, so constant entries (a zero, a
        friction coefficient) broadcast over the points like the others."""
        key = "stacked:" + name
        f = self._built.get(key)
        if f is None:
            exprs, shape = self._flat(name)
            lam = self._lam(self._args(), exprs)
            f = self._built[key] = _stacked(lam, shape)
        return f(Q, p)

    def _flat(self, name: str) -> tuple[list, tuple[int, ...]]:
        """The entries of kernel ``name`` in C order, and its shape."""
        m, n = self._m, self._m.n
        if name == "W":
            return list(m.W), (n, n)
        if name == "X":
            return list(m.X), (n,)
        if name == "dX":
            return list(jacobian(m.X, m.q)), (n, n)
        if name == "Vlin":
            return list(m.V.xreplace({s: 0 for s in m.dq})), (n, n)
        if name == "F":
            return list(m.friction_matrix), (n, n)
        if name == "dW":  # mirrored from the upper triangle: d W_ji / dq_k is the same expression as d W_ij / dq_k
            return [derivative(m.W[min(i, j), max(i, j)], m.q[k]) for i in range(n) for j in range(n) for k in range(n)], (n, n, n)
        if name == "eeJ":
            J = jacobian(m._require_ee(), m.q)
            return list(J), tuple(J.shape)
        raise AttributeError(name)

    def compile_analysis(self) -> Kernels:
        """Compile what :meth:`ArmModel.eval` always uses (not ``dW``, ``dWdiag``, ``h``: built when read)."""
        for name in ("W", "X", "dX", "Vlin", "F"):
            getattr(self, name)
        return self

    # -- one builder per kernel -------------------------------------------------------------
    def _args(self) -> list:
        ps = self._m.param_symbols
        pv = list(ps) if ps else [sp.Symbol("_unused")]
        return [list(self._m.q), pv]

    @staticmethod
    def _lam(args, expr) -> Callable:
        return lambdify_numpy(args, expr)

    def _make_W(self) -> Callable:
        n = self._m.n
        return _broadcast(self._lam(self._args(), self._m.W), (n, n))

    def _make_dW(self) -> Callable:
        m, n = self._m, self._m.n
        upper = [(i, j) for i in range(n) for j in range(i, n)]
        flat = [derivative(m.W[i, j], m.q[k]) for i, j in upper for k in range(n)]
        f = self._lam(self._args(), flat)
        ii = np.array([i for i, _ in upper])
        jj = np.array([j for _, j in upper])

        def g(q, p):
            vals = np.asarray(f(list(q), list(p)), dtype=float).reshape(len(upper), n)  # scalar q: one float each
            out = np.empty((n, n, n))
            out[ii, jj] = vals
            out[jj, ii] = vals
            return out

        return g

    def _make_dWdiag(self) -> Callable:
        m, n = self._m, self._m.n
        f = self._lam(self._args(), [derivative(m.W[i, i], m.q[k]) for i in range(n) for k in range(n)])
        return lambda q, p: np.asarray(f(list(q), list(p)), dtype=float).reshape(n, n)

    def _make_X(self) -> Callable:
        return _broadcast(self._lam(self._args(), self._m.X), (self._m.n, 1))

    def _make_dX(self) -> Callable:
        m = self._m
        return _broadcast(self._lam(self._args(), jacobian(m.X, m.q)), (m.n, m.n))

    def _make_Vlin(self) -> Callable:
        m = self._m
        return _broadcast(self._lam(self._args(), m.V.xreplace({s: 0 for s in m.dq})), (m.n, m.n))

    def _make_F(self) -> Callable:
        m = self._m
        return _broadcast(self._lam(self._args(), m.friction_matrix), (m.n, m.n))

    def _make_ee(self) -> Callable:
        m = self._m
        return _broadcast(self._lam(self._args(), m._require_ee()), (m.ee_dim, 1))

    def _make_eeJ(self) -> Callable:
        m = self._m
        return _broadcast(self._lam(self._args(), jacobian(m._require_ee(), m.q)), (m.ee_dim, m.n))

    def _make_skel(self) -> Callable:
        m = self._m
        assert m.skeleton is not None  # ArmModel.pose reads it only when there is one
        rows = m.skeleton.rows()
        return _broadcast(self._lam(self._args(), rows), (len(rows),))

    def _make_h(self) -> Callable:
        m = self._m
        dqv = sp.Matrix(m.dq)
        h = m.V * dqv + m.friction_matrix * dqv + m.X
        q, p = self._args()
        return _broadcast3(self._lam([q, list(m.dq), p], h), (m.n, 1))


def _broadcast(f: Callable, shape) -> Callable:
    """Wrap a lambdified function of (q, p) so constant entries still give a full float array."""

    def g(q, p):
        out = f(list(q), list(p))
        return np.broadcast_to(np.array(out, dtype=float), shape) if np.ndim(out) == 0 else np.array(out, dtype=float).reshape(shape)

    return g


def _stacked(f: Callable, shape: tuple[int, ...]) -> Callable:
    """Wrap a lambdified list of entries of (q, p) into a function of a stack of points ``Q`` (N, n)."""

    def g(Q: np.ndarray, p) -> np.ndarray:
        N = Q.shape[0]
        out = f(list(Q.T), list(p))
        return np.stack([np.broadcast_to(np.asarray(v, dtype=float), (N,)) for v in out], axis=-1).reshape((N, *shape))

    return g


def _broadcast3(f: Callable, shape) -> Callable:
    def g(q, dq, p):
        return np.array(f(list(q), list(dq), list(p)), dtype=float).reshape(shape)

    return g
