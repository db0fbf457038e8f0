"""Which states an uncontrollable (unobservable) mode lives in: the "why" beside a rank verdict.

A mode ``lambda`` of ``(A, B)`` is uncontrollable when a left vector ``w`` has ``w^* [A - lambda I, B] = 0``
(PBH): ``w^* A = lambda w^*`` and ``w^* B = 0``, a direction of the state no input reaches.  For
observability the pair is the dual ``(A^T, D^T)`` and ``w`` is (the conjugate of) a right eigenvector
``A v = lambda v`` with ``D v = 0``, a motion no output sees.  The states that carry a share of at least
:data:`SHARE` of the largest component of the null vectors are named (``q2 and dq2``; states ``z = (q, dq)``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from armrank.core.text import number

if TYPE_CHECKING:
    from armrank.core.linear.details import MovedMode

SHARE = 0.1  # a state is named when its weight in the null vectors is at least this share of the largest


def null_weights(A: np.ndarray, B: np.ndarray, lam: complex) -> np.ndarray:
    """The weight of each state in the left null vectors of ``[A - lambda I, B]`` (the smallest singular
    vector, and every other one within round-off of zero)."""
    N = A.shape[0]
    M = np.hstack([A - lam * np.eye(N), B.astype(complex)])
    U, s, _ = np.linalg.svd(M)
    tol = max(M.shape) * float(np.finfo(float).eps) * max(float(s.max()), 1.0) * 1e3
    k = max(1, int(np.sum(s <= tol)) + (N - s.size))
    W = U[:, N - k:]
    return np.sqrt(np.sum(np.abs(W) ** 2, axis=1))


def moved_states(A: np.ndarray, B: np.ndarray, lam: complex, share: float = SHARE) -> list[int]:
    """The states (0-based) a mode ``lambda`` of ``(A, B)`` lives in (module docstring)."""
    w = null_weights(A, B, lam)
    return [i for i in range(w.size) if w[i] >= share * w.max()]


def state_names(idx: list[int], n: int) -> str:
    """``[1, 3]`` of a 2-joint arm as ``q2 and dq2``."""
    names = [f"q{i + 1}" if i < n else f"dq{i - n + 1}" for i in idx]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def distinct_modes(modes: list[list[float]], scale: float) -> list[complex]:
    """The modes ``[re, im]`` with a repeated eigenvalue (split by round-off) merged and round-off
    parts set to zero: within ``sqrt(eps) max(1, scale)`` of each other, or of zero."""
    radius = float(np.sqrt(np.finfo(float).eps)) * max(1.0, scale)
    out: list[complex] = []
    for re, im in modes:
        z = complex(re if abs(re) > radius else 0.0, im if abs(im) > radius else 0.0)
        if z.imag < 0:
            z = z.conjugate()  # a complex pair is one oscillation
        if all(abs(z - w) > radius for w in out):
            out.append(z)
    return out


def eigenvalue_text(re: float, im: float) -> str:
    """A mode as written beside its states: ``-1.397``, ``±7.004j`` (a complex pair is one oscillation)."""
    if im == 0:
        return number(re, 4)
    return (f"{number(re, 4)}" if re != 0 else "") + f"±{number(abs(im), 4)}j"


def modes_text(modes: Sequence[MovedMode] | None, n: int) -> str:
    """The ``modes_moved`` of a rank test's details (each an eigenvalue ``[re, im]`` and its states) in words:
    ``0: dq1 and dq2; ±7.004j: q1, q2, dq1 and dq2``; ``none`` when there is no such mode."""
    if not modes:
        return "none"
    return "; ".join(f"{eigenvalue_text(*m.eigenvalue)}: {state_names(m.states, n)}" for m in modes)
