"""The three techniques and the reference on the paper's SCARA (eq. 35) and two-link (eq. 52)."""

import numpy as np
import pytest

from armrank.core.analysis.analyze import analyze
from armrank.core.arms.presets import build_preset


def sig(x, digits=4):
    x = np.asarray(x, float)
    out = np.zeros_like(x)
    nz = x != 0
    mag = 10.0 ** (np.floor(np.log10(np.abs(x[nz]))) - digits + 1)
    out[nz] = np.round(x[nz] / mag) * mag
    return out


def assert_sig(actual, expected, digits=4):
    np.testing.assert_allclose(sig(actual, digits), sig(expected, digits), rtol=1e-9, atol=1e-12)


# Hand arithmetic from Table 2: m = 0.3, l = 0.3, lc = 0.15, J1 = 0.0208, J2 = J3 = 0.0127, J13 = J1 + J2 + J3
#   W11(0) = 0.0462 + 0.3*0.15^2 + 0.6*(0.09 + 0.09) + 2*0.3*(0.3*0.15 + 0.3*0.3) = 0.24195
#   W12(0) = 0.3*0.15^2 + 0.3*0.3^2 + 0.3*0.135 = 0.07425,  W22 = 0.0127 + 0.03375 = 0.04645,  W33 = 0.3
SCARA_W0 = np.array([[0.24195, 0.07425, 0], [0.07425, 0.04645, 0], [0, 0, 0.3]])
SCARA_WINV = np.array([[8.113, -12.97, 0], [-12.97, 42.26, 0], [0, 0, 3.333]])  # 4 significant digits
# Table 3: m2 = 0.34, lc2 = 0.1465, J12 = J1 + J2 = 0.0335: W11(0) = 0.0335 + 0.00729697, W22 = 0.0127 + 0.00729697
TWO_WINV = np.array([[24.51, 0], [0, 50.01]])


def zeros_top(Bq):
    n = Bq.shape[0]
    return np.vstack([np.zeros((n, Bq.shape[1])), Bq])


def nilpotent(n):
    return np.block([[np.zeros((n, n)), np.eye(n)], [np.zeros((n, n)), np.zeros((n, n))]])


def test_scara_inverse_of_hand_inertia():
    assert_sig(np.linalg.inv(SCARA_W0), SCARA_WINV)


def test_scara_linearization(paper):
    r = paper["scara"].techniques["linearization"]
    assert r.applicable
    np.testing.assert_array_equal(r.A0, nilpotent(3))
    assert_sig(r.B0, zeros_top(np.diag([4.133, 21.53, 3.333])))
    np.testing.assert_array_equal(r.D0, np.hstack([np.eye(3), np.zeros((3, 3))]))
    assert (r.controllability.rank, r.observability.rank) == (6, 6)
    assert r.controllability.full and r.observability.full
    assert r.controllability.matrix.shape == (6, 18)
    assert any("inertial coupling" in w for w in r.warnings)


def test_scara_linear_not_applicable(paper):
    r = paper["scara"].techniques["linear"]
    assert not r.applicable
    assert "prismatic" in r.reason and "joint 3" in r.reason
    assert r.A0 is None and r.verdict == "not applicable"


def test_scara_modified_linear_and_reference(paper):
    for tid in ("modified_linear", "reference"):
        r = paper["scara"].techniques[tid]
        np.testing.assert_array_equal(r.A0, nilpotent(3))
        assert_sig(r.B0, zeros_top(SCARA_WINV))
        assert r.controllability.rank == 6 and r.observability.rank == 6
    ml = paper["scara"].techniques["modified_linear"]
    assert any("undefined at z1 = 0" in w and "unbounded" in w for w in ml.warnings)
    # the probe: |W^-1 X H| = |W0^-1 X(0)| / r = 3.333 * 2.943 / r = 9.81 / r
    p = ml.extras.h_at_origin
    np.testing.assert_allclose(p.max_norm_per_radius[1], 9.81 / 1e-2, rtol=1e-3)


def test_two_link_all_techniques_agree(paper):
    a = paper["two-link"]
    for tid in ("linearization", "linear", "modified_linear", "reference"):
        r = a.techniques[tid]
        assert r.applicable, tid
        np.testing.assert_array_equal(r.A0, nilpotent(2))
        assert_sig(r.B0, zeros_top(TWO_WINV))
        assert r.controllability.rank == 4 and r.observability.rank == 4
    assert all(c.same_controllability and c.same_observability for c in a.comparisons)


def test_equilibrium_warnings(paper):
    s = paper["scara"]
    assert not s.point.free_equilibrium and s.point.equilibrium
    np.testing.assert_allclose(s.point.X, [0, 0, -0.3 * 9.81])
    np.testing.assert_allclose(s.point.u, [0, 0, -2.943])
    assert any("not an equilibrium at u = 0" in w and "-2.943" in w for w in s.warnings)
    t = paper["two-link"]
    np.testing.assert_allclose(t.point.u, [0, 0.34 * 9.81 * 0.1465])
    assert any("not an equilibrium at u = 0" in w for w in t.warnings)


def test_hao_origin_is_free_equilibrium():
    a = analyze(build_preset("hao", 3))
    assert a.point.free_equilibrium and not a.warnings
    ref, lin = a.techniques["reference"], a.techniques["linear"]
    # the exact rewriting of eq. (9) gravity: A21 = +W0^-1 diag(beta) (upright, unstable)
    m, l, g = 0.3, 0.3, 9.81
    beta = np.array([(m * l / 2 + l * 2 * m) * g, (m * l / 2 + l * m) * g, m * l / 2 * g])
    W0 = np.asarray(build_preset("hao", 3).numeric(build_preset("hao", 3).W.subs({s: 0 for s in build_preset("hao", 3).q})), float)
    np.testing.assert_allclose(lin.A0[3:, :3], np.linalg.solve(W0, np.diag(beta)), rtol=1e-10)
    np.testing.assert_allclose(ref.A0, lin.A0, atol=1e-10)
    # the modified technique drops gravity at the origin
    np.testing.assert_array_equal(a.techniques["modified_linear"].A0[3:, :3], np.zeros((3, 3)))


def test_under_actuated_and_sensors():
    from armrank.core.model.io import IO

    m = build_preset("hao", 2)
    a = analyze(m, io=IO([0], ["q1"]))
    ref = a.techniques["reference"]
    assert ref.B0.shape == (4, 1) and ref.D0.shape == (1, 4)
    assert ref.controllability.full  # the upright double pendulum driven at joint 1 is controllable
    ml = a.techniques["modified_linear"]
    # without gravity the modified technique sees a double integrator driven through W^-1 e1 only
    assert not ml.controllability.full
    assert any("disagrees with the reference" in w for w in a.warnings)


@pytest.mark.parametrize("name", ["scara", "two-link"])
def test_reference_matches_finite_differences(name):
    m = build_preset(name)
    rng = np.random.default_rng(1)
    q0 = rng.uniform(-1, 1, m.n)
    from armrank.core.linear.reference import reference
    from armrank.core.model.io import IO
    from armrank.core.operating.point import operating_point

    io = IO.default(m.n)
    op = operating_point(m, q0, io)
    r = reference(m, op, io)

    def f(z, u):
        return np.concatenate([z[m.n:], m.accel(z[: m.n], z[m.n:], u)])

    z0 = np.concatenate([q0, np.zeros(m.n)])
    h = 1e-6
    A = np.column_stack([(f(z0 + h * e, op.u) - f(z0 - h * e, op.u)) / (2 * h) for e in np.eye(2 * m.n)])
    B = np.column_stack([(f(z0, op.u + h * e) - f(z0, op.u - h * e)) / (2 * h) for e in np.eye(m.n)])
    np.testing.assert_allclose(r.A0, A, atol=1e-6)
    np.testing.assert_allclose(r.B0, B, atol=1e-6)
