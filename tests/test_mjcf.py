"""MuJoCo (MJCF) robots: armrank's chain built from MuJoCo's compiled model, checked against MuJoCo's own mass matrix,
bias forces and forward dynamics, against the URDF path on the same robot, and the refusals.

mujoco is an optional extra (``armrank[mjcf]``, installed by ``make test-slow``): the tests that need it are
``oracle`` tests and skip without it; the missing-package message and the text checks run everywhere."""

from __future__ import annotations

import builtins

import numpy as np
import pytest

from armrank.core.analysis.pipeline import analyze_request, build
from armrank.core.analysis.request import Request
from armrank.core.errors import InputError

# a 3-D arm: hinge about z, a body with two joints (a slide along x then a hinge about y), rotated bodies (quat,
# euler), joint anchors off the body origin, damping, a jointless camera body on link2 (merged into it) and the
# tip body; inertias are full (fullinertia) so that the rotations of the inertial frames matter
ARM = """<mujoco model="rpr3d">
  <compiler angle="radian"/>
  <option gravity="0.3 -0.2 -9.81"/>
  <worldbody>
    <body name="base" pos="0.1 0 0.5" euler="0 0.2 0">
      <body name="link1" pos="0 0 0.05" quat="0.9 0.1 0.3 0.2">
        <joint name="yaw" type="hinge" axis="0 0 1" pos="0.02 0 0" damping="0.1"/>
        <inertial pos="0.1 0 0.05" mass="1.0" fullinertia="0.02 0.03 0.04 0.001 0 0.002"/>
        <body name="link2" pos="0 0 0.1" euler="0.5 0 0.3">
          <joint name="reach" type="slide" axis="1 0 0" range="0 0.5" limited="true"/>
          <joint name="pitch" type="hinge" axis="0 1 0" pos="0.1 0.02 0" damping="0.02"/>
          <inertial pos="0.3 0 0" mass="0.8" fullinertia="0.008 0.016 0.016 0.001 0 0.002"/>
          <body name="camera" pos="0.2 0.05 0" euler="0.1 0.2 0.3">
            <inertial pos="0 0 0.01" mass="0.2" diaginertia="0.001 0.002 0.0025"/>
          </body>
          <body name="hand" pos="0.4 0 0" euler="0 0 0.4">
            <joint name="wrist" type="hinge" axis="0.3 0.4 0.866" pos="0 0 0.03"/>
            <inertial pos="0 0.05 -0.1" quat="0.8 0.2 0.1 0.3" mass="0.5" diaginertia="0.01 0.012 0.005"/>
            <body name="tool" pos="0 0 -0.2"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator><motor joint="yaw"/><motor joint="pitch"/></actuator>
</mujoco>
"""


def _rod_xml(n: int = 2, damping: float = 0.05, motors: tuple[str, ...] = ("joint1",)) -> str:
    """The planar chain of :func:`~armrank.core.arms.urdf.planar_chain_urdf` as MJCF (rods of 0.3 kg, 0.3 m)."""
    body, close = "", ""
    for i in range(1, n + 1):
        body += (f'<body name="link{i}" pos="0 0 {0.0 if i == 1 else -0.3}"><joint name="joint{i}" type="hinge" axis="0 1 0" damping="{damping}"/>'
                 '<inertial pos="0 0 -0.15" mass="0.3" diaginertia="0.00225 0.00225 1e-6"/>')
        close += "</body>"
    acts = "".join(f'<motor joint="{j}"/>' for j in motors)
    return (f'<mujoco model="rods"><worldbody>{body}<body name="tip" pos="0 0 -0.3"/>{close}</worldbody>'
            f"<actuator>{acts}</actuator></mujoco>\n")


def _rod_urdf(n: int = 2, damping: float = 0.05) -> str:
    from armrank.core.arms.urdf import planar_chain_urdf

    return planar_chain_urdf(n, damping=damping).replace('izz="0"', 'izz="1e-06"')


def _write(tmp_path, text: str, name: str = "robot.xml") -> str:
    p = tmp_path / name
    p.write_text(text)
    return str(p)


@pytest.mark.oracle
def test_W_and_X_against_mujoco_at_random_configurations(tmp_path):
    pytest.importorskip("mujoco")
    from armrank.core.arms.mjcf import mujoco_dynamics, read_mjcf

    path = _write(tmp_path, ARM)
    branchy = _write(tmp_path, ARM.replace('euler="0.1 0.2 0.3">', 'euler="0.1 0.2 0.3"><joint name="pan" type="hinge"/>'), "branchy.xml")
    with pytest.raises(InputError, match=r"^tip: the tree below body 'link2' has 2 kinematic branches.*allowed: camera, tool"):
        read_mjcf(branchy)
    assert [j.name for j in read_mjcf(branchy, tip="camera").model.joints] == ["yaw", "reach", "pitch", "pan"]
    arm = read_mjcf(path)  # the camera has no joint: not a branch, merged into link2
    m = arm.model
    assert [j.name for j in m.joints] == ["yaw", "reach", "pitch", "wrist"] and m.joint_types == ["R", "P", "R", "R"]
    assert arm.actuated == [0, 2]
    assert [j.friction for j in m.joints] == [0.1, 0.0, 0.02, 0.0]
    rng = np.random.default_rng(7)
    worst_W = worst_X = 0.0
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 4)
        q[1] = rng.uniform(0, 0.5)
        M, bias = mujoco_dynamics(path, q)
        e = m.eval(q)
        worst_W = max(worst_W, float(np.abs(e.W - M).max()))
        worst_X = max(worst_X, float(np.abs(np.asarray(e.X, float).ravel() - bias).max()))
    assert worst_W < 1e-9 and worst_X < 1e-9, (worst_W, worst_X)
    assert np.abs(bias).max() > 0.1  # gravity acts: not zeros against zeros


def _mujoco_f(path: str, u_full):
    """``z -> (dq, qacc)`` of MuJoCo's forward dynamics with generalized forces ``u_full`` (armrank's coordinates)."""
    import mujoco

    from armrank.core.arms.mjcf import compile_model

    _, m, _ = compile_model(path)
    d = mujoco.MjData(m)
    n = m.nv

    def f(z, u):
        d.qpos[:] = np.asarray(m.qpos0) + z[:n]
        d.qvel[:] = z[n:]
        d.qfrc_applied[:] = u
        mujoco.mj_forward(m, d)
        return np.concatenate([z[n:], d.qacc])

    return f, n


@pytest.mark.oracle
@pytest.mark.parametrize("at", ["q=0,0", "q=pi,0"])  # hanging and upright: equilibria of the two-link chain
def test_reference_A0_against_finite_differences_of_mujoco(at, tmp_path):
    pytest.importorskip("mujoco")
    path = _write(tmp_path, _rod_xml())
    a = analyze_request(Request.parse(path, at=at))
    assert a.io.actuated == [0] and a.point.equilibrium
    ref = a.techniques["reference"]
    f, n = _mujoco_f(path, None)
    z0 = np.concatenate([np.asarray(a.point.q, float), np.zeros(n)])
    u0 = np.zeros(n)
    u0[0] = a.point.u[0]
    h = 1e-6
    A = np.column_stack([(f(z0 + h * e, u0) - f(z0 - h * e, u0)) / (2 * h) for e in np.eye(2 * n)])
    du = np.zeros(n)
    du[0] = h
    B = ((f(z0, u0 + du) - f(z0, u0 - du)) / (2 * h)).reshape(-1, 1)
    assert np.abs(A[n:, :n]).max() > 10  # gravity stiffness
    assert np.abs(ref.A0 - A).max() < 1e-6 and np.abs(ref.B0 - B).max() < 1e-6, (np.abs(ref.A0 - A).max(), np.abs(ref.B0 - B).max())


@pytest.mark.oracle
@pytest.mark.parametrize("at", ["q=0,0", "q=0.4,-1.1", "q=pi,0"])
def test_same_robot_as_urdf_and_mjcf_gives_the_same_A0_B0(at, tmp_path):
    pytest.importorskip("mujoco")
    xml, urdf = _write(tmp_path, _rod_xml()), _write(tmp_path, _rod_urdf(), "robot.urdf")
    a, b = analyze_request(Request.parse(xml, at=at)), analyze_request(Request.parse(urdf, at=at, actuated="1"))
    assert a.io == b.io
    for tid, r in a.techniques.items():
        s = b.techniques[tid]
        assert r.applicable == s.applicable
        if r.applicable:
            assert np.abs(r.A0 - s.A0).max() < 1e-8 and np.abs(r.B0 - s.B0).max() < 1e-8, tid
            assert np.abs(r.D0 - s.D0).max() < 1e-12 and r.verdict == s.verdict, tid
    assert np.abs(a.techniques["reference"].A0).max() > 1  # real matrices


@pytest.mark.oracle
def test_default_motors_base_tip_and_the_cli(tmp_path):
    pytest.importorskip("mujoco")
    from click.testing import CliRunner

    from armrank.cli.main import cli

    path = _write(tmp_path, _rod_xml(3, motors=("joint2", "joint3")))
    arm = build(Request.parse(path))
    assert tuple(arm.actuated) == (1, 2) and any("actuators drive joint2, joint3" in s for s in arm.model.notes)
    assert build(Request.parse(_write(tmp_path, _rod_xml(2, motors=()), "none.xml"))).actuated is None  # no actuator: all
    sub = build(Request.parse(path, base="link1", tip="link3"))
    assert [j.name for j in sub.model.joints] == ["joint2", "joint3"] and sub.actuated is None  # both driven: every joint
    r = CliRunner().invoke(cli, ["analyze", path, "--format", "json", "--actuated", "all", "--sensed", "ee"])
    assert r.exit_code == 0, r.output
    import json

    d = json.loads(r.output)
    assert d["actuated"] == [1, 2, 3] and d["arm"]["engine"]["reason"].startswith("MJCF") and d["sensed"] == ["ee"]
    r = CliRunner().invoke(cli, ["analyze", path, "--tip", "nowhere"])
    assert r.exit_code == 2 and "--tip: no body 'nowhere'" in r.output and "allowed: world, link1" in r.output


REFUSALS = [
    ('<joint name="j" type="hinge"/>', '<freejoint name="float"/>', "joint 'float'.*is a free joint"),
    ('<joint name="j" type="hinge"/>', '<joint name="j" type="ball"/>', "joint 'j'.*is a ball joint.*allowed: hinge, slide"),
    ('<joint name="j" type="hinge"/>', '<joint name="j" type="hinge" stiffness="3"/>', "joint 'j'.*spring"),
    ('<joint name="j" type="hinge"/>', '<joint name="j" type="hinge" armature="0.1"/>', "joint 'j'.*armature 0.1"),
    ("</worldbody>", '</worldbody><tendon><fixed name="tie"><joint joint="j" coef="1"/></fixed></tendon>', "tendon 'tie'"),
    ("</worldbody>", '</worldbody><equality><joint name="lock" joint1="j"/></equality>', "equality constraint 'lock'"),
    ("</worldbody>", '</worldbody><actuator><motor name="m" site="s"/></actuator>', "actuator 'm'.*drives something other than a joint"),
]
ONE = ('<mujoco><worldbody><body name="a"><joint name="j" type="hinge"/><site name="s"/>'
       '<geom type="capsule" size="0.05" fromto="0 0 0 0 0 -1"/></body></worldbody></mujoco>')


@pytest.mark.oracle
@pytest.mark.parametrize(("old", "new", "words"), REFUSALS)
def test_refusals_name_the_element(old, new, words, tmp_path):
    pytest.importorskip("mujoco")
    from armrank.core.arms.mjcf import read_mjcf

    with pytest.raises(InputError, match=words) as e:
        read_mjcf(_write(tmp_path, ONE.replace(old, new)))
    assert "\n" not in str(e.value)  # one line each


@pytest.mark.parametrize(("text", "words"), [
    ('<mujoco><include file="other.xml"/></mujoco>', "<include file='other.xml'>.*does not let MuJoCo read other files"),
    ('<mujoco><asset><mesh name="m" file="/etc/passwd"/></asset></mujoco>', "<mesh file='/etc/passwd'>"),
    ('<mujoco><asset><texture name="t" type="skybox" fileright="a.png"/></asset></mujoco>', "<texture fileright='a.png'>"),
    ('<mujoco><extension><plugin plugin="mujoco.elasticity.solid"/></extension></mujoco>', "<extension>.*plugins"),
    ('<robot name="r"><link name="a"/></robot>', "is a URDF.*allowed: name the file .urdf"),
    ('<mujoco><worldbody>', "cannot parse MJCF"),
    ('<?xml version="1.0"?><!DOCTYPE m [<!ENTITY x SYSTEM "file:///etc/passwd">]><mujoco>&x;</mujoco>', "cannot parse MJCF|file"),
])
def test_the_file_is_checked_before_mujoco_sees_it(text, words, tmp_path):
    """No other file is opened and nothing is loaded: the text is refused before MuJoCo is even imported."""
    real_import = builtins.__import__

    def no_mujoco(name, *args, **kwargs):
        if name == "mujoco":
            raise AssertionError("mujoco imported for a file refused by its text")
        return real_import(name, *args, **kwargs)

    from armrank.core.arms.mjcf import read_mjcf

    builtins.__import__ = no_mujoco
    try:
        with pytest.raises(InputError, match=words):
            read_mjcf(_write(tmp_path, text))
    finally:
        builtins.__import__ = real_import


def test_without_mujoco_the_message_says_what_to_install(tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco -> ImportError
    with pytest.raises(InputError, match=r"needs the mujoco package.*allowed: pip install 'armrank\[mjcf\]'"):
        build(Request.parse(_write(tmp_path, _rod_xml())))
    with pytest.raises(InputError, match="MJCF file is analysed by the numeric engine only"):
        build(Request.parse(_write(tmp_path, _rod_xml()), engine="symbolic"))


def test_mjcf_file_size_is_capped(tmp_path, monkeypatch):
    from armrank.core import readcap

    monkeypatch.setattr(readcap, "URDF_MAX_BYTES", 64)
    with pytest.raises(InputError, match="larger than"):
        build(Request.parse(_write(tmp_path, _rod_xml())))


URDF3D = """<robot name="rpr3d">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.02 0.01 0.15" rpy="0.1 0 0.2"/><mass value="1.3"/>
    <inertia ixx="0.021" ixy="0.001" ixz="-0.002" iyy="0.018" iyz="0.0015" izz="0.009"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.1 0 0.02" rpy="0 0.3 0"/><mass value="0.7"/>
    <inertia ixx="0.004" ixy="0" ixz="0.0005" iyy="0.011" iyz="0" izz="0.012"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0 0.05 0" rpy="0 0 0"/><mass value="0.4"/>
    <inertia ixx="0.002" ixy="0.0002" ixz="0" iyy="0.001" iyz="0" izz="0.0025"/></inertial></link>
  <joint name="yaw" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="reach" type="prismatic"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3" rpy="0.2 0.1 0"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.5" effort="10" velocity="1"/></joint>
  <joint name="pitch" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.2 0 0" rpy="0 0 0.4"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>
"""


@pytest.mark.oracle
@pytest.mark.parametrize("which", ["planar chain", "3-D RPR"])
def test_mujoco_is_an_oracle_of_the_urdf_reader(which, tmp_path):
    """MuJoCo reads URDF too: armrank's numeric chain of a URDF file (core/arms/urdf.py, not the MJCF path) against
    MuJoCo's own mass matrix and bias forces of the same file, at random configurations (zero velocity)."""
    mujoco = pytest.importorskip("mujoco")
    text = _rod_urdf(3) if which == "planar chain" else URDF3D
    path = _write(tmp_path, text, "robot.urdf")
    from armrank.core.arms.urdf import load_urdf

    chain = load_urdf(path)
    m = mujoco.MjModel.from_xml_path(path)
    assert m.nv == chain.n and not np.any(m.qpos0)  # a fixed root: no free joint, URDF's zero configuration
    m.opt.gravity[:] = (0.0, 0.0, -9.81)
    d = mujoco.MjData(m)
    rng = np.random.default_rng(11)
    worst_W = worst_X = biggest = 0.0
    for _ in range(30):
        q = rng.uniform(-np.pi, np.pi, chain.n)
        if which != "planar chain":
            q[1] = rng.uniform(0, 0.5)
        d.qpos[:] = q
        d.qvel[:] = 0
        mujoco.mj_forward(m, d)
        M = np.zeros((m.nv, m.nv))
        if hasattr(d, "qM"):
            mujoco.mj_fullM(m, M, d.qM)
        else:
            mujoco.mj_fullM(m, d, M)
        e = chain.eval(q)
        worst_W = max(worst_W, float(np.abs(e.W - M).max()))
        worst_X = max(worst_X, float(np.abs(np.asarray(e.X, float).ravel() - np.asarray(d.qfrc_bias)).max()))
        biggest = max(biggest, float(np.abs(d.qfrc_bias).max()))
    assert worst_W < 1e-9 and worst_X < 1e-9, (worst_W, worst_X)
    assert biggest > 0.1  # gravity acts: not zeros against zeros


@pytest.mark.oracle
def test_the_terminal_ui_opens_an_mjcf_robot(tmp_path):
    """``armrank tui robot.xml`` as ``armrank tui robot.urdf``: a bad file exits 2 before the UI starts, naming the
    element; a good one opens on its analysis (its actuator the motor)."""
    pytest.importorskip("mujoco")
    pytest.importorskip("textual")
    import asyncio
    import sys

    from click.testing import CliRunner

    from armrank.cli.main import cli

    bad = _write(tmp_path, _rod_xml().replace('<joint name="joint1"', '<joint name="joint1" stiffness="3"'), "bad.xml")
    r = CliRunner().invoke(cli, ["tui", bad])
    assert r.exit_code == 2 and "stiffness" in r.output and r.output.count("\n") == 1, r.output
    r = CliRunner().invoke(cli, ["tui", str(tmp_path / "none.xml")])
    assert r.exit_code == 2 and ".xml (MJCF)" in r.output
    sys.path.insert(0, str(__import__("pathlib").Path(__file__).parent / "tui"))
    from tuihelp import make_app, wait_analysis

    good = _write(tmp_path, _rod_xml())

    async def run() -> None:
        app = make_app(first=None, show_timings=False)
        async with app.run_test(size=(120, 40)) as pilot:
            app.open_target(good)
            scr = await wait_analysis(pilot)
            assert scr.analysis.model.n == 2 and scr.analysis.io.actuated == [0]

    asyncio.run(run())
