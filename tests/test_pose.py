"""The geometry a drawing is made from (core/model/pose.py) against forward kinematics computed here, the models'
own end effector, the other engine, the models' gravity terms and (slow set) Pinocchio."""

from __future__ import annotations

import math

import numpy as np
import pytest

from armrank.core.arms.engine import model_for_spec
from armrank.core.arms.spec import spec_from_dict
from armrank.core.arms.targets import load_model
from armrank.core.model.pose import variable_names

RNG = np.random.default_rng(17)


def _configs(n: int, k: int = 5) -> list[np.ndarray]:
    return [RNG.uniform(-math.pi, math.pi, n) for _ in range(k)]


def _planar_spec(joints: str = "RRP", angles: str = "relative", zero: str = "down", plane: str = "vertical", offsets=None):
    links = []
    for i, jt in enumerate(joints):
        length = 0.4 - 0.05 * i
        links.append({"joint": jt, "mass": 0.5 + 0.1 * i, "length": length, "com": length * (0.3 + 0.1 * i),
                      "inertia": 0.01, "offset": (offsets or [0.0] * len(joints))[i]})
    return spec_from_dict({"name": "p", "kind": "planar", "plane": plane, "angles": angles, "zero": zero, "links": links})


def _planar_fk(spec, q: np.ndarray):
    """Joint origins and tip of a planar spec, from its definition (README: link i along phi_i from the zero
    reference; R adds q_i to the previous direction, or sets it with absolute angles; P slides link i by q_i)."""
    z0 = {"horizontal": 0.0, "down": -math.pi / 2, "up": math.pi / 2}[spec.zero]
    at, phi, out = np.zeros(2), 0.0, []
    for i, lk in enumerate(spec.links):
        out.append(at.copy())
        turned = q[i] if lk.joint == "R" else 0.0
        phi = (turned if spec.angles == "absolute" and lk.joint == "R" else phi + turned) + lk.offset
        reach = lk.length + (q[i] if lk.joint == "P" else 0.0)
        at = at + reach * np.array([math.cos(phi + z0), math.sin(phi + z0)])
    return np.array(out), at


@pytest.mark.parametrize("joints,angles,zero,plane,offsets", [
    ("RR", "relative", "down", "vertical", None),
    ("RRP", "relative", "down", "vertical", None),
    ("RRR", "absolute", "horizontal", "vertical", None),
    ("RPR", "relative", "up", "horizontal", [0.0, 0.3, -0.2]),
])
def test_planar_pose_is_forward_kinematics(joints, angles, zero, plane, offsets):
    spec = _planar_spec(joints, angles, zero, plane, offsets)
    m = model_for_spec(spec, "symbolic", cache=False)
    for q in _configs(m.n):
        p = m.pose(q)
        origins, tip = _planar_fk(spec, q)
        assert np.abs(p.joints[:, [0, 2]] - origins).max() < 1e-12
        assert np.abs(p.tip[[0, 2]] - tip).max() < 1e-12 and np.abs(p.tip[[0, 2]] - m.ee_position(q)).max() < 1e-12
        assert np.abs(p.joints[:, 1]).max() == 0 and p.plane() is not None
        assert np.allclose(p.path[-1], p.tip)


@pytest.mark.parametrize("joints", ["RR", "RRP", "RPR"])
def test_symbolic_and_numeric_engines_draw_the_same_arm(joints):
    spec = _planar_spec(joints, offsets=[0.0, 0.25, 0.0][:len(joints)])
    sym, num = model_for_spec(spec, "symbolic", cache=False), model_for_spec(spec, "numeric", cache=False)
    for q in _configs(len(joints)):
        a, b = sym.pose(q), num.pose(q)
        for part in ("joints", "coms", "tip"):
            assert np.abs(getattr(a, part) - getattr(b, part)).max() < 1e-12, part
        assert np.abs(np.abs(np.sum(a.axes * b.axes, axis=1)) - 1).max() < 1e-12


def _dh_spec(alphas, joints="RRP"):
    links = []
    for i, (jt, al) in enumerate(zip(joints, alphas, strict=True)):
        links.append({"joint": jt, "mass": 0.3 + 0.1 * i, "a": 0.3 - 0.05 * i, "alpha": al, "d": 0.1 * i, "theta": 0.2 * i,
                      "com": [-0.1, 0.02, 0.01 * i], "inertia": [0.001, 0.002, 0.003]})
    return spec_from_dict({"name": "dh", "kind": "dh", "gravity": 9.81, "links": links})


def _dh_fk(spec, q):
    """Frame origins o_0 .. o_n of the standard DH product A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)."""
    T, out = np.eye(4), [np.zeros(3)]
    for i, lk in enumerate(spec.links):
        th = lk.theta + (q[i] if lk.joint == "R" else 0.0)
        d = lk.d + (q[i] if lk.joint == "P" else 0.0)
        ct, st, ca, sa = math.cos(th), math.sin(th), math.cos(lk.alpha), math.sin(lk.alpha)
        T = T @ np.array([[ct, -st * ca, st * sa, lk.a * ct], [st, ct * ca, -ct * sa, lk.a * st], [0, sa, ca, d], [0, 0, 0, 1]])
        out.append(T[:3, 3].copy())
    return np.array(out)


@pytest.mark.parametrize("engine,alphas", [
    pytest.param("symbolic", [0.0, math.pi, 0.0], marks=pytest.mark.slow),  # the derivation of this DH table takes ~40 s
    ("symbolic", None), ("numeric", None), ("numeric", [0.0, math.pi, 0.0]), ("numeric", [math.pi / 2, -math.pi / 2, 0.4])])
def test_dh_pose_is_forward_kinematics(engine, alphas):
    from armrank.core.arms.arm_specs import scara_dh_spec

    spec = scara_dh_spec() if alphas is None else _dh_spec(alphas)
    m = model_for_spec(spec, engine, cache=False)
    for q in _configs(3):
        p = m.pose(q)
        o = _dh_fk(spec, q)
        assert np.abs(p.joints - o[:3]).max() < 1e-12 and np.abs(p.tip - o[3]).max() < 1e-12
        assert np.abs(p.tip - m.ee_position(q)).max() < 1e-12
        assert p.plane() is None  # a spatial arm: drawn in two views


def test_scara_dh_engines_agree():
    sym, num = load_model("scara-dh"), load_model("scara-dh", engine="numeric")
    for q in _configs(3):
        a, b = sym.pose(q), num.pose(q)
        for part in ("joints", "coms", "tip"):
            assert np.abs(getattr(a, part) - getattr(b, part)).max() < 1e-12, part


def _gravity_from_pose(m, q: np.ndarray, masses: dict[int, str], h: float = 1e-6) -> np.ndarray:
    """``dP/dq`` for ``P = g sum m_i height(com_i)``, the heights read off the drawn centres of mass."""
    vals = m.param_values()
    g = vals.get("g", 0.0)

    def P(qq):
        pose = m.pose(qq)
        up = -pose.gravity if pose.gravity is not None else np.zeros(3)
        return g * sum(vals[name] * float(pose.coms[i] @ up) for i, name in masses.items())

    return np.array([(P(q + h * e) - P(q - h * e)) / (2 * h) for e in np.eye(m.n)])


@pytest.mark.parametrize("target", ["scara", "two-link", "hao", "pendubot", "lee-3link", "scara-dh"])
def test_drawn_centres_of_mass_give_the_models_gravity_terms(target):
    """The drawing's centres of mass are the model's: their potential's gradient is the model's X(q) (the printed
    one for the paper's presets: the drawn geometry is the one their parameters and gravity terms describe)."""
    m = load_model(target)
    masses = {i: f"m{i + 1}" for i in range(m.n) if f"m{i + 1}" in m.param_values()}
    for q in _configs(m.n, 3):
        X = m.eval(q).X
        assert np.abs(_gravity_from_pose(m, q, masses) - X).max() < 1e-7 * max(1.0, np.abs(X).max())


def test_verbatim_presets_say_what_is_drawn():
    for target in ("scara", "two-link", "hao"):
        note = load_model(target).pose(np.zeros(load_model(target).n)).note
        assert "not from the printed equations" in note
    hao = load_model("hao")
    q = np.array([0.4, -0.2, 1.0])
    assert np.abs(hao.pose(q).tip[[0, 2]] - hao.ee_position(q)).max() < 1e-12


def test_pose_follows_parameter_edits():
    m = load_model("pendubot").with_params({"l1": 0.5})
    assert abs(m.pose(np.zeros(2)).joints[1][2] + 0.5) < 1e-12


def test_variable_names():
    assert variable_names(["theta1 [rad], relative", "d2 [m], slide of link 2", "lc3 [m]", "panda_joint4 [rad]"], "RPPR") == \
        ("θ1", "d2", "lc3", "θ4")
    assert variable_names(None, "RP") == ("θ1", "d2")


@pytest.mark.oracle
def test_urdf_pose_agrees_with_pinocchio(tmp_path):
    pin = pytest.importorskip("pinocchio")
    from armrank.core.arms.urdf import example_urdf, load_urdf

    path = example_urdf("panda_description/urdf/panda.urdf")
    if path is None:
        pytest.skip("example-robot-data is not installed")
    m = load_urdf(path, tip="panda_hand_tcp")
    full = pin.buildModelFromUrdf(path)
    lock = [full.getJointId(j) for j in ("panda_finger_joint1", "panda_finger_joint2")]
    model = pin.buildReducedModel(full, lock, pin.neutral(full))
    data = model.createData()
    tcp = model.getFrameId("panda_hand_tcp")
    for q in _configs(7, 4):
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        p = m.pose(q)
        assert np.abs(p.joints - np.array([data.oMi[j].translation for j in range(1, 8)])).max() < 1e-10
        assert np.abs(p.axes - np.array([data.oMi[j].rotation[:, 2] for j in range(1, 8)])).max() < 1e-10
        assert np.abs(p.tip - data.oMf[tcp].translation).max() < 1e-10
        assert np.abs(p.tip - m.ee_position(q)).max() < 1e-12
