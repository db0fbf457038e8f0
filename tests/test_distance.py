"""The distance to uncontrollability (core/linear/distance.py) against closed forms and brute force."""

from __future__ import annotations

import numpy as np
import pytest

from armrank.core.linear.distance import METHOD_BB, METHOD_GU, QUICK, REL, distance, gu_pairs, observability_distance, sigma_min
from armrank.core.linear.rank import pbh


def _brackets(d, tau: float, slack: float = 1e-12) -> None:
    assert d.lower is not None
    assert d.lower - slack <= tau <= d.upper + slack
    if d.certified:
        assert d.upper <= (1 + d.accuracy) * d.lower + slack


def test_uncontrollable_pair_is_at_distance_zero():
    A = np.diag([1.0, 2.0, 3.0])
    B = np.array([[1.0], [0.0], [1.0]])  # the mode at 2 is not driven
    d = distance(A, B)
    assert d.upper < 1e-13 and d.lower == 0.0 and d.certified
    assert d.s == pytest.approx([2.0, 0.0], abs=1e-9)


def test_unobservable_pair_is_at_distance_zero():
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    d = observability_distance(A, np.array([[0.0, 1.0]]))  # only the velocity of a double integrator
    assert d.upper < 1e-13 and d.certified


@pytest.mark.parametrize(("a", "b"), [(3.0, [0.4, 0.3]), (-2.0, [1e-3]), (0.0, [5.0, 0.0, 1.0])])
def test_scalar_closed_form(a, b):
    # sigma_min([a - s, b]) = sqrt(|a - s|^2 + |b|^2), least at s = a: tau = |b|
    d = distance(np.array([[a]]), np.array([b]))
    tau = float(np.linalg.norm(b))
    _brackets(d, tau)
    assert d.certified and d.upper == pytest.approx(tau, rel=1e-9)
    assert d.s[0] == pytest.approx(a, abs=1e-6 * max(1, abs(a)))


def _double_integrator_tau(b: float) -> float:
    # [[-s, 1, 0], [0, -s, b]] has Gram eigenvalue t + (1 + b^2)/2 - sqrt(((1 - b^2)/2)^2 + t), t = |s|^2;
    # least at t = 1/4 - ((1 - b^2)/2)^2 when b^2 <= 2, giving tau^2 = b^2 - b^4/4, else at t = 0 giving 1
    return abs(b) * np.sqrt(1 - b * b / 4) if b * b <= 2 else 1.0


@pytest.mark.parametrize("b", [0.05, 0.5, 1.0, 1.3, 3.0])
def test_double_integrator_closed_form(b):
    d = distance(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [b]]))
    tau = _double_integrator_tau(b)
    _brackets(d, tau)
    assert d.upper == pytest.approx(tau, rel=1e-8)
    assert d.lower >= tau / (1 + 5 * REL)


@pytest.mark.parametrize("seed", range(4))
def test_random_pairs_against_a_dense_grid(seed):
    rng = np.random.default_rng(seed)
    A, B = rng.standard_normal((3, 3)), rng.standard_normal((3, 1))
    # a grid of spacing h over a box holding the field of values: its minimum is within h / sqrt(2) of tau
    R = float(np.linalg.norm(A, 2)) + 0.1
    xs = np.linspace(-R, R, 601)
    ys = np.linspace(0, R, 301)
    h = xs[1] - xs[0]
    grid = float(sigma_min(A, B, (xs[:, None] + 1j * ys[None, :]).ravel()).min())
    for d in (distance(A, B, quick=0), distance(A, B)):  # Gu's test alone, and after the short branch and bound
        assert d.certified and d.lower <= grid + 1e-12
        assert grid - h / np.sqrt(2) <= d.upper <= grid + 1e-12
    d = distance(A, B, quick=0)
    assert d.method == METHOD_GU and d.tests >= 1


def _grid_tau(A, B, k=241):
    """tau by brute force: the least sigma_min on a k x k/2 grid over the field of values' box, then a local
    minimisation from the best node (scipy, independent of the module's own search)."""
    from scipy.optimize import minimize

    R = float(np.linalg.norm(A, 2)) + 0.1
    Z = (np.linspace(-R, R, k)[:, None] + 1j * np.linspace(0, R, k // 2)[None, :]).ravel()
    z = Z[int(np.argmin(sigma_min(A, B, Z)))]
    r = minimize(lambda p: sigma_min(A, B, np.array([p[0] + 1j * p[1]]))[0], [z.real, z.imag], method="Powell",
                 options={"xtol": 1e-12, "ftol": 1e-15})
    return float(r.fun)


@pytest.mark.parametrize("seed", range(6))
def test_random_multi_input_pairs_bracket_the_grid_minimum(seed):
    # 4 to 6 states, 1 or 2 inputs, badly scaled columns: Gu's bracket holds the brute-force minimum
    rng = np.random.default_rng(100 + seed)
    N, m = 4 + seed % 3, 1 + seed % 2
    A = rng.standard_normal((N, N)) * np.logspace(0, 1, N)[None, :]
    B = rng.standard_normal((N, m))
    tau = _grid_tau(A, B)
    d = distance(A, B, quick=0)
    assert d.certified and d.method == METHOD_GU, d.reason
    assert d.lower <= tau * (1 + 1e-9) and tau <= d.upper * (1 + 1e-9)
    assert d.upper <= tau * (1 + 1e-6)  # the upper bound is the minimum, not just a bound
    q = distance(A, B)  # the short branch and bound first: whichever certifies, the bracket holds tau
    assert q.certified and q.lower <= tau * (1 + 1e-9) and tau <= q.upper * (1 + 1e-9)


def test_the_short_branch_and_bound_certifies_the_papers_arms_without_scipy_linalg():
    """The SCARA of the paper: both pairs close within :data:`QUICK` evaluations, so Gu's eigenproblem (and
    scipy.linalg, 0.15-0.2 s to import) is not needed; the brackets overlap Gu's."""
    from armrank.core.analysis.pipeline import Request, analyze_request

    t = analyze_request(Request("scara")).techniques["reference"]
    A, B, D = t.system()
    for P, Q in ((A, B), (A.T, D.T)):
        q, g = distance(P, Q), distance(P, Q, quick=0)
        assert q.certified and q.method == METHOD_BB and q.evaluations <= QUICK + 200
        assert g.certified and g.method == METHOD_GU
        assert max(q.lower, g.lower) <= min(q.upper, g.upper) * (1 + 1e-12)


def test_gu_decides_just_above_and_below_a_known_tau():
    # the double integrator with b = 0.5: tau = b sqrt(1 - b^2/4) (closed form above)
    A, B = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [0.5]])
    tau = _double_integrator_tau(0.5)
    # tau <= delta2: Gu's theorem promises a pair eta = 2 (delta1 - delta2) apart at which delta1 is a singular value
    found = gu_pairs(A, B, 1.05 * tau, 1.01 * tau)
    assert found.solvable and found.pairs
    for z1, z2 in found.pairs:
        assert z2 - z1 == pytest.approx(2 * (1.05 - 1.01) * tau, abs=1e-9)
        for z in (z1, z2):
            sv = np.linalg.svd(np.hstack([A - z * np.eye(2), B]), compute_uv=False)
            assert np.min(np.abs(sv - 1.05 * tau)) < 1e-8
    # delta1 < tau: delta1 is no singular value anywhere, so no pair, which proves tau > delta2
    none = gu_pairs(A, B, 0.99 * tau, 0.98 * tau)
    assert none.solvable and not none.pairs


@pytest.mark.parametrize("seed", range(3))
def test_gu_decision_on_random_pairs_at_their_grid_tau(seed):
    rng = np.random.default_rng(200 + seed)
    A, B = rng.standard_normal((4, 4)), rng.standard_normal((4, 1))
    tau = _grid_tau(A, B)
    assert gu_pairs(A, B, 1.1 * tau, 1.002 * tau).pairs  # tau <= delta2: pairs exist (the theorem)
    assert not gu_pairs(A, B, 0.995 * tau, 0.98 * tau).pairs  # delta1 < tau: none


def test_scalar_gu_test():
    # n = 1: sigma([a - s, b]) = sqrt(|a - s|^2 + b^2), so delta1 is a singular value on the circle |s - a|^2 = delta1^2 - b^2,
    # whose horizontal chords are at most 2 sqrt(delta1^2 - b^2) long: a pair exists exactly when eta <= that
    A, B = np.array([[1.5]]), np.array([[0.3]])
    assert gu_pairs(A, B, 0.5, 0.4).pairs  # eta = 0.2 <= 2 * 0.4
    assert not gu_pairs(A, B, 0.305, 0.1).pairs  # eta = 0.41 > 2 * sqrt(0.305^2 - 0.09) = 0.110


def test_fallback_above_the_order_limit_says_why():
    rng = np.random.default_rng(7)
    A, B = rng.standard_normal((3, 3)), rng.standard_normal((3, 1))
    d = distance(A, B, max_order=10)  # 2N^2 = 18 > 10: the branch and bound instead
    assert d.method == METHOD_BB and d.tests == 0
    g = distance(A, B)
    assert d.lower <= g.upper * (1 + 1e-9) and g.lower <= d.upper * (1 + 1e-9)
    small = distance(A, B, max_order=10, budget=50)
    assert not small.certified and "order 2N^2 = 18 > 10" in small.reason and small.lower <= g.upper


def test_pbh_margin_far_above_the_distance():
    # x1' = x2 + u, x2' = eps x1: eigenvalues +-sqrt(eps), PBH margin about sqrt(eps / 2); zeroing the
    # coupling eps (a perturbation of norm eps) disconnects x2 from u, so tau <= eps
    for eps in (1e-4, 1e-6):
        A, B = np.array([[0.0, 1.0], [eps, 0.0]]), np.array([[1.0], [0.0]])
        margin = pbh(A, B).margin
        d = distance(A, B)
        assert d.certified and d.upper <= eps * (1 + 1e-9)
        assert margin == pytest.approx(np.sqrt(eps / 2), rel=1e-3)
        assert margin / d.upper > 0.5 / np.sqrt(eps)  # 70x at eps = 1e-4, 700x at 1e-6


def test_relative_is_divided_by_the_pair_norm():
    A, B = np.array([[0.0, 1.0], [-4.0, -0.5]]), np.array([[0.0], [2.0]])
    d = distance(A, B)
    assert d.scale == pytest.approx(np.linalg.norm(np.hstack([A, B]), 2))
    assert d.relative == pytest.approx(d.upper / d.scale)
    e = distance(10 * A, 10 * B)  # scaling the pair scales tau, not the scale-free distance
    assert e.relative == pytest.approx(d.relative, rel=1e-6)


def test_rank_test_reports_the_distance_and_warns_when_near():
    from armrank.core.linear.rank import robust_test

    A, B = np.array([[0.0, 1.0], [1e-6, 0.0]]), np.array([[1.0], [0.0]])
    t = robust_test(A, B, "controllability", np.hstack([B, A @ B]))
    d = t.details.distance
    assert t.full and d.certified and d.lower <= 1e-6 <= d.upper * (1 + 1e-9)
    assert d.upper < t.details.pbh.margin / 100
    assert any("the nearest uncontrollable arm is a perturbation of norm 1e-06 away" in w for w in t.warnings)


def test_analysis_distances_bracket_a_grid_of_their_own_matrices():
    from armrank.core.analysis.pipeline import Request, analyze_request

    a = analyze_request(Request("pendubot"))
    A, B, D = a.techniques["reference"].system()
    for kind, (P, Q) in (("controllability", (A, B)), ("observability", (A.T, D.T))):
        rt = a.techniques["reference"].controllability if kind == "controllability" else a.techniques["reference"].observability
        d = rt.details.distance
        s0 = complex(*d.s)
        # a fine local grid around the reported minimiser: nothing below the lower bound, upper attained
        g = s0 + (np.linspace(-0.05, 0.05, 201)[:, None] + 1j * np.linspace(-0.05, 0.05, 201)[None, :]).ravel()
        vals = sigma_min(P, Q, g)
        assert vals.min() >= d.lower - 1e-12
        assert vals.min() <= d.upper * (1 + 1e-6) and d.upper <= rt.details.pbh.margin * (1 + 1e-9)


def test_an_arm_whose_pbh_margin_is_orders_above_its_distance():
    # the pendubot levelled to 1e-6 rad (gravity 1e-5 m/s^2 in its plane), joint velocities measured only: the
    # positions are seen only through the tiny gravity torque, a near-defective pair of slow modes (eigenvalues
    # ~ +-sqrt(g)), so PBH at the eigenvalues says ~sqrt(g) while a perturbation ~g loses observability
    from armrank.core.analysis.pipeline import Request, analyze_request

    a = analyze_request(Request("pendubot", sets={"gravity": "1e-5"}, sensed="dq1,dq2"))
    rt = a.techniques["reference"].observability
    d, margin = rt.details.distance, rt.details.pbh.margin
    assert rt.full and d.certified
    assert d.lower <= d.upper <= 1.02 * d.lower * (1 + 1e-9)
    assert margin > 100 * d.upper  # 3.5e-3 against 2.4e-5
    A, B, D = a.techniques["reference"].system()
    # and without the short branch and bound first: Gu's test cannot decide here at its numerical margins (an
    # eigenvalue of its pencil has condition ~1e17), so the fallback branch and bound certifies the same bracket
    g = distance(A.T, D.T, quick=0)
    assert g.certified and g.method in (METHOD_GU, METHOD_BB) and g.tests >= 1
    assert max(g.lower, d.lower) <= min(g.upper, d.upper) * (1 + 1e-12)
    assert np.min(sigma_min(A.T, D.T, np.linalg.eigvals(A))) == pytest.approx(margin, rel=1e-6)
    assert sigma_min(A.T, D.T, np.array([complex(*d.s)]))[0] == pytest.approx(d.upper, rel=1e-6)
    # and controllability: the acrobot with a light, short second link (72 g, 0.142 m under 2.4 kg, 0.9 m)
    b = analyze_request(Request("acrobot", sets={"links.1.mass": "2.4", "links.1.length": "0.9",
                                                 "links.2.mass": "0.072", "links.2.length": "0.14157"}))
    rc = b.techniques["reference"].controllability
    dc = rc.details.distance
    assert rc.full and dc.certified and rc.details.pbh.margin > 10 * dc.upper  # 0.117 against 0.0081


def test_a_bracket_closed_by_one_test_is_certified_despite_rounding():
    # this acrobot's bracket is upper/1.02 less a round-off allowance; comparing (1 + rel) lower with upper in
    # floating point called it uncertified once
    from armrank.core.analysis.pipeline import Request, analyze_request

    sets = {"links.1.mass": "2.4", "links.1.length": "0.9", "links.2.mass": "0.072", "links.2.length": "0.027", "gravity": "0.0981"}
    A, B, _ = analyze_request(Request("acrobot", sets=sets)).techniques["reference"].system()
    d = distance(A, B, quick=0)
    assert d.certified and d.tests == 1 and d.reason == ""


def test_sweeps_skip_the_distance():
    """Sweeps record margins only: with ``RankOptions(distance=False)`` a rank test computes no distance."""
    from armrank.core.linear.options import SWEEP, RankOptions
    from armrank.core.linear.rank import controllability_matrix, robust_test

    A = np.array([[0.0, 1.0], [-2.0, -0.3]])
    B = np.array([[0.0], [1.0]])
    M = controllability_matrix(A, B)
    assert robust_test(A, B, "controllability", M).details.distance is not None
    t = robust_test(A, B, "controllability", M, options=RankOptions(distance=False))
    assert t.details.distance is None and t.full
    assert not SWEEP.distance and SWEEP.float64_only


def _large_pair(seed: int, N: int):
    """A random pair past LARGE states: half of them a second-order arm-like pair (``[[0, I], [-W^-1 K, -c W^-1]]``)."""
    rng = np.random.default_rng(300 + seed)
    m = 1 + seed % 2
    if seed % 2:
        return rng.standard_normal((N, N)) * np.logspace(0, 1, N)[None, :], rng.standard_normal((N, m))
    n = N // 2
    K = rng.standard_normal((n, n))
    R = rng.standard_normal((n, n))
    Wi = np.linalg.inv(np.eye(n) + 0.1 * R @ R.T)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Wi @ (K @ K.T), -0.05 * Wi]])
    return A, np.vstack([np.zeros((n, m)), Wi[:, :m]])


@pytest.mark.parametrize("seed", range(4))
def test_past_large_the_alternation_finds_the_brute_force_minimum(seed):
    # past LARGE states the upper bound's local search alternates (Rayleigh quotient, inverse iteration): on
    # pairs of 14 and 16 states it finds the minimum the brute-force grid and an independent local search find
    # (or a lower one: the grid misses the narrow basin of one pair, whose bracket the branch and bound certifies),
    # and the same as the compass search used below LARGE
    from armrank.core.linear import distance as dist

    A, B = _large_pair(seed, 14 + 2 * (seed % 2))
    assert A.shape[0] > dist.LARGE
    tau = _grid_tau(A, B, k=161)
    d = distance(A, B)
    assert d.upper <= tau * (1 + 1e-6) and d.lower <= tau
    assert sigma_min(A, B, np.array([complex(*d.s)]))[0] == pytest.approx(d.upper, rel=1e-4)  # attained where it says (s to 6 digits)
    ev = np.linalg.eigvals(A)
    ev = np.where(ev.imag < 0, ev.conj(), ev)
    scale = float(np.linalg.norm(np.hstack([A, B]), 2))
    large = dist.LARGE
    try:
        dist.LARGE = 10 ** 6  # the compass search at this size
        _, compass, _ = dist._upper(A, B, ev, scale)
    finally:
        dist.LARGE = large
    assert d.upper == pytest.approx(compass, rel=1e-9)


def test_the_alternation_only_lowers_valid_upper_bounds():
    # every value _alternate returns is ||x^H [A - sI, B]|| for a unit x: at or above sigma_min at its s, and
    # at or below the value it started from
    from armrank.core.linear import distance as dist

    A, B = _large_pair(0, 20)
    s0 = np.linalg.eigvals(A)[:6]
    s0 = s0.real + 1j * np.abs(s0.imag)
    f0 = sigma_min(A, B, s0)
    s, f, _, count = dist._alternate(A, B, s0.copy(), float(np.linalg.norm(np.hstack([A, B]), 2)))
    assert count > s0.size
    assert np.all(f <= f0 * (1 + 1e-12)) and np.all(f >= sigma_min(A, B, s) * (1 - 1e-10))
    assert np.all(s.imag >= 0)


def test_one_round_left_whose_best_cell_bounds_nothing_is_not_evaluated():
    # with the budget spent, the branch and bound's one round gives lower 0 when the cell holding best_s does:
    # the shortcut returns the same bracket and reason as the round itself, with one evaluation instead of all
    from armrank.core.linear import distance as dist

    A, B = _large_pair(1, 16)
    ev = np.linalg.eigvals(A)
    ev = np.where(ev.imag < 0, ev.conj(), ev)
    scale = float(np.linalg.norm(np.hstack([A, B]), 2))
    s, upper, _ = dist._upper(A, B, ev, scale)

    def roundoff(z):
        return 4 * (A.shape[0] + B.shape[1]) * dist.EPS * (scale + abs(z))

    budget = 100
    short = dist._branch_and_bound(A, B, s, upper, budget, dist.REL, budget, scale, roundoff, "why; ")
    full = dist._branch_and_bound(A, B, s, upper, budget - 1, dist.REL, budget, scale, roundoff, "why; ")
    assert full.evaluations > budget + 10 and short.evaluations == budget + 1
    assert (short.upper, short.lower, short.certified, short.reason) == (full.upper, full.lower, full.certified, full.reason)
    assert short.lower == 0.0 and "evaluations do not close the bracket" in short.reason
