"""Theorem LEL (Kreutz 1987, eqs. 21-23) for the end effector of the eq. (9) chain."""

import numpy as np
from conftest import hao_model

from armrank.core.model.io import IO
from armrank.core.nonlinear import exact_linearization as el
from armrank.core.operating.point import operating_point
from armrank.reports.canonical import nonlinear_dict


def lel_at(n, q, actuated=None, check=True):
    m = hao_model(n)
    io = IO(list(range(n)) if actuated is None else actuated, ["q1"])
    return el.exact_linearization(m, operating_point(m, np.array(q, float), io), io, check=check)


def test_2r_straight_is_singular():
    """hao uses absolute angles: the relative elbow angle is q2 - q1; 0 is the stretched arm."""
    r = lel_at(2, [0.4, 0.4])
    assert (r.output_dim, r.jacobian_rank, r.lel) == (2, 1, False)
    assert "singular configuration" in r.reason
    assert r.closed_loop_check.ran is False
    sc = r.singular_configurations
    assert sc.equations == ["l1*l2*sin(z1_1 - z1_2) = 0"]
    assert sc.solutions == ["z1_2 = z1_1", "z1_2 = z1_1 - pi"]


def test_2r_elbow_at_right_angle_is_regular_and_closed_loop_gives_y_ddot_equal_u():
    r = lel_at(2, [0.0, np.pi / 2])
    assert (r.jacobian_rank, r.rank_condition, r.lel) == (2, True, True)
    # J(0, pi/2) = [[l1 cos 0, l2 cos pi/2], [-l1 sin 0, -l2 sin pi/2]] = diag(0.3, -0.3)
    np.testing.assert_allclose(r.jacobian, [[0.3, 0.0], [0.0, -0.3]], atol=1e-15)
    c = r.closed_loop_check
    assert c.ran and c.ok and c.t_final == 1.0 and not c.stopped_near_singularity
    assert c.max_abs_error_y < 1e-8 and c.max_abs_error_dy < 1e-8
    assert c.max_abs_residual_y_ddot_minus_u < 1e-10
    assert np.abs(c.initial_dq).min() > 0  # a non-trivial state


def test_closed_loop_check_can_fail(monkeypatch):
    """Without the -J' q' term of eq. (22) the end effector does not follow y'' = u."""
    real = el._kinematics

    def no_coriolis(model):
        h, J, _Jd = real(model)
        return h, J, lambda q, v: np.zeros(2)

    monkeypatch.setattr(el, "_kinematics", no_coriolis)
    c = lel_at(2, [0.0, np.pi / 2]).closed_loop_check
    assert c.ran and not c.ok and c.max_abs_error_y > 1e-4


def test_redundant_arm_minimum_norm_feedback():
    r = lel_at(3, [0.1, 0.5, 1.2])
    assert (r.output_dim, r.n, r.jacobian_rank, r.lel) == (2, 3, 2, True)
    assert len(r.singular_configurations.equations) == 3 and r.singular_configurations.solutions is None
    assert r.closed_loop_check.ok and r.closed_loop_check.max_abs_error_y < 1e-8


def test_more_outputs_than_joints_and_passive_joints():
    r = lel_at(1, [0.3])
    assert not r.lel and "m = 2 outputs > n = 1" in r.reason
    r = lel_at(2, [0.0, np.pi / 2], actuated=[0], check=False)
    assert r.rank_condition and not r.theorem_applies and not r.lel
    assert "joint(s) 2 have no motor" in r.reason


def test_model_without_kinematics():
    from armrank.core.arms.presets import build_preset

    m = build_preset("two-link")
    io = IO.default(2)
    r = el.exact_linearization(m, operating_point(m, np.zeros(2), io), io)
    assert nonlinear_dict(r) == {"computed": False, "reason": "the verbatim model 'two-link' has no end-effector kinematics h(q)"}
