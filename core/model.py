"""The symbolic arm model ``W(z1) z2' + V(z1, z2) z2 + F z2 + X(z1) = u`` (Rubio et al., eq. 1).

An :class:`ArmModel` holds sympy expressions in the joint coordinates ``z1`` (``q``) and
velocities ``z2`` (``dq``), the parameter symbols with their numeric values, and compiled
numeric kernels for the quantities the techniques evaluate at an operating point.  The
parameter values are arguments of the kernels, so a numeric parameter edit never re-derives
or re-compiles the model.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable, Literal

import numpy as np
import sympy as sp

JointType = Literal["R", "P"]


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

    @property
    def n(self) -> int:
        return len(self.q)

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

    def with_params(self, values: dict[str, float]) -> "ArmModel":
        """A copy with some parameter values replaced (no re-derivation, kernels shared)."""
        unknown = set(values) - {s.name for s in self.params}
        if unknown:
            raise KeyError(f"unknown parameter(s) {sorted(unknown)}; known: {sorted(s.name for s in self.params)}")
        new_params = {s: float(values.get(s.name, v)) for s, v in self.params.items()}
        fields = {k: v for k, v in self.__dict__.items() if k != "kernels"}  # kernels: a cached_property
        clone = ArmModel(**{**fields, "params": new_params})
        clone.__dict__["kernels"] = self.kernels
        return clone

    @property
    def friction_matrix(self) -> sp.Matrix:
        return self.friction if self.friction is not None else sp.zeros(self.n, self.n)

    def numeric(self, expr: sp.Expr | sp.Matrix) -> sp.Expr | sp.Matrix:
        """``expr`` with the parameter values substituted."""
        return expr.xreplace({s: sp.Float(v) for s, v in self.params.items()})

    @cached_property
    def kernels(self) -> "Kernels":
        return Kernels.build(self)

    def eval(self, q0, dq0=None, values: dict[str, float] | None = None) -> "Evaluated":
        """Evaluate ``W, dW/dq, X, dX/dq, V(q, 0), F`` at a configuration (dq0 ignored: z2 = 0)."""
        k = self.kernels
        p = self.param_vector(values) if values else np.array([self.params[s] for s in self.param_symbols], dtype=float)
        q0 = np.asarray(q0, dtype=float)
        return Evaluated(
            W=np.asarray(k.W(q0, p), dtype=float),
            dW=np.asarray(k.dW(q0, p), dtype=float).reshape(self.n, self.n, self.n),
            X=np.asarray(k.X(q0, p), dtype=float).reshape(self.n),
            dX=np.asarray(k.dX(q0, p), dtype=float).reshape(self.n, self.n),
            Vlin=np.asarray(k.Vlin(q0, p), dtype=float).reshape(self.n, self.n),
            F=np.asarray(k.F(q0, p), dtype=float).reshape(self.n, self.n),
        )

    def accel(self, q, dq, u, values: dict[str, float] | None = None) -> np.ndarray:
        """The explicit model ``z2' = W^-1 (u - V z2 - F z2 - X)`` (eq. 19), full input vector u."""
        k = self.kernels
        p = self.param_vector(values) if values else np.array([self.params[s] for s in self.param_symbols], dtype=float)
        W = np.asarray(k.W(np.asarray(q, float), p), dtype=float)
        h = np.asarray(k.h(np.asarray(q, float), np.asarray(dq, float), p), dtype=float).reshape(self.n)
        return np.linalg.solve(W, np.asarray(u, float) - h)


@dataclass
class Evaluated:
    """Numeric model quantities at one configuration, velocities zero."""

    W: np.ndarray  # (n, n)
    dW: np.ndarray  # (n, n, n): dW[i, j, k] = d W_ij / d q_k
    X: np.ndarray  # (n,)
    dX: np.ndarray  # (n, n): d X_i / d q_k
    Vlin: np.ndarray  # (n, n): d (V(q, dq) dq) / d dq at dq = 0 (zero for pure Coriolis terms)
    F: np.ndarray  # (n, n) viscous friction


@dataclass
class Kernels:
    W: Callable
    dW: Callable
    X: Callable
    dX: Callable
    Vlin: Callable
    F: Callable
    h: Callable  # V(q,dq) dq + F dq + X(q), the non-inertial part

    @classmethod
    def build(cls, m: ArmModel) -> "Kernels":
        n = m.n
        ps = m.param_symbols
        q, dq = m.q, m.dq
        zero_dq = {s: 0 for s in dq}
        Fm = m.friction_matrix
        Vdq = m.V * sp.Matrix(dq)
        dW = sp.Array([[[sp.diff(m.W[i, j], q[k]) for k in range(n)] for j in range(n)] for i in range(n)])
        dX = m.X.jacobian(q)
        Vlin = Vdq.jacobian(dq).xreplace(zero_dq)
        h = Vdq + Fm * sp.Matrix(dq) + m.X

        def lam(args, expr):
            return sp.lambdify(args, expr, modules="numpy", cse=True)

        qv = sp.Matrix(q)
        dqv = sp.Matrix(dq)
        pv = sp.Matrix(ps) if ps else sp.Matrix([sp.Symbol("_unused")])
        args = [list(qv), list(pv)]
        return cls(
            W=_broadcast(lam(args, m.W), (n, n)),
            dW=_broadcast(lam(args, dW), (n, n, n)),
            X=_broadcast(lam(args, m.X), (n, 1)),
            dX=_broadcast(lam(args, dX), (n, n)),
            Vlin=_broadcast(lam(args, Vlin), (n, n)),
            F=_broadcast(lam(args, Fm), (n, n)),
            h=_broadcast3(lam([list(qv), list(dqv), list(pv)], h), (n, 1)),
        )


def _broadcast(f: Callable, shape) -> Callable:
    """Wrap a lambdified function of (q, p) so constant entries still give a full float array."""

    def g(q, p):
        out = f(list(q), list(p))
        return np.broadcast_to(np.array(out, dtype=float), shape) if np.ndim(out) == 0 else np.array(out, dtype=float).reshape(shape)

    return g


def _broadcast3(f: Callable, shape) -> Callable:
    def g(q, dq, p):
        return np.array(f(list(q), list(dq), list(p)), dtype=float).reshape(shape)

    return g
