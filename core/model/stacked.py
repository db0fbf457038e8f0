"""The model's quantities at many configurations at once (sweeps), a module of its own below both models."""

from __future__ import annotations

from collections.abc import Callable
from functools import cached_property

import numpy as np


class StackedDynamics:
    """The quantities of eq. (1) at ``N`` configurations ``Q`` (shape ``(N, n)``) at once, ``z2 = 0``: arrays with a
    leading axis of points (``W`` is ``(N, n, n)``, ``X`` is ``(N, n)`` ...), for sweeps.  ``dW`` (n^3 entries a
    point), ``dX`` and the end-effector Jacobian ``J`` (``(N, m, n)``) are evaluated when first read (a numeric chain's
    complex-step pass: the modified linear technique's probe of the origin reads ``W`` and ``X`` only)."""

    def __init__(self, Q: np.ndarray, W: np.ndarray, X: np.ndarray, dX: Callable[[], np.ndarray], Vlin: np.ndarray,
                 F: np.ndarray, dW: Callable[[], np.ndarray], J: Callable[[], np.ndarray | None]) -> None:
        self.Q, self.W, self.X, self.Vlin, self.F = Q, W, X, Vlin, F
        self._dX, self._dW, self._J = dX, dW, J

    @cached_property
    def dX(self) -> np.ndarray:  # (N, n, n): dX[p, i, k] = d X_i / d q_k at point p
        return self._dX()

    @cached_property
    def dW(self) -> np.ndarray:  # (N, n, n, n): dW[p, i, j, k] = d W_ij / d q_k at point p
        return self._dW()

    @cached_property
    def J(self) -> np.ndarray | None:  # (N, m, n) end-effector Jacobian, None without an end effector
        return self._J()


__all__ = ["StackedDynamics"]
