"""The states an uncontrollable (unobservable) mode lives in, against the PBH null vectors computed apart."""

from __future__ import annotations

import numpy as np
import scipy.linalg

from armrank.core.linear.modes import distinct_modes, moved_states, state_names


def test_double_integrator_driven_in_one_velocity_direction():
    # A = [[0, I], [0, 0]], B = [0; b]: w^* A = 0 forces w_q = 0, w^* B = 0 forces w_dq orthogonal to b
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [np.zeros((2, 4))]])
    B = np.array([[0.0], [0.0], [0.6], [-0.8]])
    assert moved_states(A, B, 0.0) == [2, 3]
    assert state_names([2, 3], 2) == "dq1 and dq2"
    B2 = np.array([[0.0], [0.0], [1.0], [0.0]])  # only dq1 driven: the orthogonal direction is dq2 alone
    assert moved_states(A, B2, 0.0) == [3]


def test_against_scipy_null_space_of_the_pbh_matrix():
    rng = np.random.default_rng(3)
    # an uncontrollable pair: a decoupled block (states 2, 3) no input reaches
    A = np.zeros((4, 4))
    A[:2, :2] = rng.standard_normal((2, 2))
    A[2:, 2:] = np.array([[0.0, 1.0], [-4.0, 0.0]])  # modes +-2j
    A[:2, 2:] = rng.standard_normal((2, 2))  # the blocks it drives do not reach it back
    B = np.vstack([rng.standard_normal((2, 1)), np.zeros((2, 1))])
    lam = 2j
    W = scipy.linalg.null_space(np.hstack([A - lam * np.eye(4), B.astype(complex)]).conj().T)
    weight = np.sqrt(np.sum(np.abs(W) ** 2, axis=1))
    expected = [i for i in range(4) if weight[i] >= 0.1 * weight.max()]
    assert moved_states(A, B, lam) == expected == [2, 3]
    assert state_names([2, 3], 2) == "dq1 and dq2"


def test_split_repeated_modes_merge():
    assert distinct_modes([[3e-17, 0.0], [-2e-17, 0.0], [0.0, -2.0], [0.0, 2.0]], 5.0) == [0j, 2j]


def test_pendubot_modified_linear_names_the_velocities():
    from armrank.core.analysis.pipeline import Request, analyze_request

    a = analyze_request(Request("pendubot"))
    c = a.techniques["modified_linear"].controllability
    assert not c.full and [m.states for m in c.details.modes_moved] == [[2, 3]]
    assert a.techniques["reference"].controllability.details.modes_moved is None  # controllable: no modes



def test_mode_motion_is_the_drift_no_motor_reaches():
    """Joint 2 a free mass nobody pushes: the uncontrollable modes 0, 0 move q2 (the drift), and the observability
    dual finds the motion an output of q1 alone does not see; an oscillation is drawn at a real instant."""
    from armrank.core.linear.motion import position_part, reachable_basis, uncontrollable_motion, unobservable_motion

    A = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0], [-2.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]])
    B = np.array([[0.0], [0.0], [1.0], [0.0]])
    Q = reachable_basis(A, B, 2)
    assert np.abs(Q.T @ Q - np.eye(2)).max() < 1e-12 and np.abs(Q[[1, 3]]).max() < 1e-12
    w = uncontrollable_motion(A, B, 2, 0.0)
    assert np.abs(np.abs(w) - [0, 1, 0, 0]).max() < 1e-12  # q2 drifts
    p, share = position_part(w, 2)
    assert np.abs(np.abs(p) - [0, 1]).max() < 1e-12 and share == 1.0
    D = np.array([[1.0, 0.0, 0.0, 0.0]])
    v = unobservable_motion(A, D, 2, 0.0)  # unobservable from q1: the motion of joint 2
    assert np.abs(D @ v).max() < 1e-12 and np.abs(A @ v).max() < 1e-12
    assert uncontrollable_motion(A, np.eye(4), 4, 0.0) is None
    osc = uncontrollable_motion(np.array([[0.0, 1.0], [-4.0, 0.0]]), np.zeros((2, 1)), 0, 2j)
    assert osc is not None and osc.dtype == float and abs(np.linalg.norm(osc) - 1) < 1e-12
