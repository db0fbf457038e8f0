"""The numeric chain (CRBA / RNEA / complex step) against the symbolic eq. (9) model and by hand."""

from __future__ import annotations

import numpy as np
import pytest

from armrank.core.analysis.analyze import analyze
from armrank.core.arms.paper_models import hao
from armrank.core.model.io import IO
from armrank.core.model.numeric import ChainJoint, EndEffector, NumericChainModel, planar_chain
from armrank.core.operating.point import operating_point


def _abs_coords(n: int, q: np.ndarray):
    """Relative angles hanging down -> eq. (9)'s absolute angles from upright: theta = pi + T q."""
    T = np.tril(np.ones((n, n)))
    return T, np.pi + T @ q


@pytest.mark.parametrize("n", [2, 3, 5])
def test_matches_symbolic_hao_model(n):
    rng = np.random.default_rng(n)
    m, h = planar_chain(n), hao(n)
    for _ in range(3):
        q = rng.uniform(-2, 2, n)
        T, th = _abs_coords(n, q)
        e, eh = m.eval(q), h.eval(th)
        assert np.abs(e.W - T.T @ eh.W @ T).max() < 1e-12
        assert np.abs(e.X - T.T @ eh.X).max() < 1e-12
        assert np.abs(e.dX - T.T @ eh.dX @ T).max() < 1e-12
        dW_rel = np.einsum("ai,abl,bj,lk->ijk", T, eh.dW, T, T)
        assert np.abs(e.dW - dW_rel).max() < 1e-12
        assert np.all(e.Vlin == 0)
        # Coriolis and the explicit model (eq. 19), at a moving state
        dq, u = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
        a_abs = h.accel(th, T @ dq, np.linalg.solve(T.T, u))
        assert np.abs(T @ m.accel(q, dq, u) - a_abs).max() < 1e-9


def test_derivatives_against_central_differences():
    m = planar_chain(4, values={"m2": 0.7, "l3": 0.45})
    q = np.array([0.3, -1.1, 0.8, 2.0])
    e, hs = m.eval(q), 1e-6
    for k in range(4):
        d = np.zeros(4)
        d[k] = hs
        fdW = (m.mass_matrix(q + d) - m.mass_matrix(q - d)) / (2 * hs)
        fdX = (m.gravity_torques(q + d) - m.gravity_torques(q - d)) / (2 * hs)
        fdJ = (m.ee_position(q + d) - m.ee_position(q - d)) / (2 * hs)
        assert np.abs(fdW - e.dW[:, :, k]).max() < 1e-8
        assert np.abs(fdX - e.dX[:, k]).max() < 1e-7
        assert np.abs(fdJ - m.ee_jacobian(q)[:, k]).max() < 1e-8
    # symmetric positive definite inertia
    assert np.allclose(e.W, e.W.T)
    assert np.linalg.eigvalsh(e.W).min() > 0


def test_end_effector_matches_symbolic():
    import sympy as sp

    n = 3
    m, h = planar_chain(n), hao(n)
    q = np.array([0.4, -0.9, 1.3])
    T, th = _abs_coords(n, q)
    pos = np.array(sp.lambdify([h.q], h.numeric(h.ee))(list(th)), float).ravel()
    Jh = np.array(sp.lambdify([h.q], h.numeric(h.ee.jacobian(h.q)))(list(th)), float)
    assert np.abs(m.ee_position(q) - pos).max() < 1e-12
    assert np.abs(m.ee_jacobian(q) - Jh @ T).max() < 1e-12


def test_reference_linearization_matches_symbolic_after_change_of_coordinates():
    n = 3
    m, h = planar_chain(n), hao(n)
    io = IO(list(range(n)), [f"q{i + 1}" for i in range(n)])
    ref = analyze(m, operating_point(m, np.zeros(n), io), io).techniques["reference"]
    T, th = _abs_coords(n, np.zeros(n))
    refh = analyze(h, operating_point(h, th, io), io).techniques["reference"]
    Ti = np.linalg.inv(T)
    P, Pi = np.kron(np.eye(2), T), np.kron(np.eye(2), Ti)
    assert np.abs(ref.A0 - Pi @ refh.A0 @ P).max() < 1e-9
    assert np.abs(ref.B0 - Pi @ refh.B0 @ np.linalg.inv(T.T)).max() < 1e-9
    assert ref.controllability.full and ref.observability.full


def test_with_params_equals_fresh_build_and_symbolic():
    m = planar_chain(3).with_params({"m2": 0.9, "l1": 0.5, "g": 3.0})
    fresh = planar_chain(3, g=3.0, values={"m2": 0.9, "l1": 0.5})
    q = np.array([0.2, 0.5, -0.7])
    assert np.array_equal(m.eval(q).W, fresh.eval(q).W)
    h = hao(3).with_params({"m2": 0.9, "l1": 0.5, "J2": 0.9 * 0.3**2 / 12, "J1": 0.3 * 0.5**2 / 12, "g": 3.0})
    T, th = _abs_coords(3, q)
    assert np.abs(m.eval(q).W - T.T @ h.eval(th).W @ T).max() < 1e-12
    assert np.abs(m.eval(q).X - T.T @ h.eval(th).X).max() < 1e-12
    assert {p.name for p in m.params} >= {"m1", "l3", "f2", "g"}
    with pytest.raises(KeyError):
        m.with_params({"nope": 1.0})


def test_prismatic_and_friction_by_hand():
    """Horizontal-plane R joint about z, then a radial prismatic joint (a polar arm)."""
    I1, m2, I2, r0, f = 0.05, 0.7, 0.01, 0.2, 0.3
    chain = NumericChainModel(
        name="polar",
        joints=[
            ChainJoint("turn", "R", axis=(0, 0, 1), mass=1.0, com=(0.1, 0, 0), inertia=((0, 0, 0), (0, 0, 0), (0, 0, I1))),
            ChainJoint("slide", "P", axis=(1, 0, 0), mass=m2, com=(r0, 0, 0), inertia=((0, 0, 0), (0, 0, 0), (0, 0, I2)),
                       friction=f),
        ],
        gravity=(0.0, 0.0, -9.81),
        end_effector=EndEffector(offset=(r0, 0, 0), axes=(0, 1)),
    )
    q = np.array([0.7, 0.15])
    r = q[1] + r0
    e = chain.eval(q)
    W = np.array([[I1 + 1.0 * 0.1**2 + I2 + m2 * r**2, 0], [0, m2]])
    assert np.abs(e.W - W).max() < 1e-12
    assert np.abs(e.X).max() < 1e-12  # horizontal plane
    assert np.abs(e.dW[0, 0, 1] - 2 * m2 * r) < 1e-12
    assert np.array_equal(e.F, np.diag([0.0, f]))
    assert chain.joint_types == ["R", "P"] and not chain.all_rotational
    # centrifugal force on the slider: accel = r dq1^2 - f dq2 / m2
    a = chain.accel(q, np.array([2.0, 0.5]), np.zeros(2))
    assert abs(a[1] - (r * 4.0 - f * 0.5 / m2)) < 1e-12
    io = IO([0, 1], ["ee"])
    res = analyze(chain, operating_point(chain, q, io), io)
    assert not res.techniques["linear"].applicable  # prismatic joint (Remark 2)
    assert res.techniques["reference"].D0.shape == (2, 4)


def test_sensed_end_effector_uses_numeric_jacobian():
    m = planar_chain(2)
    io = IO([0, 1], ["ee"])
    q = np.array([0.0, np.pi / 2])
    ref = analyze(m, operating_point(m, q, io), io).techniques["reference"]
    assert np.abs(ref.D0[:, :2] - m.ee_jacobian(q)).max() == 0
    assert ref.observability.full


def test_models_evaluated_together_equal_their_own_evaluations():
    """evaluate_together (the input-precision probes of a numeric chain): every moved model's W, X and complex-step
    derivatives bit for bit its own eval's, in passes over many models; a chain of other joint types is left alone."""
    from armrank.core.analysis.pipeline import Request, build
    from armrank.core.model import numeric

    base = build(Request("planar-chain", n=7)).model
    assert isinstance(base, NumericChainModel)
    q = np.linspace(-1.0, 1.2, 7)
    moved = {k: v * (1 + 1e-6) + 1e-9 for k, v in base.param_values().items()}
    together = [base.with_params({k: v}) for k, v in moved.items()]
    own = [base.with_params({k: v}) for k, v in moved.items()]
    other = planar_chain(2)
    rows = numeric.ROWS
    try:
        numeric.ROWS = 50  # several passes
        numeric.evaluate_together([*together, other], q)
    finally:
        numeric.ROWS = rows
    assert "_eval_cache" not in other.__dict__
    for a, b in zip(together, own, strict=True):
        ea, eb = a.eval(q), b.eval(q)
        assert ea._d is not None  # computed in the pass, not on demand
        for f in ("W", "X", "dW", "dX", "ee_jacobian"):
            assert np.array_equal(getattr(ea, f), getattr(eb, f)), f
