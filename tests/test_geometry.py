"""Dynamics from geometry against independent oracles: sympy.physics.mechanics, hand derivations,
the paper's eq. (9), Lee's eqs. (32)-(34), and central finite differences of the nonlinear model."""

import time

import numpy as np
import pytest
import sympy as sp

from armrank.core.arms.lagrange import derive
from armrank.core.arms.spec import spec_from_dict

RNG = np.random.default_rng(7)


def planar(joints, plane="vertical", angles="relative", zero="horizontal", friction_model="relative", **kw):
    links = []
    for _i, j in enumerate(joints):
        L = float(RNG.uniform(0.2, 0.6))
        links.append({"joint": j, "mass": float(RNG.uniform(0.2, 1.5)), "length": L, "com": float(RNG.uniform(0.1, 0.9)) * L,
                      "inertia": float(RNG.uniform(0.001, 0.05)), "friction": float(RNG.uniform(0.0, 0.2))})
    return spec_from_dict({"kind": "planar", "plane": plane, "angles": angles, "zero": zero,
                           "friction_model": friction_model, "links": links, **kw})


def mechanics_oracle(spec):
    """W and the non-inertial terms V dq + X of a planar chain, by sympy.physics.mechanics.LagrangesMethod.

    Built from frames and points only (no code shared with armrank's derivation)."""
    from sympy.physics import mechanics as me

    n = spec.n
    q = me.dynamicsymbols(f"q1:{n + 1}")
    qd = [me.dynamicsymbols(f"q{i}", 1) for i in range(1, n + 1)]
    N = me.ReferenceFrame("N")
    z0 = {"horizontal": 0, "down": -sp.pi / 2, "up": sp.pi / 2}[spec.zero]
    base = N.orientnew("B", "Axis", [z0, N.z])
    O = me.Point("O")
    O.set_vel(N, 0)
    prev_frame, joint = base, O
    bodies = []
    g = spec.gravity
    for i, lk in enumerate(spec.links):
        if lk.joint == "R":
            frame = (base if spec.angles == "absolute" else prev_frame).orientnew(f"L{i}", "Axis", [q[i], N.z])
            reach, to_com = lk.length, lk.com
        else:
            frame = prev_frame.orientnew(f"L{i}", "Axis", [0, N.z])
            reach, to_com = q[i] + lk.length, q[i] + lk.com
        C = joint.locatenew(f"C{i}", to_com * frame.x)
        C.v2pt_theory(joint, N, frame) if lk.joint == "R" else C.set_vel(N, C.pos_from(O).dt(N))
        nxt = joint.locatenew(f"J{i + 1}", reach * frame.x)
        nxt.set_vel(N, nxt.pos_from(O).dt(N))
        C.set_vel(N, C.pos_from(O).dt(N))
        body = me.RigidBody(f"b{i}", C, frame, lk.mass, (me.inertia(frame, 0, 0, lk.inertia), C))
        if spec.plane == "vertical":
            body.potential_energy = lk.mass * g * C.pos_from(O).dot(N.y)
        bodies.append(body)
        prev_frame, joint = frame, nxt
    L = me.Lagrangian(N, *bodies)
    lm = me.LagrangesMethod(L, q, frame=N)
    lm.form_lagranges_equations()
    M = lm.mass_matrix
    h = -lm.forcing  # = V(q, dq) dq + X(q)
    qs, dqs = sp.symbols(f"s1:{n + 1}"), sp.symbols(f"v1:{n + 1}")
    sub = dict(zip(qd, dqs, strict=True))
    sub2 = dict(zip(q, qs, strict=True))
    M = M.xreplace(sub).xreplace(sub2)
    h = h.xreplace(sub).xreplace(sub2)
    return sp.lambdify([qs, dqs], M, "numpy"), sp.lambdify([qs, dqs], h, "numpy")


def model_terms(model):
    """Numeric W(q) and V(q, dq) dq + X(q) of an armrank model (parameters substituted)."""
    W = sp.lambdify([model.q, model.dq], model.numeric(model.W), "numpy")
    h = sp.lambdify([model.q, model.dq], model.numeric(model.V * sp.Matrix(model.dq) + model.X), "numpy")
    return W, h


def check_against_mechanics(spec, samples=4):
    model = derive(spec)
    Wm, hm = model_terms(model)
    Wo, ho = mechanics_oracle(spec)
    for _ in range(samples):
        q = RNG.uniform(-2, 2, spec.n)
        dq = RNG.uniform(-2, 2, spec.n)
        np.testing.assert_allclose(np.array(Wm(q, dq), float), np.array(Wo(q, dq), float), rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(np.array(hm(q, dq), float).ravel(), np.array(ho(q, dq), float).ravel(), rtol=1e-10, atol=1e-12)


FAST_CASES = [
    ("R", "vertical", "relative", "horizontal"),
    ("P", "vertical", "relative", "down"),
    ("RP", "vertical", "relative", "down"),
    ("PR", "horizontal", "relative", "horizontal"),
    ("RR", "vertical", "absolute", "up"),
    ("RR", "horizontal", "relative", "down"),
]
SLOW_CASES = [
    ("RPR", "vertical", "relative", "down"),
    ("RRP", "horizontal", "absolute", "horizontal"),
    ("RRR", "vertical", "absolute", "horizontal"),
    ("RPRP", "vertical", "relative", "up"),
    ("RRRR", "horizontal", "relative", "down"),
    ("PRRR", "vertical", "absolute", "down"),
]


@pytest.mark.parametrize("joints, plane, angles, zero", FAST_CASES)
def test_planar_against_lagranges_method(joints, plane, angles, zero):
    check_against_mechanics(planar(joints, plane, angles, zero))


@pytest.mark.slow
@pytest.mark.parametrize("joints, plane, angles, zero", SLOW_CASES)
def test_planar_against_lagranges_method_3_4_links(joints, plane, angles, zero):
    check_against_mechanics(planar(joints, plane, angles, zero), samples=3)


def test_horizontal_plane_has_no_gravity_and_vertical_does():
    assert sp.zeros(3, 1) == derive(planar("RPR", plane="horizontal")).X
    m = derive(planar("RPR", plane="vertical"))
    assert all(e != 0 for e in m.X)
    assert sp.Symbol("g", nonnegative=True) in m.params


def test_coriolis_skew_symmetry():
    """dW/dt - 2V is skew-symmetric (V from Christoffel symbols), mixed R/P joints."""
    m = derive(planar("RPRR", angles="absolute"))
    Wdot = sp.zeros(4, 4)
    for _k, (qk, dqk) in enumerate(zip(m.q, m.dq, strict=True)):
        Wdot += m.W.diff(qk) * dqk
    N = Wdot - 2 * m.V
    S = (N + N.T).applyfunc(sp.expand)
    assert sp.zeros(4, 4) == S
    assert any(sp.expand(N[i, j]) != 0 for i in range(4) for j in range(4))  # not trivially zero


def test_legible_two_link_entries():
    m = derive(spec_from_dict({"kind": "planar", "zero": "down",
                               "links": [{"joint": "R", "mass": 1, "length": 1}, {"joint": "R", "mass": 1, "length": 1}]}))
    q1, q2 = m.q
    s = {x.name: x for x in m.params}
    assert sp.expand(m.W[0, 1] - (s["I2"] + s["lc2"] ** 2 * s["m2"] + s["l1"] * s["lc2"] * s["m2"] * sp.cos(q2))) == 0
    assert sp.expand(m.X[1] - s["g"] * s["lc2"] * s["m2"] * sp.sin(q1 + q2)) == 0
    assert sp.count_ops(m.W[0, 0]) < 25


def test_hao_equals_derived_absolute_chain_from_upright():
    """Eq. (9) (the verbatim `hao`) is a planar chain in absolute angles from upright with lc = l/2."""
    from armrank.core.arms.paper_models import hao

    n = 3
    h = hao(n)
    d = derive(spec_from_dict({"kind": "planar", "angles": "absolute", "zero": "up",
                               "links": [{"joint": "R", "mass": 0.3, "length": 0.3} for _ in range(n)]}))
    hs = {x.name: x for x in h.params}
    ds = {x.name: x for x in d.params}
    sub = {ds["g"]: hs["g"]}
    for i in range(1, n + 1):
        sub.update({ds[f"m{i}"]: hs[f"m{i}"], ds[f"l{i}"]: hs[f"l{i}"], ds[f"lc{i}"]: hs[f"l{i}"] / 2, ds[f"I{i}"]: hs[f"J{i}"]})
    for name in ("W", "V", "X"):
        diff = (getattr(d, name).xreplace(sub) - getattr(h, name)).applyfunc(lambda e: sp.expand(sp.expand_trig(e)))
        assert diff == sp.zeros(*diff.shape), name
    # angles counter-clockwise from upright: the tip's x is hao's x mirrored (hao takes x = sum l sin q)
    ee = (d.ee.xreplace(sub) - sp.diag(-1, 1) * h.ee).applyfunc(sp.expand)
    assert ee == sp.zeros(2, 1)


def test_lee_friction_matrix_eq_32_34():
    from armrank.core.arms.arm_specs import lee_3link_spec

    m = derive(lee_3link_spec())
    k1, k2, k3 = (next(s for s in m.params if s.name == f"b{i}") for i in (1, 2, 3))
    lee = sp.Matrix([[k1 + k2, -k2, 0], [-k2, k2 + k3, -k3], [0, -k3, k3]])
    assert (m.friction - lee).applyfunc(sp.expand) == sp.zeros(3, 3)


def test_absolute_friction_in_relative_angles():
    m = derive(planar("RRR", friction_model="absolute"))
    b = [next(s for s in m.params if s.name == f"b{i}") for i in (1, 2, 3)]
    T = sp.Matrix([[1, 0, 0], [1, 1, 0], [1, 1, 1]])  # link rates from relative joint rates
    assert (m.friction - T.T * sp.diag(*b) * T).applyfunc(sp.expand) == sp.zeros(3, 3)
    m2 = derive(planar("RPR"))  # relative model, relative angles: one rate per joint
    assert m2.friction.is_diagonal()


def test_derivation_time_4_links():
    from armrank.core.arms import lagrange as geometry

    geometry._planar.cache_clear()
    t = time.perf_counter()
    derive(planar("RRRR"))
    assert time.perf_counter() - t < 5.0


# ----------------------------------------------------------------------------- SCARA


def spong_scara(q, p):
    """Hand derivation of the R-R-P SCARA (Spong, Hutchinson & Vidyasagar, SCARA example):
    W = [[a + b + 2c cos q2, b + c cos q2, 0], [b + c cos q2, b, 0], [0, 0, m3]],
    a = I1 + m1 lc1^2 + (m2 + m3) l1^2, b = I2 + I3 + m2 lc2^2 + m3 l2^2, c = l1 (m2 lc2 + m3 l2);
    Coriolis h = [-c s2 (2 dq1 dq2 + dq2^2), c s2 dq1^2, 0], gravity [0, 0, -m3 g] (d3 pointing down)."""
    m1, m2, m3, l1, l2, lc1, lc2, I1, I2, I3, g = p
    a = I1 + m1 * lc1**2 + (m2 + m3) * l1**2
    b = I2 + I3 + m2 * lc2**2 + m3 * l2**2
    c = l1 * (m2 * lc2 + m3 * l2)
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    W = np.array([[a + b + 2 * c * c2, b + c * c2, 0], [b + c * c2, b, 0], [0, 0, m3]])
    return W, c, s2, np.array([0, 0, -m3 * g])


def test_scara_dh_against_hand_derivation():
    from armrank.core.arms.targets import load_model

    m = load_model("scara-dh")
    p = (0.3, 0.3, 0.3, 0.3, 0.3, 0.15, 0.15, 0.0208, 0.0127, 0.0127, 9.81)
    Wf = sp.lambdify([m.q], m.numeric(m.W), "numpy")
    hf = sp.lambdify([m.q, m.dq], m.numeric(m.V * sp.Matrix(m.dq)), "numpy")
    Xf = sp.lambdify([m.q], m.numeric(m.X), "numpy")
    for _ in range(4):
        q = RNG.uniform(-2, 2, 3)
        dq = RNG.uniform(-2, 2, 3)
        W, c, s2, X = spong_scara(q, p)
        h = np.array([-c * s2 * (2 * dq[0] * dq[1] + dq[1] ** 2), c * s2 * dq[0] ** 2, 0])
        np.testing.assert_allclose(np.array(Wf(q), float), W, atol=1e-12)
        np.testing.assert_allclose(np.array(hf(q, dq), float).ravel(), h, atol=1e-12)
        np.testing.assert_allclose(np.array(Xf(q), float).ravel(), X, atol=1e-12)


def test_scara_dh_versus_printed_eq35():
    """What separates the derived SCARA from the printed one (eq. 35), entry by entry."""
    from armrank.core.arms.targets import load_model

    d, pr = load_model("scara-dh"), load_model("scara")
    q = np.array([0.4, -1.1, 0.05])
    Wd, Wp = d.eval(q).W, pr.eval(q).W
    m2, l2, lc2, J2, J3 = 0.3, 0.3, 0.15, 0.0127, 0.0127
    expected = np.array([[m2 * (lc2**2 - l2**2), J2 + J3, 0], [J2 + J3, J2, 0], [0, 0, 0]])
    np.testing.assert_allclose(Wd - Wp, expected, atol=1e-12)
    dq = np.array([0.7, -0.3, 0.2])
    hd = d.accel(q, dq, np.zeros(3)) * 0  # only the structure below matters
    Vd = np.array(sp.lambdify([d.q, d.dq], d.numeric(d.V * sp.Matrix(d.dq)))(q, dq), float).ravel()
    Vp = np.array(sp.lambdify([pr.q, pr.dq], pr.numeric(pr.V * sp.Matrix(pr.dq)))(q, dq), float).ravel()
    c = 0.3 * (0.3 * 0.15 + 0.3 * 0.3)
    np.testing.assert_allclose(Vd - Vp, [0, -c * np.sin(q[1]) * dq[0] ** 2, 0], atol=1e-12)
    np.testing.assert_allclose(d.eval(q).X, pr.eval(q).X, atol=1e-12)
    assert not hd.any()


# ----------------------------------------------------------------------------- finite differences


def fd_linearization(model, q0, u0, act, h=1e-6):
    """Central differences of z' = f(z, u) = [dq; W^-1 (u - V dq - F dq - X)] at (q0, 0, u0)."""
    n = model.n

    def f(z, u):
        return np.concatenate([z[n:], model.accel(z[:n], z[n:], u)])

    z0 = np.concatenate([q0, np.zeros(n)])
    A = np.zeros((2 * n, 2 * n))
    for k in range(2 * n):
        e = np.zeros(2 * n)
        e[k] = h
        A[:, k] = (f(z0 + e, u0) - f(z0 - e, u0)) / (2 * h)
    B = np.zeros((2 * n, len(act)))
    for c, j in enumerate(act):
        e = np.zeros(n)
        e[j] = h
        B[:, c] = (f(z0, u0 + e) - f(z0, u0 - e)) / (2 * h)
    return A, B


REF_CASES = [
    ("scara", None, None, "q=0.3,-0.8,0.1"),
    ("two-link", None, None, "q=0.5,1.2"),
    ("hao", None, None, "q=0.2,-0.4,0.9"),
    ("planar-chain", None, None, "q=0.3,-0.5,1.1"),
    ("scara-dh", None, None, "q=0.3,-0.8,0.1"),
    ("lee-3link", "1", None, "q=0.4,1.0,-0.6"),
    ("pendubot", None, None, "q=0.6,-0.2"),
    ("acrobot", None, None, "q=pi/3,0.4"),
    ("core/examples/planar_rrp.toml", None, None, "q=0.3,-0.7,0.05"),
]


@pytest.mark.parametrize("target, actuated, sensed, at", REF_CASES)
def test_reference_against_finite_differences(target, actuated, sensed, at):
    from armrank.core.analysis.pipeline import build_analysis

    a = build_analysis(target, actuated=actuated, sensed=sensed, at=at)
    ref = a.techniques["reference"]
    A, B = fd_linearization(a.model, a.point.q, a.point.u, a.io.actuated)
    scale = max(1.0, np.abs(ref.A0).max())
    np.testing.assert_allclose(ref.A0, A, atol=2e-6 * scale)
    np.testing.assert_allclose(ref.B0, B, atol=2e-6 * max(1.0, np.abs(ref.B0).max()))
    n = a.model.n
    # a non-trivial point: gravity stiffness present, or (SCARA: constant X) the inertial coupling of W^-1(q0)
    assert np.abs(ref.A0[n:, :n]).max() > 0.1 or np.abs(np.triu(ref.B0[n:, :], 1)).max() > 0.1


def test_sensed_ee_is_jacobian_of_the_tip():
    from armrank.core.analysis.pipeline import build_analysis

    a = build_analysis("planar-chain", sensed="ee", at="q=0.3,-0.5,1.1")
    D0 = a.techniques["reference"].D0
    m = a.model
    tip = sp.lambdify([m.q], m.numeric(m.ee), "numpy")
    q0, h = a.point.q, 1e-6
    J = np.column_stack([(np.array(tip(q0 + h * e), float) - np.array(tip(q0 - h * e), float)).ravel() / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(D0, np.hstack([J, np.zeros((2, 3))]), atol=1e-8)
    assert a.techniques["reference"].observability.rank == 6


@pytest.mark.parametrize("joints", ["RRRRR", "RPRP", "PRRP", "RRRRRRR"])
@pytest.mark.parametrize("angles", ["relative", "absolute"])
def test_christoffel_sums_in_the_ring_print_as_sympys(joints, angles, monkeypatch):
    """christoffel_V's sums in QQ[parameters, q, dq] (lagrange._christoffel_in_ring) give the very expressions of
    the sympy path (expand per trigonometric group): the same srepr, entry by entry."""
    from armrank.core.arms import lagrange

    n = len(joints)
    d = lagrange._planar.__wrapped__(tuple(joints), "vertical", angles, "down", "relative", (0,) * n)
    ring = lagrange.christoffel_V(d.W, d.q, d.dq)
    monkeypatch.setattr(lagrange, "_in_ring", lambda *a: None)
    plain = lagrange.christoffel_V(d.W, d.q, d.dq)
    assert [sp.srepr(a) for a in ring] == [sp.srepr(b) for b in plain]
    assert [sp.srepr(a) for a in d.V] == [sp.srepr(b) for b in plain]  # the derivation's V, from W's sums in the ring
    assert lagrange._in_ring([[[(sp.S.One, sp.Float(0.5) * d.q[0])]]], d.q, d.dq) is None  # a float: sympy's path


def test_factored_is_sympys_factor_terms():
    """lagrange.factored (factor_terms' steps on a ring polynomial's coefficients) against sympy.factor_terms: every
    coefficient of the planar chains' W, V, X and random polynomials with rational coefficients, by srepr."""
    import random

    from sympy.polys.domains import QQ
    from sympy.polys.rings import PolyRing

    from armrank.core.arms import lagrange

    def same(e, gens):
        e = sp.expand(e)
        if e != 0:
            p = PolyRing(gens, QQ).from_expr(e)
            assert sp.srepr(lagrange.factored(p)) == sp.srepr(sp.factor_terms(e)), e

    for joints in ("RRRR", "RPRP", "PRR"):
        d = lagrange._planar.__wrapped__(tuple(joints), "vertical", "relative", "down", "relative", (0,) * len(joints))
        gens = sorted(set().union(*(x.free_symbols for x in [*d.W, *d.V, *d.X])), key=sp.default_sort_key)
        for x in [*d.W, *d.V, *d.X]:
            for _, c in lagrange.trig_pairs(x):
                same(c, gens)
    rng = random.Random(1)
    xs = list(sp.symbols("a b c d"))
    for _ in range(300):
        e = sum(sp.Rational(rng.randint(-9, 9), rng.choice([1, 1, 2, 3, 4, 6])) * xs[0] ** rng.randint(0, 2)
                * xs[1] ** rng.randint(0, 3) * xs[2] ** rng.randint(0, 1) * xs[3] ** rng.randint(0, 2) for _ in range(rng.randint(1, 5)))
        same(e, xs)
        same(-e / 7, xs)


def test_the_planar_derivation_is_the_same_expressions_as_sympys_own_arithmetic(monkeypatch):
    """W and V summed in the polynomial ring (lagrange._ring_of, _in_ring) print as sympy's expand/factor_terms path."""
    from armrank.core.arms import lagrange

    for joints in ("RRRRR", "RPRP"):
        fast = lagrange._planar.__wrapped__(tuple(joints), "vertical", "absolute", "down", "relative", (0,) * len(joints))
        with monkeypatch.context() as m:
            m.setattr(lagrange, "_ring_of", lambda *a, **k: None)
            m.setattr(lagrange, "_in_ring", lambda *a, **k: None)
            plain = lagrange._planar.__wrapped__(tuple(joints), "vertical", "absolute", "down", "relative", (0,) * len(joints))
        for a, b in ((fast.W, plain.W), (fast.V, plain.V), (fast.X, plain.X)):
            assert [sp.srepr(x) for x in a] == [sp.srepr(y) for y in b]


@pytest.mark.parametrize("joints", ["R", "PR", "RPR", "PRRP", "RRRRRR"])
@pytest.mark.parametrize("angles, zero, offset", [("relative", "down", 0), ("absolute", "horizontal", 0),
                                                  ("relative", "up", sp.pi / 6), ("absolute", "down", sp.pi / 3)])
def test_gravity_in_the_ring_prints_as_tidy(joints, angles, zero, offset, monkeypatch):
    """X = dP/dq with each trigonometric factor's coefficient summed in QQ[g, m, l, lc, q] (lagrange._gravity_in_ring)
    gives the very expressions of ``tidy`` on sympy's sums: the same srepr, entry by entry (slides in the
    coefficients, offsets in the arguments, the three zero references)."""
    from armrank.core.arms import lagrange

    offsets = (offset,) + (0,) * (len(joints) - 1)
    calls = []
    ring = lagrange._gravity_in_ring
    def spy(*a):
        out = ring(*a)
        calls.append(out is not None)
        return out

    monkeypatch.setattr(lagrange, "_gravity_in_ring", spy)
    fast = lagrange._planar.__wrapped__(tuple(joints), "vertical", angles, zero, "relative", offsets).X
    monkeypatch.setattr(lagrange, "_gravity_in_ring", lambda *a: None)
    plain = lagrange._planar.__wrapped__(tuple(joints), "vertical", angles, zero, "relative", offsets).X
    # the ring path ran; it may decline only a first slide at an offset (its direction's sine: sqrt(3)/2 at pi/6 up)
    assert len(calls) == 1 and (calls[0] or (joints[0] == "P" and offset != 0))
    assert [sp.srepr(a) for a in fast] == [sp.srepr(b) for b in plain]


def test_trig_derivative_by_the_chain_rule_is_sympys_diff():
    """derivative.trig_linear (cos(a) a' or -sin(a) a' for a linear argument) builds the expression sympy.diff
    builds, by srepr: random integer frequencies, constant offsets (pi/6, -pi/4, 1/2), every variable."""
    import random

    from armrank.core.model.derivative import trig_linear

    rng = random.Random(7)
    q = sp.symbols("z1_1:5", real=True)
    checked = 0
    for _ in range(60):
        a = sum(rng.choice([-2, -1, 0, 1, 2]) * x for x in q) + rng.choice([0, sp.pi / 6, -sp.pi / 4, sp.Rational(1, 2)])
        for f in (sp.sin, sp.cos):
            t = f(a).as_independent(sp.sin, sp.cos, as_Add=False)[1]
            if isinstance(t, (sp.sin, sp.cos)):
                for x in q:
                    assert sp.srepr(trig_linear(t, x)) == sp.srepr(sp.diff(t, x))
                    checked += 1
    assert checked > 400
    assert trig_linear(sp.sin(q[0] ** 2), q[0]) is None  # not linear: the caller differentiates


@pytest.mark.parametrize("target, n", [("planar-chain", 6), ("hao", 3), ("scara", None), ("lee-3link", None),
                                       ("core/examples/planar_rrp.toml", None), ("bench/dh3_twisted.toml", None)])
def test_derivative_builds_sympys_jacobian(target, n):
    """derivative.jacobian (the sum and product rules, Leibniz's form, as sympy.diff applies them) against
    Matrix.jacobian on X, W, V and the tip of derived, verbatim and DH models: the same srepr, entry by entry."""
    from armrank.core.arms.targets import resolve
    from armrank.core.model.derivative import jacobian

    m, *_ = resolve(target, n=n, engine="symbolic")
    for M in (m.X, sp.Matrix(list(m.W)), sp.Matrix(list(m.V))) + ((m.ee,) if m.ee is not None else ()):
        assert [sp.srepr(x) for x in jacobian(M, m.q)] == [sp.srepr(y) for y in M.jacobian(m.q)]
