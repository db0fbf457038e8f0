"""Nelder-Mead minimisation from a given simplex (Nelder and Mead 1965; the standard coefficients).

The same steps, in the same order, as ``scipy.optimize.minimize(method="Nelder-Mead")`` with
``adaptive=False`` and an ``initial_simplex`` (reflection 1, expansion 2, contraction 1/2, shrink
1/2; stop when the simplex is within ``xatol`` of its best vertex and the values within ``fatol``,
or after ``maxfev`` evaluations), so it finds the same points; it lives here because importing
scipy.optimize costs about 0.3 s, more than the rest of ``armrank analyze`` beyond numpy and sympy.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Minimum:
    """The best vertex ``x``, its value ``fun`` and how many evaluations ``nfev`` it took."""

    x: np.ndarray
    fun: float
    nfev: int


class _Budget(Exception):
    """Raised by the counted function when ``maxfev`` evaluations are spent."""


def nelder_mead(fun: Callable[[np.ndarray], float], simplex: np.ndarray, xatol: float, fatol: float, maxfev: int) -> Minimum:
    """Minimise ``fun`` from ``simplex`` (``N + 1`` vertices of ``N`` coordinates).

    The vertices are lists of floats and the steps are taken coordinate by coordinate: the same float64 operations
    as scipy's arrays (the centroid summed vertex by vertex, as numpy's reduction along the first axis does), in
    a third of the time for the distance's two coordinates, where numpy's per-call overhead was most of it."""
    sim = [[float(v) for v in row] for row in np.array(simplex, dtype=float)]
    N = len(sim[0])
    calls = 0

    def f(x: list[float]) -> float:
        nonlocal calls
        if calls >= maxfev:
            raise _Budget
        calls += 1
        return float(fun(np.array(x)))

    fsim = [np.inf] * (N + 1)
    with contextlib.suppress(_Budget):  # out of evaluations: the simplex as far as it was evaluated
        for k in range(N + 1):
            fsim[k] = f(sim[k])
    sim, fsim = _sorted(sim, fsim)
    while calls < maxfev:
        best, fbest = sim[0], fsim[0]
        if (all(abs(v[j] - best[j]) <= xatol for v in sim[1:] for j in range(N))
                and all(abs(fbest - fv) <= fatol for fv in fsim[1:])):  # np.max(...) <= tol: false as well for a NaN
            break
        with contextlib.suppress(_Budget):  # the step ran out of evaluations: calls == maxfev ends the loop
            _step(f, sim, fsim, N)
        sim, fsim = _sorted(sim, fsim)
    return Minimum(np.array(sim[0]), float(np.min(fsim)), calls)


def _sorted(sim: list[list[float]], fsim: list[float]) -> tuple[list[list[float]], list[float]]:
    """The vertices by value, ordered by ``np.argsort`` as scipy orders them (ties and NaNs included)."""
    order = np.argsort(fsim)
    return [sim[i] for i in order], [fsim[i] for i in order]


def _step(f: Callable[[list[float]], float], sim: list[list[float]], fsim: list[float], N: int) -> None:
    """One iteration on the sorted simplex, in place: reflect the worst vertex through the centroid of
    the others; expand, accept, contract (outside or inside) or shrink towards the best vertex."""
    total = sim[0]
    for row in sim[1:-1]:
        total = [a + b for a, b in zip(total, row, strict=True)]
    xbar = [a / N for a in total]
    worst = sim[-1]
    xr = [2 * a - b for a, b in zip(xbar, worst, strict=True)]
    fxr = f(xr)
    if fxr < fsim[0]:
        xe = [3 * a - 2 * b for a, b in zip(xbar, worst, strict=True)]
        fxe = f(xe)
        sim[-1], fsim[-1] = (xe, fxe) if fxe < fxr else (xr, fxr)
        return
    if fxr < fsim[-2]:
        sim[-1], fsim[-1] = xr, fxr
        return
    if fxr < fsim[-1]:
        xc = [1.5 * a - 0.5 * b for a, b in zip(xbar, worst, strict=True)]
        fxc = f(xc)
        if fxc <= fxr:
            sim[-1], fsim[-1] = xc, fxc
            return
    else:
        xcc = [0.5 * a + 0.5 * b for a, b in zip(xbar, worst, strict=True)]
        fxcc = f(xcc)
        if fxcc < fsim[-1]:
            sim[-1], fsim[-1] = xcc, fxcc
            return
    for j in range(1, N + 1):
        sim[j] = [a + 0.5 * (b - a) for a, b in zip(sim[0], sim[j], strict=True)]
        fsim[j] = f(sim[j])
