"""What the techniques, operating points, nonlinear tests and reports need from an arm model.

Both the symbolic :class:`~armrank.core.model.symbolic.ArmModel` (sympy expressions of eq. 1) and the
numeric :class:`~armrank.core.model.numeric.NumericChainModel` (rigid-body algorithms) satisfy
:class:`ArmDynamics`; code that needs the sympy expressions themselves (Taylor jets, symbolic minors,
equilibria of ``X(q) = 0``) narrows with :func:`has_expressions`, which reads ``model.symbolic``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Protocol, TypeGuard

import numpy as np

from armrank.core.model.pose import Pose
from armrank.core.model.stacked import StackedDynamics

if TYPE_CHECKING:
    from armrank.core.model.evaluated import Evaluated
    from armrank.core.model.numeric import LazyEvaluated, NumericChainModel
    from armrank.core.model.symbolic import ArmModel, LazyEval


class EvaluatedDynamics(Protocol):
    """The quantities of eq. (1) at one configuration ``q0`` with ``z2 = 0`` (read-only)."""

    @property
    def W(self) -> np.ndarray: ...  # (n, n) inertia W(q0)

    @property
    def X(self) -> np.ndarray: ...  # (n,) gravity vector X(q0)

    @property
    def dX(self) -> np.ndarray: ...  # (n, n): dX_i / dq_k

    @property
    def Vlin(self) -> np.ndarray: ...  # (n, n): d(V(q, dq) dq) / d dq at dq = 0

    @property
    def F(self) -> np.ndarray: ...  # (n, n) viscous friction

    @property
    def dW(self) -> np.ndarray: ...  # (n, n, n): dW_ij / dq_k

    @property
    def dW_diag(self) -> np.ndarray: ...  # (n, n): dW_ii / dq_k


class ArmDynamics(Protocol):
    """An n-joint arm ``W(z1) z2' + V(z1, z2) z2 + F z2 + X(z1) = u`` (eq. 1) that can be evaluated.

    ``params`` maps parameter keys (sympy symbols or plain names, both with ``.name``) to values;
    ``ee`` is the end-effector description or None, ``ee_dim`` its number of outputs (0 without one).
    """

    name: str
    source: str
    notes: list[str]
    joint_labels: list[str] | None
    param_info: dict[str, str]
    engine_reason: str
    actuation: Any  # S, motor torques -> generalized forces (a sympy n x n Matrix), or None: the identity
    paper_preset: str | None  # the paper's preset this model is verbatim (the audit's key), else None

    @property
    def kind(self) -> str: ...  # "verbatim" (printed in the paper) or "derived"

    @property
    def engine(self) -> str: ...  # "symbolic" | "numeric"

    @property
    def symbolic(self) -> bool: ...  # carries sympy expressions (an ArmModel)

    @property
    def n(self) -> int: ...

    @property
    def joint_types(self) -> Sequence[str]: ...  # "R" | "P" per joint

    @property
    def all_rotational(self) -> bool: ...

    @property
    def params(self) -> Mapping[Any, float]: ...

    def param_values(self) -> dict[str, float]:
        """Parameter values by name, sorted by name."""
        ...

    @property
    def ee(self) -> object | None: ...

    @property
    def ee_dim(self) -> int: ...

    def ee_outputs(self) -> list[str]:
        """The end-effector outputs as text, one per output."""
        ...

    def ee_position(self, q: np.ndarray) -> np.ndarray:
        """``h(q)``, the end-effector outputs (raises ComputationError without an end effector)."""
        ...

    def ee_jacobian(self, q: np.ndarray) -> np.ndarray:
        """``J(q) = dh/dq``, shape ``(ee_dim, n)``."""
        ...

    def pose(self, q: np.ndarray) -> Pose | None:
        """Where the joints, centres of mass and tip are at ``q`` (core/model/pose.py); None when unknown."""
        ...

    def eval(self, q0: Any, dq0: Any = None, values: dict[str, float] | None = None) -> EvaluatedDynamics:
        """``W, dW/dq, X, dX/dq, Vlin, F`` at ``q0`` (velocities zero)."""
        ...

    def eval_batch(self, Q: np.ndarray) -> StackedDynamics:
        """:meth:`eval` at every row of ``Q`` (``(N, n)``), vectorized over the points (kernels compiled once)."""
        ...

    def mass_matrix(self, q: Any) -> np.ndarray:
        """``W(q)``."""
        ...

    def bias(self, q: Any, dq: Any) -> np.ndarray:
        """``V(q, dq) dq + F dq + X(q)``."""
        ...

    def accel(self, q: Any, dq: Any, u: Any, values: dict[str, float] | None = None) -> np.ndarray:
        """``z2' = W^-1 (u - V z2 - F z2 - X)`` (eq. 19)."""
        ...

    def with_params(self, values: dict[str, float]) -> ArmDynamics:
        """A copy with some parameter values replaced by name."""
        ...


def has_expressions(model: ArmDynamics) -> TypeGuard[ArmModel]:
    """Whether ``model`` carries the sympy expressions of eq. (1) (an :class:`ArmModel`), read from
    its ``symbolic`` attribute; numeric chains have values and derivatives only."""
    return model.symbolic


if TYPE_CHECKING:  # mypy checks that both model kinds satisfy the protocols (no runtime cost)

    def _conforms(a: ArmModel, b: NumericChainModel, ea: LazyEval, eb: LazyEvaluated, e: Evaluated) -> None:
        models: list[ArmDynamics] = [a, b]
        evaluated: list[EvaluatedDynamics] = [ea, eb, e]
        del models, evaluated
