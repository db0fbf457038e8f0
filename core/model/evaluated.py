"""The numbers of eq. (1) at one configuration (velocities zero), whichever engine computed them.

Kept apart from the symbolic model so that the numeric engine (URDF, DH chains) never imports sympy.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

JointType = Literal["R", "P"]


@dataclass
class Evaluated:
    """Numeric model quantities at one configuration, velocities zero."""

    W: np.ndarray  # (n, n)
    dW: np.ndarray  # (n, n, n): dW[i, j, k] = d W_ij / d q_k
    X: np.ndarray  # (n,)
    dX: np.ndarray  # (n, n): d X_i / d q_k
    Vlin: np.ndarray  # (n, n): d (V(q, dq) dq) / d dq at dq = 0 (zero for pure Coriolis terms)
    F: np.ndarray  # (n, n) viscous friction

    @property
    def dW_diag(self) -> np.ndarray:  # (n, n): d W_ii / d q_k
        return np.stack([self.dW[i, i, :] for i in range(self.dW.shape[0])])
