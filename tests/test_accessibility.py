"""Nonlinear accessibility (Lie algebra rank condition) and the observability rank condition."""

import math

import numpy as np
import pytest
from conftest import hao_model

from armrank.core.analysis.analyze import analyze
from armrank.core.model.io import IO
from armrank.core.nonlinear.accessibility import JetSpace, accessibility, jet_brackets_at, symbolic_brackets_at, taylor_jet
from armrank.core.operating.point import operating_point


def ranks(part):
    return [d.rank for d in part.rank_per_depth]


def setup(n, g, actuated, sensed, q):
    m = hao_model(n, g=g)
    io = IO(actuated, sensed)
    return m, io, operating_point(m, np.array(q, float), io)


def test_taylor_jet_of_an_expression_matches_its_derivatives():
    import sympy as sp

    x, y = sp.symbols("x y")
    e = sp.cos(y - x) * 3 + x**2 * sp.sin(y) + sp.exp(x) / (2 + y)
    sp_ = JetSpace(2, 3)
    z0 = {x: sp.Float(0.3), y: sp.Float(-0.7)}
    jet = taylor_jet(e, [x, y], z0, sp_)
    for i, (a, b) in enumerate(sp_.mons):
        want = float(sp.diff(e, x, a, y, b).subs(z0) if a + b else e.subs(z0)) / (math.factorial(a) * math.factorial(b))
        assert jet[i] == pytest.approx(want, rel=1e-12, abs=1e-12), (a, b)


def test_jets_match_symbolic_brackets_with_the_explicit_inverse():
    """Independent oracle: sympy brackets of f and g built with the symbolic W^-1 (n = 2, depth 3)."""
    m, io, p = setup(2, 9.81, [0], ["q1"], [0.4, -0.3])
    sym = symbolic_brackets_at(m, p, io, 3)
    jet = jet_brackets_at(m, p, io, 3)
    for ls, lj in zip(sym, jet, strict=True):
        assert len(ls) == len(lj)
        for a, b in zip(ls, lj, strict=True):
            np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(a).max()))
    assert max(np.abs(v).max() for v in sym[2]) > 1.0  # depth 3 is not trivially zero


def test_horizontal_two_link_joint1_driven_is_accessible_though_every_linearization_is_not():
    m, io, p = setup(2, 0.0, [0], ["q1"], [0.0, 1.0])  # horizontal plane: every q is an equilibrium
    a = analyze(m, p, io)
    for tid in ("linearization", "linear", "modified_linear", "reference"):
        c = a.techniques[tid].controllability
        assert not c.full and c.rank == 2 and c.method == "staircase", tid
    # A0 is the double integrator (no gravity, Coriolis quadratic): the passive joint's modes at 0 are lost
    np.testing.assert_array_equal(a.techniques["reference"].A0[2:, :], np.zeros((2, 4)))
    r = accessibility(m, p, io, depth=4)
    c = r.controllability
    assert ranks(c) == [1, 2, 3, 4] and c.full and c.full_at_depth == 4 and c.verdict == "accessible"
    assert r.jet_check < 1e-12
    o = r.observability
    assert ranks(o) == [1, 2, 3, 4] and o.full


def test_horizontal_two_link_straight_needs_depth_six():
    m, io, p = setup(2, 0.0, [0], ["q1"], [0.0, 0.0])
    r = accessibility(m, p, io, depth=6)
    assert ranks(r.controllability) == [1, 2, 2, 2, 3, 4]
    assert r.controllability.full_at_depth == 6
    short = accessibility(m, p, io, depth=4).controllability
    assert not short.full and short.not_computed is None and short.verdict == "not shown accessible"


def test_pendubot_upright():
    """Joint 1 driven, both links up (the unstable equilibrium of eq. 9): linearization and LARC agree."""
    m, io, p = setup(2, 9.81, [0], ["q1"], [0.0, 0.0])
    assert p.free_equilibrium
    a = analyze(m, p, io)
    ref = a.techniques["reference"]
    assert ref.controllability.full and ref.controllability.details.pbh.full
    assert ref.observability.full
    r = accessibility(m, p, io, depth=4)
    assert ranks(r.controllability) == [1, 2, 3, 4]
    assert r.controllability.full and r.observability.full


@pytest.mark.parametrize("n", [2, 4, 8, 12, pytest.param(20, marks=pytest.mark.slow)])
def test_fully_actuated_chain_full_at_depth_two_for_any_n(n):
    m, io, p = setup(n, -9.81, list(range(n)), ["q1"], [0.0] * n)
    r = accessibility(m, p, io, depth=4)
    c = r.controllability
    assert ranks(c) == [n, 2 * n] and c.full_at_depth == 2 and "full rank" in c.stopped


def test_depth_beyond_the_jet_cap_is_reported_not_computed():
    m, io, p = setup(12, -9.81, [0], ["q1"], [0.0] * 12)
    r = accessibility(m, p, io, depth=4)
    c, o = r.controllability, r.observability
    assert ranks(c) == [1, 2, 3] and not c.full
    assert "depths 4..4 not computed" in c.not_computed and "2925 coefficients" in c.not_computed
    assert ranks(o) == [1, 2] and "depths 3..4 not computed" in o.not_computed
