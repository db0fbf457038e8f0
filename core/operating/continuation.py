"""Continuation of equilibria: the passive joints solved for ``X_passive(q) = 0`` along a branch.

An under-actuated arm can be held only where its passive joints need no torque.  :func:`solve_passive`
is Newton's method on those joints at fixed other coordinates; :func:`follow_branch` moves the other
coordinates from a start to a target in small steps, re-solving each time, so a sweep stays on the
branch of equilibria through its ``--at`` point instead of jumping to the nearest zero.
"""

from __future__ import annotations

import math

import numpy as np

from armrank.core.model.protocol import ArmDynamics


def solve_passive(model: ArmDynamics, q: np.ndarray, free: list[int]) -> tuple[np.ndarray, bool]:
    """Newton on ``tau_free(q) = 0`` over the free passive coordinates, ``tau = S^-1 X`` the motor
    torques that balance gravity (``X`` itself when motors act on the coordinates), exact Jacobian."""
    from armrank.core.model.io import actuation_matrix

    S = actuation_matrix(model)
    q = q.copy()
    for _ in range(50):
        ev = model.eval(q)
        tau, dtau = np.linalg.solve(S, ev.X), np.linalg.solve(S, ev.dX)
        r = tau[free]
        scale = max(1.0, float(np.abs(ev.X).max()))
        if np.abs(r).max() <= 1e-12 * scale:
            return q, True
        Jf = dtau[np.ix_(free, free)]
        try:
            step = np.linalg.lstsq(Jf, -r, rcond=None)[0]
        except np.linalg.LinAlgError:
            return q, False
        nrm = float(np.linalg.norm(step))
        if nrm > 0.5:  # damped: stay on the branch nearest the start
            step *= 0.5 / nrm
        q[free] += step
        if not np.all(np.isfinite(q)):
            return q, False
    return q, False


CONT_STEP = 0.1  # rad or m: largest move of the grid coordinates per continuation step


def follow_branch(model: ArmDynamics, q_start: np.ndarray, q_target: np.ndarray, free: list[int]) -> tuple[np.ndarray, bool]:
    """The equilibrium on the branch through ``q_start`` whose non-free coordinates are ``q_target``'s.

    Natural-parameter continuation: solve ``X_free = 0`` at the start (the ``--at`` point), then move
    the other coordinates to their grid values in steps of at most ``CONT_STEP``, re-solving from the
    previous solution each time.  Each point depends only on the start and its own coordinates (not
    on the chunking), and a 1-D sweep stays on one family: the Pendubot from hanging down keeps link 2
    hanging (``q1 + q2 = 0``) over the whole circle of ``q1`` instead of jumping to the nearest zero.
    """
    q, ok = solve_passive(model, np.asarray(q_start, float), free)
    if not ok:
        return q, False
    fixed = [j for j in range(len(q)) if j not in free]
    start = q[fixed].copy()
    delta = np.asarray(q_target, float)[fixed] - start
    steps = max(1, math.ceil(float(np.abs(delta).max(initial=0.0)) / CONT_STEP))
    for k in range(1, steps + 1):
        q[fixed] = start + delta * (k / steps)
        q, ok = solve_passive(model, q, free)
        if not ok:
            return q, False
    return q, True

