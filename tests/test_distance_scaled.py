"""The distance to uncontrollability on badly scaled pairs and arms, against brute force.

A certified lower bound must never be above the true ``tau``.  Brute force (independent of the module's
search): a dense polar grid scaled to the spectrum and a grid over the field of values' box, multi-start
Nelder-Mead (scipy.optimize) from the eigenvalues, their real parts, 0, the best grid nodes and the module's
own point, and mpmath's ``sigma_min`` (40 digits) at the best points.  The brute-force minimum is an upper
bound of ``tau``, so ``lower <= brute`` is necessary; ``upper`` must be attained (``>= brute - round-off``).
Where the module certifies, an independent Lipschitz branch and bound (written here) checks that no point of
the field of values' box lies below the lower bound, within a budget.  Fast by default; ``-m slow`` for more pairs.
"""

from __future__ import annotations

import numpy as np
import pytest

from armrank.core.linear.distance import EPS, distance, sigma_min

HUNT52 = """name = "hunt52"
kind = "planar"
plane = "vertical"
gravity = 9.81
angles = "relative"
zero = "up"
friction_model = "relative"
[[links]]
joint = "P"
mass = 0.00174
length = 0.626
[[links]]
joint = "R"
mass = 0.0284
length = 1.12
offset = "pi/2"
friction = 1.75
[[links]]
joint = "R"
mass = 0.00768
length = 0.042
friction = 0.0566
offset = "pi/2"
[[links]]
joint = "R"
mass = 33.6
length = 0.0364
"""
HUNT52_TAU = 0.05884  # sigma_min at s = -41.911 (mpmath, 40 digits, on the analysis' own A0, B0)


def _roundoff(A, B, s) -> float:
    return 8 * (A.shape[0] + B.shape[1]) * EPS * (float(np.linalg.norm(np.hstack([A, B]), 2)) + abs(s))


def _mp_sigma_min(A, B, s: complex) -> float:
    import mpmath

    with mpmath.workdps(40):
        M = mpmath.matrix(np.hstack([A - s * np.eye(A.shape[0]), B]).tolist())
        G = M * M.transpose_conj()
        return float(mpmath.sqrt(min(mpmath.re(e) for e in mpmath.eighe(G, eigvals_only=True))))


def _brute(A, B, extra: list[complex], k: int = 81) -> tuple[float, complex]:
    """The least sigma_min found by brute force (module docstring), as mpmath computes it, and where."""
    from scipy.optimize import minimize

    ev = np.linalg.eigvals(A)
    mags = np.abs(ev)[np.abs(ev) > 1e-12]
    lo, hi = (mags.min() / 10, 10 * mags.max()) if mags.size else (1e-3, 1e3)
    polar = (np.geomspace(lo, hi, 2 * k)[:, None] * np.exp(1j * np.linspace(0, np.pi, k))[None, :]).ravel()
    x0, x1 = np.linalg.eigvalsh((A + A.T) / 2)[[0, -1]]
    y1 = max(float(np.linalg.eigvalsh((A - A.T) / 2j)[-1]), 0.0)
    box = (np.linspace(x0, x1, 2 * k)[:, None] + 1j * np.linspace(0, y1, k)[None, :]).ravel()
    Z = np.concatenate([polar, box, ev, ev.real, [0.0]])
    f = sigma_min(A, B, Z)
    starts = list(Z[np.argsort(f)[:6]]) + list(ev[ev.imag >= 0]) + list(np.unique(ev.real).astype(complex)) + [0j] + list(extra)
    found = []
    for z in starts:
        r = minimize(lambda p: sigma_min(A, B, np.array([p[0] + 1j * abs(p[1])]))[0], [z.real, abs(z.imag)],
                     method="Nelder-Mead", options={"xatol": 1e-12 * max(1.0, abs(z)), "fatol": 1e-16, "maxfev": 400,
                                                    "initial_simplex": [[z.real, abs(z.imag)],
                                                                        [z.real + 1e-2 * max(abs(z), 1e-3), abs(z.imag)],
                                                                        [z.real, abs(z.imag) + 1e-2 * max(abs(z), 1e-3)]]})
        found.append((float(r.fun), complex(r.x[0], abs(r.x[1]))))
    found.sort(key=lambda t: t[0])
    best = [(_mp_sigma_min(A, B, z), z) for _, z in found[:3]] + [(_mp_sigma_min(A, B, z), z) for z in extra]
    return min(best, key=lambda t: t[0])


def _lipschitz_check(A, B, lower: float, budget: int = 200_000) -> bool | None:
    """An independent branch and bound: True if sigma_min >= lower - round-off on the whole field of values'
    box (sigma_min is 1-Lipschitz in s), False if a point below ``lower`` is found, None out of budget."""
    x0, x1 = np.linalg.eigvalsh((A + A.T) / 2)[[0, -1]]
    y1 = max(float(np.linalg.eigvalsh((A - A.T) / 2j)[-1]), 0.0)
    r = _roundoff(A, B, max(abs(x0), abs(x1), y1))
    x0, x1, y1 = x0 - r, x1 + r, y1 + r
    w = max(x1 - x0, y1, 1e-300)
    n = 64
    hx, hy = (x1 - x0) / n / 2, y1 / n / 2
    c = ((x0 + hx * (2 * np.arange(n) + 1))[:, None] + 1j * (hy * (2 * np.arange(n) + 1))[None, :]).ravel()
    used = 0
    while c.size:
        f = sigma_min(A, B, c)
        used += c.size
        if np.any(f < lower - r):
            return False
        keep = f - np.hypot(hx, hy) - r < lower
        if not np.any(keep):
            return True
        if used + 4 * int(keep.sum()) > budget or np.hypot(hx, hy) < 1e-14 * w:
            return None
        hx, hy = hx / 2, hy / 2
        k = c[keep]
        c = np.concatenate([k + dx * hx + 1j * dy * hy for dx in (-1, 1) for dy in (-1, 1)])
    return True


def _check(A, B, stats: dict) -> None:
    d = distance(A, B)
    s = complex(*d.s)
    tau, where = _brute(A, B, [s])
    r = _roundoff(A, B, abs(where))
    stats["pairs"] += 1
    assert d.lower is not None and d.lower <= tau + r, (d, tau, where)  # a valid lower bound, certified or not
    assert d.upper >= tau - r, (d, tau, where)  # the upper bound is attained, not below the minimum
    assert d.upper <= _mp_sigma_min(A, B, complex(d.s[0], d.s[1])) * (1 + 1e-5) + r  # ... at the point it reports
    if d.certified:
        stats["certified"] += 1
        assert d.upper <= (1 + d.accuracy) * d.lower * (1 + 1e-12) + r
        if d.lower > 0:
            ok = _lipschitz_check(A, B, d.lower)
            assert ok is not False, (d, "a point of the box is below the certified lower bound")
            stats["lipschitz"] += ok is True
    else:
        assert d.reason
    stats["found"] += d.upper <= tau * (1 + 1e-6) + r  # the search found the brute-force minimum


def _scaled_pairs(seeds):
    for seed in seeds:
        rng = np.random.default_rng(5000 + seed)
        N, m = 3 + seed % 3, 1 + seed % 2
        A, B = rng.standard_normal((N, N)), rng.standard_normal((N, m))
        t = 10.0 ** rng.uniform(-3, 3, N)  # a diagonal similarity 1e-3 .. 1e3: tau changes, the pair stays controllable
        yield t[:, None] * A / t[None, :], t[:, None] * B


def _arms(slow: bool):
    from armrank.core.analysis.pipeline import build_analysis

    rng = np.random.default_rng(11)
    cases = [("acrobot", {"gravity": "1e-6"}), ("pendubot", {"gravity": "1e-6"}),
             ("acrobot", {"links.1.mass": "10", "links.2.mass": "0.001"}),
             ("pendubot", {"links.1.mass": "0.002", "links.2.mass": "20", "links.2.length": "0.05"})]
    if slow:
        for _ in range(8):
            m1, m2 = 10.0 ** rng.uniform(-3, 1, 2)
            cases.append((str(rng.choice(["acrobot", "pendubot"])), {"links.1.mass": f"{m1:.4g}", "links.2.mass": f"{m2:.4g}",
                                                                     "gravity": f"{10.0 ** rng.uniform(-6, 1):.3g}"}))
    for name, sets in cases:
        A, B, D = build_analysis(name, sets=sets).techniques["reference"].system()
        yield A, B
        yield A.T, D.T


@pytest.fixture
def stats():
    s = {"pairs": 0, "certified": 0, "lipschitz": 0, "found": 0}
    yield s
    print(f"\nscaled suite: {s}")


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
def test_scaled_random_pairs(stats):
    for A, B in _scaled_pairs(range(6)):
        _check(A, B, stats)
    assert stats["pairs"] == 6


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
def test_arms_with_tiny_gravity_and_masses_over_four_decades(stats):
    for A, B in _arms(slow=False):
        _check(A, B, stats)
    assert stats["pairs"] == 8


@pytest.mark.slow
def test_scaled_random_pairs_many(stats):
    for A, B in _scaled_pairs(range(6, 66)):
        _check(A, B, stats)


@pytest.mark.slow
def test_random_arms_over_four_decades(stats):
    for A, B in _arms(slow=True):
        _check(A, B, stats)


def test_hunt52_bracket_holds_the_true_distance_or_is_not_certified(tmp_path):
    """The reported arm: it printed certified [0.0703, 0.0717] while sigma_min is 0.05884 at s = -41.911."""
    from armrank.core.analysis.pipeline import build_analysis

    path = tmp_path / "hunt52.toml"
    path.write_text(HUNT52, encoding="utf-8")
    a = build_analysis(str(path), at="q=-0.164395,1.314771,1.917651,-1.270817", actuated="2", sensed="dq1,dq3")
    t = a.techniques["reference"]
    d = t.controllability.details.distance
    A, B, _ = t.system()
    assert d.upper == pytest.approx(HUNT52_TAU, rel=1e-4)  # the search finds the basin at s = -41.911
    assert d.s[0] == pytest.approx(-41.911, abs=1e-2)
    assert sigma_min(A, B, np.array([-41.911]))[0] == pytest.approx(HUNT52_TAU, rel=1e-4)
    assert _mp_sigma_min(A, B, -41.911) == pytest.approx(HUNT52_TAU, rel=1e-4)
    assert d.lower <= HUNT52_TAU <= d.upper * (1 + 1e-6) or not d.certified
    assert d.lower <= HUNT52_TAU  # the lower bound is valid even when not certified
    if not d.certified:
        assert d.reason
