"""The fast paths of the DH analysis against the sympy computations they replace (the oracles: the old code paths).

- minors of ``J = dh/dq`` (core/nonlinear/trigpoly.py): the term count of ``expand(Matrix.det())`` and
  ``simplify_minor`` of the trigonometric-polynomial determinant, against ``expand(det)`` then ``simplify_minor``;
- ``W`` of a DH chain in a polynomial ring (lagrange._inertia_in_ring) against expand-and-reduce;
- the closed loop's acceleration and ``J(q +- e q')`` of a numeric chain, bit for bit against ``model.accel`` and
  ``ee_jacobian``.
"""

import numpy as np
import pytest
import sympy as sp

from armrank.core.arms import lagrange
from armrank.core.arms.spec import spec_from_dict
from armrank.core.nonlinear import exact_linearization as el
from armrank.core.nonlinear import trigpoly


def _dh(alphas, joints, thetas=None, a_zero=()):
    links = [{"joint": jt, "mass": 0.5, "a": 0.0 if i in a_zero else 0.1 + 0.05 * i, "alpha": al, "d": 0.05 * i,
              "theta": 0.0 if thetas is None else thetas[i], "com": [0.02, -0.01, 0.01], "inertia": [0.01, 0.012, 0.008],
              "friction": 0.03} for i, (jt, al) in enumerate(zip(joints, alphas, strict=True))]
    return spec_from_dict({"name": "dh-test", "kind": "dh", "gravity": 9.81, "links": links})


def _jacobian(spec):
    m = lagrange.derive(spec)
    return m.ee.jacobian(m.q), m.q


def _old_minor(sub):
    """The path before trigpoly: sympy's determinant expanded, its term count, simplify_minor of it."""
    full = el.expanded_det(sub)
    return len(sp.Add.make_args(full)), sp.sstr(el.simplify_minor(full))


@pytest.mark.parametrize("alphas, joints, thetas", [
    pytest.param(["pi/2", "-pi/2", 0.0], "RRR", None, marks=pytest.mark.slow),  # bench/dh3_twisted.toml's geometry (3 s)
    (["pi/2", 0.0, 0.0], "RRP", None),  # a slide: q3 enters the coefficients
    ([0.0, "pi/2", "pi"], "RRR", [0.0, "pi/2", 0.0]),  # an offset of pi/2: cos(q2 + pi/2) = -sin(q2)
])
def test_minor_equals_the_expanded_determinant(alphas, joints, thetas):
    J, q = _jacobian(_dh(alphas, joints, thetas))
    terms, value = el._general_minor(J, q)
    assert trigpoly.expanded_term_count(J, q) is not None and trigpoly.trig_det(J, q) is not None  # the fast path ran
    old_terms, old_text = _old_minor(J)
    assert terms == old_terms
    assert sp.sstr(el.simplify_minor(value())) == old_text


def test_singular_configurations_list_the_same_equations():
    """The listed minors of a 4-link chain (4 minors of 3 x 3) as the sympy path lists them."""
    spec = _dh([0.0, "pi/2", 0.0, 0.0], "RRRR", a_zero=(0,))
    m = lagrange.derive(spec)
    J = m.ee.jacobian(m.q)
    out = el._singular_minors(J, m, el.SingularConfigurations("c"))
    assert out.listed and len(out.equations) == 4
    old = []
    for cols in [(0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)]:
        terms, text = _old_minor(J[:, list(cols)])
        assert terms <= el.MAX_MINOR_TERMS
        old.append(f"{text} = 0")
    assert out.equations == old


def _random_trig_matrix(rng, m, n_q, with_slide):
    q = sp.symbols(f"q1:{n_q + 1}")
    a = sp.symbols("a1:4")
    rows = []
    for _ in range(m):
        row = []
        for _ in range(m):
            e = sp.S.Zero
            for _ in range(int(rng.integers(1, 4))):
                k = rng.integers(-2, 3, n_q)
                arg = sum(int(ki) * qi for ki, qi in zip(k, q, strict=True))
                f = (sp.sin, sp.cos, lambda _x: sp.S.One)[int(rng.integers(0, 3))]
                c = sp.Rational(int(rng.integers(-3, 4)), int(rng.integers(1, 4))) * a[int(rng.integers(0, 3))]
                if with_slide and rng.integers(0, 2):
                    c *= q[-1]
                e += c * f(arg)
            row.append(e)
        rows.append(row)
    return sp.Matrix(rows), list(q)


@pytest.mark.parametrize("seed", range(12))
def test_random_trigonometric_matrices(seed):
    """Random 2 x 2 and 3 x 3 matrices of trigonometric polynomials (integer frequencies of either sign, rational
    coefficients, sometimes a slide): the same term count and simplified determinant as sympy's."""
    rng = np.random.default_rng(seed)
    M, q = _random_trig_matrix(rng, 2 + seed % 2, 3, with_slide=seed % 3 == 0)
    old_terms, old_text = _old_minor(M)
    assert trigpoly.expanded_term_count(M, q) == old_terms
    d = trigpoly.trig_det(M, q)
    assert d is not None and sp.sstr(el.simplify_minor(d)) == old_text


def test_zero_determinant_counts_one_term():
    x, a = sp.symbols("x a")
    M = sp.Matrix([[a * sp.cos(x), a * sp.sin(x)], [2 * a * sp.cos(x), 2 * a * sp.sin(x)]])
    assert trigpoly.expanded_term_count(M, [x]) == len(sp.Add.make_args(el.expanded_det(M))) == 1
    assert trigpoly.trig_det(M, [x]) == 0


def test_entries_outside_the_ring_take_sympys_path():
    """A float, sqrt(2) (a twist of pi/4), an argument with a constant: no fast path, and _general_minor still
    returns sympy's determinant."""
    x, y, a = sp.symbols("x y a")
    base = [[a * sp.cos(x), a], [sp.sin(y), a * sp.sin(x + y)]]
    for bad in (sp.Float(0.5) * a * sp.cos(x), sp.sqrt(2) * a * sp.cos(x), a * sp.cos(x + sp.pi / 6)):
        M = sp.Matrix(base)
        M[0, 0] = bad
        assert trigpoly.trig_det(M, [x, y]) is None
        terms, value = el._general_minor(M, [x, y])
        assert (terms, sp.expand(value() - el.expanded_det(M))) == (len(sp.Add.make_args(el.expanded_det(M))), 0)
    M = sp.Matrix(base)
    M[0, 0] = sp.sqrt(2) * a * sp.cos(x)
    assert trigpoly.expanded_term_count(M, [x, y]) is None


@pytest.mark.parametrize("alphas, joints, thetas", [
    (["pi/2", "-pi/2", "pi/2"], "RRR", None),
    (["pi/2", 0.0, "-pi/2"], "RPR", [0.0, "pi/2", 0.0]),
    pytest.param(["pi/3", "pi/4", 0.0], "RRR", None, marks=pytest.mark.slow),  # sqrt(2)/2: not over QQ, the expand path (5 s)
])
def test_inertia_matrix_in_the_ring_equals_expand_and_reduce(monkeypatch, alphas, joints, thetas):
    seen = []

    def spy(bodies, cs, n):
        ring = lagrange._inertia_in_ring(bodies, cs, n)
        old = lagrange._inertia_by_expand(bodies, cs, n)
        seen.append(ring is not None)
        assert ring is None or ring == old
        return old

    monkeypatch.setattr(lagrange, "_inertia_reduced", spy)
    spec = _dh(alphas, joints, thetas)
    lagrange._dh.__wrapped__(tuple(lagrange._dh_key(lk) for lk in spec.links), True)
    assert seen == ["pi/4" not in alphas]


def _feedback_models():
    from armrank.core.arms.engine import model_for_spec

    spec = _dh(["pi/2", "-pi/2", 0.0], "RRR")
    return [model_for_spec(spec, "numeric", cache=False), model_for_spec(spec, "symbolic", cache=False)]


def test_closed_loop_acceleration_is_model_accel_bit_for_bit():
    """accel_under_feedback(q, dq, u) == model.accel(q, dq, tau(q, dq, u)) exactly, for both engines: the closed-loop
    check integrates the same right-hand side as before, so its round-off-sized errors are the same numbers."""
    rng = np.random.default_rng(7)
    for model in _feedback_models():
        tau, _h, Jq, Jdq = el.linearizing_feedback(model)
        accel = el.accel_under_feedback(el._feedback_parts(model, Jq, Jdq))
        for q, dq, u in zip(rng.uniform(-2, 2, (5, 3)), rng.uniform(-1, 1, (5, 3)), rng.uniform(-1, 1, (5, 3)), strict=True):
            assert np.array_equal(accel(q, dq, u), model.accel(q, dq, tau(q, dq, u)))


def test_numeric_tip_jacobian_and_mass_matrix_bit_for_bit():
    num = _feedback_models()[0]
    rng = np.random.default_rng(8)
    for q in rng.uniform(-2, 2, (5, 3)):
        assert np.array_equal(num.tip_jacobian(q), num.ee_jacobian(q))
        W, _X, _tip = num._dynamics(np.asarray(q, float).reshape(1, 3))
        assert np.array_equal(num.mass_matrix(q), W[0])


@pytest.mark.parametrize("joints", ["RR", "RRRRRR", "RPR", "PRRP", "RRPRR"])
@pytest.mark.parametrize("angles, zero", [("relative", "down"), ("absolute", "horizontal"), ("relative", "up")])
def test_planar_2x2_minors_in_rings_are_sympys(joints, angles, zero):
    """trigpoly.minors_2xn (every 2 x 2 minor of a planar tip's J in polynomial rings) against
    exact_linearization._minor_2x2, the product-to-sum path in sympy expressions: the same srepr, minor by minor
    (prismatic joints put several terms in a coefficient: the outer factor_terms is sympy's there)."""
    from itertools import combinations

    n = len(joints)
    d = lagrange._planar.__wrapped__(tuple(joints), "vertical", angles, zero, "relative", (0,) * n)
    J = d.ee.jacobian(d.q)
    fast = trigpoly.minors_2xn(J, d.q)
    assert fast is not None
    plain = [el._minor_2x2(J[0, a], J[0, b], J[1, a], J[1, b]) for a, b in combinations(range(n), 2)]
    assert [sp.srepr(x) for x in fast] == [sp.srepr(x) for x in plain]


def test_planar_2x2_minors_with_an_offset_take_sympys_path():
    """A link offset of pi/6 puts a constant in the arguments: minors_2xn declines, the listing is the sympy path's."""
    from itertools import combinations

    from armrank.core.model.symbolic import ArmModel

    d = lagrange._planar.__wrapped__(("R", "R", "R"), "vertical", "relative", "down", "relative", (0, sp.pi / 6, 0))
    J = d.ee.jacobian(d.q)
    assert trigpoly.minors_2xn(J, d.q) is None
    model = ArmModel.__new__(ArmModel)
    model.q = d.q
    out = el._singular_minors(J, model, el.SingularConfigurations("c"))
    plain = [el._minor_2x2(J[0, a], J[0, b], J[1, a], J[1, b]) for a, b in combinations(range(3), 2)]
    assert out.equations == [f"{sp.sstr(x)} = 0" for x in plain]
