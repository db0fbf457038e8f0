"""``Analysis.to_statespace``: a python-control ``StateSpace`` of a technique's ``A0, B0, D0`` with named signals."""

from __future__ import annotations

import builtins

import numpy as np
import pytest

import armrank
from armrank.core.errors import InputError

control = pytest.importorskip("control")


def test_statespace_is_the_reference_linearization_with_its_kalman_matrices():
    a = armrank.analyze("pendubot", at="equilibrium:3", actuated="1", sensed="q1,dq2")
    ref = a.techniques["reference"]
    sys = a.to_statespace("reference")
    assert isinstance(sys, control.StateSpace)
    np.testing.assert_array_equal(sys.A, ref.A0)
    np.testing.assert_array_equal(sys.B, ref.B0)
    np.testing.assert_array_equal(sys.C, ref.D0)
    np.testing.assert_array_equal(sys.D, np.zeros((2, 1)))
    assert sys.state_labels == ["q1", "q2", "dq1", "dq2"]
    assert sys.input_labels == ["u1"]
    assert sys.output_labels == ["q1", "dq2"]
    # python-control's Kalman matrices are armrank's C0 and O0, and so are their ranks
    np.testing.assert_allclose(control.ctrb(sys.A, sys.B), ref.controllability.matrix, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(control.obsv(sys.A, sys.C), ref.observability.matrix, rtol=1e-12, atol=1e-12)
    assert np.linalg.matrix_rank(control.ctrb(sys.A, sys.B)) == ref.controllability.rank == 4


def test_lqr_stabilizes_a_controllable_arm():
    """The pendubot upright (equilibrium 3, q=pi,0) is unstable and controllable from joint 1: LQR places every
    closed-loop pole in the left half plane."""
    a = armrank.analyze("pendubot", at="equilibrium:3", actuated="1")
    assert a.techniques["reference"].controllability.full
    sys = a.to_statespace()
    assert max(np.linalg.eigvals(sys.A).real) > 1  # open loop: unstable
    K, _, poles = control.lqr(sys, np.eye(4), np.eye(1))
    assert K.shape == (1, 4)
    assert max(np.asarray(poles).real) < 0
    np.testing.assert_allclose(sorted(np.linalg.eigvals(sys.A - sys.B @ K).real), sorted(np.asarray(poles).real), rtol=1e-6)  # float32 poles


def test_every_technique_and_end_effector_outputs_are_named():
    a = armrank.analyze("planar-chain", sensed="q1,ee", actuated="2")
    for tid, r in a.techniques.items():
        sys = a.to_statespace(tid)
        np.testing.assert_array_equal(sys.A, r.A0)
        np.testing.assert_array_equal(sys.C, r.D0)
        assert sys.input_labels == ["u2"]
        assert sys.output_labels == ["q1", "ee1", "ee2"]


def test_refusals_name_the_field():
    a = armrank.analyze("scara")
    with pytest.raises(InputError, match=r"^technique: 'linear' is not applicable here \(the linear technique applies only"):
        a.to_statespace("linear")
    with pytest.raises(InputError, match=r"^technique: 'kalman' is not a technique of this analysis \(allowed: linearization, linear, "):
        a.to_statespace("kalman")


def test_without_python_control_it_says_what_to_install(monkeypatch):
    real = builtins.__import__

    def no_control(name, *args, **kwargs):
        if name == "control" or name.startswith("control."):
            raise ModuleNotFoundError("No module named 'control'")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_control)
    with pytest.raises(ImportError, match=r"python-control: pip install 'armrank\[control\]'"):
        armrank.analyze("two-link").to_statespace()


def test_the_docstring_example_runs():
    import doctest

    from armrank.core.analysis import analyze as module

    r = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert r.attempted >= 4 and r.failed == 0
