"""Certified verdicts (issue 18) against exact ranks: arms that are exactly uncontrollable or
unobservable for a physical reason, each checked against the rank of the Kalman matrices built in
exact arithmetic (sympy Rationals for the typed decimals, exact trigonometric values of the point)."""

from __future__ import annotations

import json

import mpmath
import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from armrank.core.arms.lagrange import derive
from armrank.core.arms.spec import spec_from_dict
from armrank.core.linear import certify, rank
from armrank.core.linear.reference import reference
from armrank.core.model.io import IO
from armrank.core.operating.point import parse_at

CERTAIN = {"float64 staircase", "confirmed at 50 digits", "decided at 50 digits"}


# -- the exact oracle ------------------------------------------------------------------------

def exact_ranks(model, q_exact: list[sp.Expr], io: IO, S: sp.Matrix | None = None) -> tuple[int, int]:
    """Exact ranks of the Kalman matrices (eqs. 6-7) of the reference linearization at an
    equilibrium held by the motors: ``A0 = [[0, I], [-W^-1 dX/dq, -W^-1 (V(q, 0) + F)]]``,
    ``B0 = [0; W^-1 S]`` with the parameters as exact decimals, computed in the number field of the
    point's trigonometric values (rationals, or rationals with square roots), so without rounding."""
    from sympy.polys.constructor import construct_domain
    from sympy.polys.matrices import DomainMatrix

    n = model.n
    subs = {s: sp.Rational(repr(float(v))) for s, v in model.params.items()}
    at = dict(zip(model.q, q_exact, strict=True))
    ev = lambda e: sp.Matrix(e).xreplace(subs).xreplace(at).applyfunc(sp.expand_trig).applyfunc(sp.radsimp)  # noqa: E731
    W, X, dX = ev(model.W), ev(model.X), ev(model.X.jacobian(model.q))
    VF = ev(model.V.xreplace({s: 0 for s in model.dq})) + model.friction_matrix.xreplace(subs)
    passive = [j for j in range(n) if j not in io.actuated]
    assert all(sp.simplify(X[j]) == 0 for j in passive), "the oracle needs an equilibrium held by the motors"
    if S is None:
        S = sp.Matrix(io.selection(n).astype(int))
    rows = []
    for s in io.sensed:
        e = [0] * (2 * n)
        e[(n if s.startswith("dq") else 0) + int(s.lstrip("dq")) - 1] = 1
        rows.append(e)
    D = sp.Matrix(rows)
    K = construct_domain([e for M in (W, dX, VF, S) for e in M] + [sp.S.Half], extension=True)[0].get_field()
    dm = lambda M: DomainMatrix([[K.from_sympy(e) for e in M.row(i)] for i in range(M.rows)], M.shape, K)  # noqa: E731
    Winv = dm(W).inv()
    Z, I = DomainMatrix.zeros((n, n), K), DomainMatrix.eye(n, K)
    A = DomainMatrix.vstack(Z.hstack(I), (-(Winv * dm(dX))).hstack(-(Winv * dm(VF))))
    B = DomainMatrix.zeros((n, S.shape[1]), K).vstack(Winv * dm(S))
    return _krylov(A, B).rank(), _krylov(A.transpose(), dm(D).transpose()).rank()


def _krylov(A, B):
    """``[B AB ... A^(N-1) B]``."""
    blocks = [B]
    for _ in range(A.shape[0] - 1):
        blocks.append(A * blocks[-1])
    return blocks[0].hstack(*blocks[1:])


# -- the family of arms --------------------------------------------------------------------------

def planar(links, **kw) -> dict:
    d = {"kind": "planar", "plane": "vertical", "gravity": 9.81, "angles": "relative", "zero": "down",
         "friction_model": "relative", "links": links}
    d.update(kw)
    return d


def link(joint="R", mass=0.4, length=0.5, com=None, inertia=0.02, friction=0.0, **kw) -> dict:
    d = {"joint": joint, "mass": mass, "length": length, "inertia": inertia, "friction": friction, **kw}
    for k, v in (("com", com), ("inertia", inertia)):  # None: the spec's default (length / 2, m l^2 / 12)
        if v is None:
            d.pop(k, None)
        else:
            d[k] = v
    return d


FLAT2 = planar([link(mass=0.446, length=0.655, inertia=0.0596, friction=0.298),
                link(mass=0.261, length=0.12, com=0.05, inertia=None, friction=0.093)], friction_model="absolute")

# name, spec, point as typed, exact point, actuated, sensed, (controllable dim, observable dim) by physics
FAMILY = [
    # link 1 horizontal, link 2 hanging from its tip: joint 1 moves the pivot vertically, which does
    # not swing a hanging link at first order (the issue's reproduction)
    ("hanging below horizontal", FLAT2, "q=pi/2,-pi/2", [sp.pi / 2, -sp.pi / 2], "1", "q1", (2, 2)),
    ("hanging below horizontal, other side", FLAT2, "q=-pi/2,pi/2", [-sp.pi / 2, sp.pi / 2], "1", "q1", (2, 2)),
    # a double pendulum hanging from a horizontal first link: both swing modes uncontrollable
    ("two hanging below horizontal",
     planar([link(mass=0.5, length=0.6, friction=0.2), link(mass=0.3, length=0.25, com=0.1, friction=0.05),
             link(mass=0.2, length=0.2, com=0.15, friction=0.03)], friction_model="absolute"),
     "q=pi/2,-pi/2,0", [sp.pi / 2, -sp.pi / 2, 0], "1", "q1", (2, 2)),
    # a balanced second link (centre of mass on its pivot): no torque reaches its absolute angle
    ("balanced link, passive", planar([link(mass=0.7, length=0.4, friction=0.1), link(mass=0.3, length=0.3, com=0.0,
                                                                                       inertia=0.004, friction=0.02)],
                                      friction_model="absolute"),
     "q=pi/3,pi/6", [sp.pi / 3, sp.pi / 6], "1", "q1", (2, 2)),
    ("balanced link, frictionless relative", planar([link(mass=0.7, length=0.4, friction=0.1),
                                                     link(mass=0.3, length=0.3, com=0.0, inertia=0.004)]),
     "q=pi/4,-pi/4", [sp.pi / 4, -sp.pi / 4], "1", "q1,q2", (2, 4)),
    # a horizontal-plane arm without friction and one motor: every position is an equilibrium and the
    # passive coordinate's momentum is conserved, so only 2 of 4 states are reachable
    ("horizontal plane, motor 1", planar([link(mass=0.5, length=0.4), link(mass=0.2, length=0.3)], plane="horizontal"),
     "q=0.3,1.1", None, "1", "q1", (2, 2)),
    ("horizontal plane, motor 2", planar([link(mass=0.5, length=0.4), link(mass=0.2, length=0.3)], plane="horizontal"),
     "q=pi/6,pi/2", [sp.pi / 6, sp.pi / 2], "2", "q2", (2, 2)),
    ("horizontal plane, 3 links, motor 3", planar([link(), link(mass=0.3, length=0.35), link(mass=0.2, length=0.25)],
                                                 plane="horizontal"),
     "q=0,pi/2,pi/3", [0, sp.pi / 2, sp.pi / 3], "3", "q3", (2, 2)),
    # a frictionless slide perpendicular to gravity under a pendulum driven at its joint: no horizontal
    # force acts on the whole arm, so the centre of mass drifts uncontrollably (and unseen from q2)
    ("horizontal slide, pendulum motor", planar([link("P", mass=1.0, length=0.2), link(mass=0.3, length=0.5, com=0.25)],
                                                zero="horizontal"),
     "q=0.1,-pi/2", [sp.Rational(1, 10), -sp.pi / 2], "2", "q2", (2, 2)),
]


def _verdict(spec_dict, at: str, actuated: str, sensed: str):
    spec = spec_from_dict(dict(spec_dict), name="certified")
    model = derive(spec)
    io = IO([int(j) - 1 for j in actuated.split(",")], sensed.split(","))
    return model, io, reference(model, parse_at(at, model, io), io)


@pytest.mark.parametrize("name,spec,at,q_exact,actuated,sensed,physics", FAMILY, ids=[f[0] for f in FAMILY])
def test_family_against_exact_rank(name, spec, at, q_exact, actuated, sensed, physics):
    model, io, ref = _verdict(spec, at, actuated, sensed)
    if q_exact is None:  # no gravity: typed decimals are exact rationals; the ranks do not depend on trig values
        q_exact = [sp.Rational(p) for p in at[2:].split(",")]
    exact = exact_ranks(model, q_exact, io)
    assert exact == physics
    for rt, want in ((ref.controllability, exact[0]), (ref.observability, exact[1])):
        assert rt.details.decision in CERTAIN, rt.warnings
        assert (rt.rank, rt.full) == (want, want == 2 * model.n), (name, rt.kind, rt.warnings)


def test_the_issue_reproduction_is_decided_in_extended_precision(tmp_path):
    from conftest import run_cli

    path = tmp_path / "planar-flat2.toml"
    lines = ['name = "planar-flat2"', 'kind = "planar"', 'plane = "vertical"', "gravity = 9.81", 'angles = "relative"',
             'zero = "down"', 'friction_model = "absolute"']
    for lk in FLAT2["links"]:
        lines.append("[[links]]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in lk.items()]
    path.write_text("\n".join(lines) + "\n")
    r = run_cli("analyze", str(path), "--at", "q=pi/2,-pi/2", "--actuated", "1", "--sensed", "q1", "--format", "json")
    assert r.returncode == 0, r.stderr
    c = json.loads(r.stdout)["techniques"]["reference"]["controllability"]
    assert (c["rank"], c["full"]) == (2, False)
    assert c["details"]["decision"] in ("decided at 50 digits", "confirmed at 50 digits")
    ext = c["details"]["extended"]
    assert ext["point"] == "exact as typed" and [r["controllable_dim"] for r in ext["runs"]] == [2, 2]
    np.testing.assert_allclose(sorted(m[0] for m in ext["uncontrollable_modes"]), [-94.906, -1.3968], rtol=1e-4)
    # the dropped couplings shrink like 10^-digits: round-off, not physics
    assert ext["runs"][0]["neglected"] < 1e-40 and ext["runs"][1]["neglected"] < 1e-70
    text = run_cli("analyze", str(path), "--at", "q=pi/2,-pi/2", "--actuated", "1", "--sensed", "q1",
                   env={"COLUMNS": "400"}).stdout
    assert "[reference (exact)] controllability: decided at 50 digits: controllable dimension 2 of 4" in text


def test_typed_point_is_exact_at_any_precision():
    model, io, _ = _verdict(FLAT2, "q=pi/2,-pi/2", "1", "q1")
    p = parse_at("q=pi/2, -1/3", model, io)
    with mpmath.workdps(60):
        assert abs(p.exact[0].mp(60) - mpmath.pi / 2) < mpmath.mpf(10) ** -59
        assert abs(p.exact[1].mp(60) + mpmath.mpf(1) / 3) < mpmath.mpf(10) ** -59


def _mp_pair(A, B):
    return lambda d: (mpmath.matrix(A.tolist()), mpmath.matrix(B.tolist()))


def test_a_real_but_tiny_coupling_is_undecided_not_wrong():
    """B = [0; 1e-30]: a genuine coupling that 50 digits drop and 80 digits keep: no confident answer."""
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1e-30]])
    t = rank.robust_test(A, B, "controllability", np.hstack([B, A @ B]), refine=_mp_pair(A, B))
    assert t.details.decision == "undecided"
    assert [r.dim for r in t.details.extended.runs] == [0, 2]
    assert any("undecided" in w and "float64's staircase gives controllable dimension" in w for w in t.warnings)


def test_a_small_but_real_margin_is_confirmed():
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1e-13]])
    t = rank.robust_test(A, B, "controllability", np.hstack([B, A @ B]), refine=_mp_pair(A, B), point="exact as typed")
    assert t.details.decision == "confirmed at 50 digits" and t.full and t.rank == 2
    # matrices are what they are, whatever the point was: whether a point's own 16 digits leave the rank
    # standing is decided by the input-precision rule of the analysis (core/linear/inputs.py), not here
    t = rank.robust_test(A, B, "controllability", np.hstack([B, A @ B]), refine=_mp_pair(A, B))
    assert t.details.decision == "confirmed at 50 digits" and t.full


def test_mp_staircase_finds_the_uncontrollable_mode():
    with mpmath.workdps(50):
        s = certify.mp_staircase(mpmath.diag([1, 2, 3]), mpmath.matrix([[1], [1], [0]]), 50)
    assert (s.dim, s.blocks) == (2, (1, 1)) and s.modes == (3 + 0j,)


def test_mismatched_extended_matrices_are_refused():
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1e-13]])
    wrong = lambda d: (mpmath.matrix(A.tolist()), mpmath.matrix([[0], [1]]))  # noqa: E731
    t = rank.robust_test(A, B, "controllability", np.hstack([B, A @ B]), refine=wrong)
    assert t.details.decision == "undecided" and "differ from float64's" in t.details.extended.note


# -- property: random small arms at exactly deficient equilibria -------------------------------

DECIMALS = st.tuples(st.integers(1, 999), st.integers(3, 5)).map(lambda t: t[0] / 10 ** t[1])  # 1e-5 .. 0.999
ANGLES = st.integers(-11, 12)  # multiples of pi/12


@st.composite
def deficient_arms(draw):
    """A hanging chain below a horizontal first link (motor 1), or a balanced last link without a
    motor; random decimal parameters of up to three digits spread over decades (so that the arm's
    modes spread as in the issue's example and float64's staircase is sometimes wrong), the point
    exact in multiples of pi/12."""
    kind = draw(st.sampled_from(["hanging", "balanced"]))
    n = draw(st.integers(2, 3))
    links = []
    for _i in range(n):
        length = round(draw(DECIMALS) + 0.05, 3)
        links.append(link(mass=round(draw(DECIMALS) + 0.01, 3), length=length, com=min(length, round(draw(st.floats(0.0, 1.0)) * length, 3)),
                          inertia=draw(DECIMALS) / 10, friction=draw(DECIMALS) / 2))
    if kind == "hanging":
        side = draw(st.sampled_from([1, -1]))
        k = [6 * side, -6 * side] + [0] * (n - 2)
        actuated = "1"
    else:
        links[-1]["com"] = 0.0
        k = [draw(ANGLES) for _ in range(n)]
        actuated = ",".join(str(j + 1) for j in range(n - 1))
    sensed = ",".join(draw(st.lists(st.sampled_from([f"q{j + 1}" for j in range(n)]), min_size=1, max_size=n, unique=True)))
    at = "q=" + ",".join(f"{v}*pi/12" for v in k)
    return planar(links, friction_model="absolute"), at, [sp.pi * v / 12 for v in k], actuated, sensed


@pytest.mark.slow  # 4-10 s: make test stays well under 10 minutes on CI; make test-slow (CI) runs it
@settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(deficient_arms())
def test_certified_verdict_equals_exact_rank(arm):
    spec, at, q_exact, actuated, sensed = arm
    model, io, ref = _verdict(spec, at, actuated, sensed)
    exact = exact_ranks(model, q_exact, io)
    assert exact[0] < 2 * model.n  # built to be deficient
    for rt, want in ((ref.controllability, exact[0]), (ref.observability, exact[1])):
        assert rt.details.decision in CERTAIN, rt.warnings
        assert rt.rank == want, (spec, at, sensed, rt.kind, rt.warnings)


@pytest.mark.slow
@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(deficient_arms())
def test_certified_verdict_equals_exact_rank_long(arm):
    test_certified_verdict_equals_exact_rank.hypothesis.inner_test(arm)


def test_a_decimal_point_does_not_certify_its_own_round_off():
    """Lee's arm hanging down, motor 1, modified linear technique (A21 = -W^-1 X H = 0 where X = 0):
    exactly rank 4 (A0 = [[0, I], [0, M]] gives dim K(M, b) + 1).  At the decimal point, X(q) is 1e-17
    instead of 0 and 50 digits see a real 3e-16 coupling there, far inside what the point's own 16 digits
    allow: rank 4 at the input's precision.  Typed exactly, or chosen as equilibrium:0 (found in closed
    form, so exact), the rank 4 is confirmed at the point itself."""
    from armrank.core.analysis.pipeline import build_analysis

    sets = {f"links.{i}.friction": "0.1" for i in (1, 2, 3)}
    d = repr(-np.pi / 2)
    for at, want in ((f"q={d},{d},{d}", "deficient at the input's precision"),
                     ("equilibrium:0", "confirmed at 50 digits"), ("q=-pi/2,-pi/2,-pi/2", "confirmed at 50 digits")):
        a = build_analysis("lee-3link", actuated="1", sensed="q1", at=at, sets=sets)
        c = a.techniques["modified_linear"].controllability
        assert c.rank == 4 and not c.full and c.details.decision == want, (at, c.warnings)
        if want.startswith("deficient"):
            ip = c.details.input_precision
            assert ip.decisive <= ip.perturbation and ip.before.rank > 4  # 50 digits see the decimal's own coupling
            assert "q1" in ip.inexact and any("q=-pi/2,-pi/2,-pi/2" in w for w in c.warnings)


def test_float64_only_blocks_extended_precision():
    """Sweeps pass ``RankOptions(float64_only=True)``: the issue's point is then undecided, never certified
    (and by default, the same call, it is certified)."""
    from armrank.core.linear.options import RankOptions

    model, io, _ = _verdict(FLAT2, "q=pi/2,-pi/2", "1", "q1")
    at = parse_at("q=pi/2,-pi/2", model, io)
    assert reference(model, at, io).controllability.details.decision in CERTAIN
    c = reference(model, at, io, options=RankOptions(float64_only=True)).controllability
    assert c.details.decision == "undecided" and "sweeps" in c.details.extended.note
    assert (c.rank, c.details.extended.float64_dim) == (4, 4)  # float64's verdict, marked as not certified


def test_the_rank_tab_says_how_the_verdict_was_decided():
    from armrank.core.analysis.analyze import analyze
    from armrank.tui.widgets.verdicts import rank_text

    model, io, _ = _verdict(FLAT2, "q=pi/2,-pi/2", "1", "q1")
    a = analyze(model, io=io, point=parse_at("q=pi/2,-pi/2", model, io), lel_check=False)
    text = rank_text(a, "reference", 4).plain
    assert "controllability: rank 2/4" in text and "decided by staircase — decided at 50 digits" in text


def test_a_failing_extended_evaluation_leaves_float64_undecided():
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1e-13]])

    def singular(d):
        return mpmath.inverse(mpmath.zeros(2, 2)), mpmath.matrix(B.tolist())

    t = rank.robust_test(A, B, "controllability", np.hstack([B, A @ B]), refine=singular, point="exact as typed")
    assert t.details.decision == "undecided" and t.rank == 2
    assert t.details.extended.note.startswith("extended precision failed (ZeroDivisionError")
