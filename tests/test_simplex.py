"""core/linear/simplex.py against its oracle, scipy.optimize.minimize(method="Nelder-Mead")."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

from armrank.core.linear.distance import sigma_min
from armrank.core.linear.simplex import nelder_mead


def _scipy(fun, simplex, xatol, fatol, maxfev):
    return minimize(fun, simplex[0], method="Nelder-Mead",
                    options={"initial_simplex": simplex, "xatol": xatol, "fatol": fatol, "maxfev": maxfev})


@pytest.mark.parametrize("seed", range(12))
def test_same_points_as_scipy_on_distance_problems(seed):
    """The distance's polish: sigma_min([A - sI, B]) over (re, im) from an eigenvalue; identical steps give identical points."""
    rng = np.random.default_rng(seed)
    N, m = int(rng.integers(2, 7)), int(rng.integers(1, 3))
    A, B = rng.normal(size=(N, N)), rng.normal(size=(N, m)) * 10.0 ** rng.uniform(-3, 0)
    s0 = complex(np.linalg.eigvals(A)[0])

    def fun(p):
        return float(sigma_min(A, B, np.array([p[0] + 1j * abs(p[1])]))[0])

    step = max(abs(s0), 1.0) * 1e-2
    simplex = np.array([[s0.real, s0.imag], [s0.real + step, s0.imag], [s0.real, s0.imag + step]])
    maxfev = int(rng.choice([7, 40, 200]))  # also stopped by the budget mid-iteration
    ours, theirs = nelder_mead(fun, simplex, 1e-12, 1e-16, maxfev), _scipy(fun, simplex, 1e-12, 1e-16, maxfev)
    assert ours.nfev == theirs.nfev
    assert np.array_equal(ours.x, theirs.x) and ours.fun == theirs.fun


@pytest.mark.parametrize("dim", [1, 2, 3, 5, 9])
def test_same_points_as_scipy_on_rosenbrock(dim):
    rng = np.random.default_rng(dim)
    simplex = rng.normal(size=(dim + 1, dim))

    def rosen(x):
        return float(np.sum(100 * (x[1:] - x[:-1] ** 2) ** 2 + (1 - x[:-1]) ** 2) + (x[0] - 0.3) ** 2)

    ours, theirs = nelder_mead(rosen, simplex, 1e-8, 1e-8, 400 * dim), _scipy(rosen, simplex, 1e-8, 1e-8, 400 * dim)
    assert ours.nfev == theirs.nfev and np.array_equal(ours.x, theirs.x) and ours.fun == theirs.fun


def test_converges_on_a_quadratic():
    r = nelder_mead(lambda x: float((x[0] - 1) ** 2 + 3 * (x[1] + 2) ** 2), np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.1]]),
                    1e-10, 1e-20, 1000)
    assert r.x == pytest.approx([1.0, -2.0], abs=1e-8) and r.fun < 1e-16 and r.nfev < 1000


def test_the_polish_evaluates_sigma_min(monkeypatch):
    """The distance's polish evaluates sigma_min([A - sI, B]) one s at a time: the same numbers as the batched form."""
    from armrank.core.linear import distance as dist

    rng = np.random.default_rng(7)
    A, B = rng.normal(size=(5, 5)), rng.normal(size=(5, 2))
    calls = []
    real = dist.nelder_mead

    def spy(fun, simplex, **kw):
        r = real(fun, simplex, **kw)
        pts = np.array([[0.3, -0.2], [1.5, 0.7], [-2.0, 0.0]])
        calls.append([fun(p) for p in pts] == list(sigma_min(A, B, pts[:, 0] + 1j * np.abs(pts[:, 1]))))
        return r

    monkeypatch.setattr(dist, "nelder_mead", spy)
    dist.distance(A, B)
    assert calls and all(calls)
