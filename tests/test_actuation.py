"""A motor at joint i exerts a torque between links i-1 and i whatever the angle convention
(issue 18): the absolute-angle model of an arm is the relative-angle one after the change of
coordinates ``phi = T q`` (``T`` lower triangular ones), for every set of motors."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from armrank.core.arms.lagrange import derive
from armrank.core.arms.spec import spec_from_dict
from armrank.core.linear.reference import reference
from armrank.core.model.io import IO
from armrank.core.operating.point import operating_point, parse_at

RODS = [{"joint": "R", "mass": 0.5, "length": 0.4, "friction": 0.07},
        {"joint": "R", "mass": 0.3, "length": 0.3, "com": 0.1, "friction": 0.05},
        {"joint": "R", "mass": 0.2, "length": 0.25, "inertia": 0.003, "friction": 0.02}]


def arm(n: int, angles: str, **kw):
    return derive(spec_from_dict({"kind": "planar", "plane": "vertical", "angles": angles, "zero": "down",
                                  "links": RODS[:n], **kw}, name=f"{angles}{n}"))


def motor_sets(n: int):
    return [list(c) for r in range(1, n + 1) for c in itertools.combinations(range(n), r)]


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
@pytest.mark.parametrize("n", [2, 3])
def test_joint_motors_are_the_same_in_both_conventions(n):
    rel, ab = arm(n, "relative"), arm(n, "absolute")
    T = np.tril(np.ones((n, n)))  # phi = T q for a relative chain without offsets
    P = np.kron(np.eye(2), T)  # (phi, dphi) = P (q, dq)
    phi = np.array([0.7, -0.4, 1.9][:n])
    q = np.linalg.solve(T, phi)
    for act in motor_sets(n):
        io = IO(act, [f"q{i + 1}" for i in range(n)])
        pr, pa = operating_point(rel, q, io), operating_point(ab, phi, io)
        assert pr.equilibrium == pa.equilibrium
        np.testing.assert_allclose(pa.u, np.linalg.solve(T.T, pr.u), atol=1e-12)  # u_abs = T^-T u_rel: same torques
        r, a = reference(rel, pr, io), reference(ab, pa, io)
        np.testing.assert_allclose(a.B0, P @ r.B0, atol=1e-10)
        np.testing.assert_allclose(a.A0, P @ r.A0 @ np.linalg.inv(P), atol=1e-9)
        assert (a.controllability.rank, a.observability.rank) == (r.controllability.rank, r.observability.rank)


def test_the_issue_example_cannot_be_held_in_either_convention():
    for angles in ("relative", "absolute"):
        m = arm(2, angles)
        io = IO([1], ["q1", "q2"])
        p = parse_at("q=pi/2,0.5", m, io)
        assert not p.equilibrium, angles
        assert any("cannot be held" in w and "joint(s) 1" in w for w in p.warnings)
        if angles == "absolute":  # motor 2 pushes link 2 forward and link 1 back: S e2 = e2 - e1
            B = reference(m, p, io).B0[2:, 0]
            np.testing.assert_allclose(B, np.linalg.solve(m.eval(p.q).W, [-1.0, 1.0]), rtol=1e-12)


def test_link_torques_are_lee_eq_29():
    """``torques = "link"``: u_i is the generalized force of link i's absolute angle, B0 = [0; W^-1]."""
    m = arm(3, "absolute", torques="link")
    assert m.actuation is None
    io = IO([0, 1, 2], ["q1"])
    p = parse_at("q=0.3,0.2,-0.1", m, io)
    B = reference(m, p, io).B0[3:]
    np.testing.assert_allclose(B, np.linalg.inv(m.eval(p.q).W), rtol=1e-12)
    assert arm(3, "absolute").actuation.tolist() == [[1, -1, 0], [0, 1, -1], [0, 0, 1]]


def test_the_lee_preset_keeps_link_torques():
    from armrank.core.arms.arm_specs import lee_3link_spec

    assert lee_3link_spec().torques == "link"


def test_a_prismatic_joint_between_rotations_drives_its_slide():
    """R-P-R in absolute angles: the slide's motor acts on the slide, the third motor between links 1 and 3
    (link 2 keeps link 1's direction)."""
    links = [RODS[0], {"joint": "P", "mass": 0.3, "length": 0.3}, RODS[2]]
    m = derive(spec_from_dict({"kind": "planar", "angles": "absolute", "links": links}))
    assert m.actuation.tolist() == [[1, 0, -1], [0, 1, 0], [0, 0, 1]]
