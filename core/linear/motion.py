"""The motion of an uncontrollable (unobservable) mode: the direction a drawing displaces the arm along.

The controllable subspace of ``(A, B)`` (spanned by ``B, A B, A^2 B ...``) is invariant under ``A``; on its orthogonal
complement ``Q_u`` the state evolves by ``A_u = Q_u^T A Q_u`` whatever the inputs do, and a right eigenvector ``v`` of
``A_u`` for the mode ``lambda`` gives the state direction ``Q_u v``: the motion no motor can reach or stop.  For an
unobservable mode the unobservable subspace (``ker`` of ``D, D A, ...``) is itself invariant, and ``Q_o v`` is a
motion the outputs do not see; it is computed as the same construction on the dual pair ``(A^T, D^T)``, whose
controllable subspace is the orthogonal complement of the unobservable one.  The subspace dimension is the rank
test's decided one; the basis comes from an orthogonal Krylov sequence (block Arnoldi, no Kalman matrix).  A complex
eigenvector is turned to its most real phase and its real part kept (an oscillation drawn at one instant).
"""

from __future__ import annotations

import numpy as np


def reachable_basis(A: np.ndarray, B: np.ndarray, dim: int) -> np.ndarray:
    """An orthonormal basis (``N x dim``) of the span of ``B, A B, A^2 B, ...``, the first ``dim`` directions found."""
    N = A.shape[0]
    scale = max(float(np.linalg.norm(A, 2)), float(np.linalg.norm(B, 2)) if B.size else 0.0, 1.0)
    tol = N * float(np.finfo(float).eps) * scale * 1e3
    Q = np.zeros((N, 0))
    block = B.astype(float)
    while Q.shape[1] < dim and block.size:
        block = block - Q @ (Q.T @ block)
        U, s, _ = np.linalg.svd(block, full_matrices=False)
        new = U[:, s > tol * max(1.0, float(s.max(initial=0.0)))]
        if new.shape[1] == 0:
            break
        new = new - Q @ (Q.T @ new)  # re-orthogonalize once
        new, _ = np.linalg.qr(new)
        Q = np.hstack([Q, new])[:, :dim]
        block = A @ new
    return Q


def uncontrollable_motion(A: np.ndarray, B: np.ndarray, dim: int, lam: complex) -> np.ndarray | None:
    """The unit state direction of the uncontrollable mode ``lambda`` of ``(A, B)``, whose controllable subspace has
    dimension ``dim`` (module docstring); None when that is the whole state."""
    return _motion(A, reachable_basis(A, B, dim), lam)


def unobservable_motion(A: np.ndarray, D: np.ndarray, dim: int, lam: complex) -> np.ndarray | None:
    """The unit eigenvector ``v`` of the unobservable mode ``lambda`` of ``(A, D)`` (``A v = lambda v``, ``D v = 0``),
    whose observable subspace has dimension ``dim``; None when that is the whole state."""
    return _motion(A, reachable_basis(A.T, D.T, dim), lam)


def _motion(A: np.ndarray, Q: np.ndarray, lam: complex) -> np.ndarray | None:
    """``Q_u v`` for the eigenvector ``v`` of ``Q_u^T A Q_u`` nearest ``lambda``, ``Q_u`` the complement of ``Q``."""
    N = A.shape[0]
    if Q.shape[1] >= N:
        return None
    U = np.linalg.svd(Q, full_matrices=True)[0] if Q.shape[1] else np.eye(N)
    Qu = U[:, Q.shape[1]:]
    M = Qu.T @ A @ Qu
    ev = np.linalg.eigvals(M)
    mu = complex(ev[int(np.argmin(np.abs(ev - lam)))])
    # the null vector of M - mu I by its SVD, not eig's eigenvector: at a defective eigenvalue (the double zero of
    # a rigid mode, a Jordan block) eig returns two nearly parallel vectors whose mix of positions and velocities
    # depends on the CPU's kernels; the smallest singular vector is the eigenvector itself
    _, sv, Vh = np.linalg.svd(M - mu * np.eye(M.shape[0]))
    k = max(1, int(np.sum(sv <= np.sqrt(np.finfo(float).eps) * max(1.0, float(np.abs(M).max(initial=0.0))))))
    E = Qu @ Vh[-k:].conj().T  # the eigenspace (several directions where the mode is repeated, M ~ mu I)
    # of several, the one that displaces the joints most (a drawable motion, the same on every machine)
    v = E @ np.linalg.svd(E[: N // 2])[2][0].conj() if k > 1 else E[:, 0]
    k = int(np.argmax(np.abs(v)))
    r = np.real(v * np.exp(-1j * np.angle(v[k])))
    return r / np.linalg.norm(r)


def position_part(w: np.ndarray, n: int) -> tuple[np.ndarray, float]:
    """The joint-coordinate part of a state direction ``w = (dq, d dq)`` scaled to a largest entry of 1, and the
    share of ``w``'s length it carries (0 when the mode lives in the velocities only)."""
    p = np.asarray(w[:n], float)
    share = float(np.linalg.norm(p) / max(float(np.linalg.norm(w)), 1e-300))
    big = float(np.abs(p).max(initial=0.0))
    return (p / big if big > 0 else p), share
