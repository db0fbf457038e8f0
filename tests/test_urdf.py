"""URDF import: small URDFs the tests write, a packaged robot, and Pinocchio as the oracle."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from armrank.core.analysis.analyze import analyze
from armrank.core.arms.urdf import example_urdf, load_urdf, mat_to_xyz_rpy, planar_chain_urdf
from armrank.core.errors import InputError
from armrank.core.model.io import IO
from armrank.core.model.numeric import planar_chain, rpy_matrix
from armrank.core.operating.point import operating_point

PANDA = "panda_description/urdf/panda.urdf"

INERTIAL = ('<inertial><origin xyz="{c}" rpy="{r}"/><mass value="{m}"/>'
            '<inertia ixx="{ixx}" ixy="{ixy}" ixz="0" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/></inertial>')


def _write(tmp_path, text, name="arm.urdf"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def _arm(split: bool) -> str:
    """R (z) - P (x) - R (y) arm with rpy origins; with ``split`` the middle body is two links joined by a
    fixed joint (plus a locked side branch), else one link with the merged inertial computed by hand.
    Every inertia is a body's (positive definite, triangle inequality): load_urdf refuses others."""
    a = INERTIAL.format(c="0.1 0 0.05", r="0 0 0", m=1.0, ixy=0.001, iyz=0.002, ixx=0.02, iyy=0.03, izz=0.04)
    c = INERTIAL.format(c="0 0.05 -0.1", r="0.3 0 0.2", m=0.5, ixy=0.001, iyz=0.002, ixx=0.01, iyy=0.012, izz=0.005)
    if split:
        b = INERTIAL.format(c="0.2 0 0", r="0 0 0", m=0.4, ixy=0.0005, iyz=0.001, ixx=0.004, iyy=0.004, izz=0.004)
        b2 = INERTIAL.format(c="0.2 0 0", r="0 0 0", m=0.4, ixy=0.0005, iyz=0.001, ixx=0.004, iyy=0.004, izz=0.004)
        middle = (f'<link name="b">{b}</link><link name="b2">{b2}</link>'
                  '<joint name="weld" type="fixed"><parent link="b"/><child link="b2"/><origin xyz="0.2 0 0" rpy="0 0 0"/></joint>'
                  '<link name="side"/><joint name="side_j" type="revolute"><parent link="b"/><child link="side"/>'
                  '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
                  '<joint name="j3" type="revolute"><parent link="b2"/><child link="c"/><origin xyz="0.1 0 0" rpy="0.5 0 0"/>'
                  '<axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="5" velocity="3"/></joint>')
    else:
        # two 0.4 kg point-like bodies at x = 0.2 and x = 0.4: mass 0.8 at x = 0.3, Iyy/Izz grow by 2 * 0.4 * 0.1^2
        b = INERTIAL.format(c="0.3 0 0", r="0 0 0", m=0.8, ixy=0.001, iyz=0.002, ixx=0.008, iyy=0.016, izz=0.016)
        middle = (f'<link name="b">{b}</link>'
                  '<joint name="j3" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.3 0 0" rpy="0.5 0 0"/>'
                  '<axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="5" velocity="3"/></joint>')
    return f'''<?xml version="1.0"?>
<robot name="rpr">
  <link name="world"/>
  <joint name="mount" type="fixed"><parent link="world"/><child link="a0"/><origin xyz="0 0 0.5" rpy="0 0.2 0"/></joint>
  <link name="a0"/>
  <link name="a">{a}</link>
  <joint name="j1" type="continuous"><parent link="a0"/><child link="a"/><axis xyz="0 0 1"/><dynamics damping="0.1"/></joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0 0 0.1" rpy="0 0 0.3"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.5" effort="10" velocity="1"/></joint>
  {middle}
  <link name="c">{c}</link>
</robot>
'''


def test_planar_chain_urdf_equals_numeric_chain(tmp_path):
    n = 3
    m = load_urdf(_write(tmp_path, planar_chain_urdf(n)))
    ref = planar_chain(n)
    assert m.n == n and m.joint_types == ["R"] * n
    q = np.array([0.3, -1.2, 2.1])
    e, er = m.eval(q), ref.eval(q)
    for k in ("W", "X", "dW", "dX"):
        assert np.abs(getattr(e, k) - getattr(er, k)).max() < 1e-12, k
    assert m.ee.axes == (0, 2) and any("never moves along y" in s for s in m.notes)  # planar: x, z only
    assert np.abs(m.ee_jacobian(q) - ref.ee_jacobian(q)).max() < 1e-12


def test_fixed_joints_and_locked_branches_are_merged(tmp_path):
    split = load_urdf(_write(tmp_path, _arm(True), "split.urdf"), tip="c")
    merged = load_urdf(_write(tmp_path, _arm(False), "merged.urdf"))
    assert split.joint_types == ["R", "P", "R"]
    assert [j.name for j in split.joints] == ["j1", "j2", "j3"]
    assert any("side_j" in s for s in split.notes)  # the side branch is locked and said so
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = rng.uniform(-1, 1, 3)
        e1, e2 = split.eval(q), merged.eval(q)
        assert np.abs(e1.W - e2.W).max() < 1e-12
        assert np.abs(e1.X - e2.X).max() < 1e-12
        assert np.abs(e1.dW - e2.dW).max() < 1e-12
    assert np.array_equal(split.eval(np.zeros(3)).F, np.diag([0.1, 0.0, 0.0]))
    j2 = split.joints[1]
    assert (j2.lower, j2.upper) == (0.0, 0.5)
    assert "limits 0..0.5" in split.joint_labels[1] and "continuous" in split.joint_labels[0]
    assert any(s == "j3: position limits [-2, 2] rad, effort 5, velocity 3" for s in split.notes)


def test_rpy_round_trip():
    rng = np.random.default_rng(0)
    for rpy in list(rng.uniform(-3, 3, (20, 3))) + [np.array([0.4, np.pi / 2, -0.3]), np.array([0.1, -np.pi / 2, 1.0])]:
        T = np.eye(4)
        T[:3, :3] = rpy_matrix(rpy)
        T[:3, 3] = [1, 2, 3]
        xyz, rpy2 = mat_to_xyz_rpy(T)
        assert np.abs(rpy_matrix(rpy2) - T[:3, :3]).max() < 1e-12
        assert xyz == (1.0, 2.0, 3.0)


def test_chain_selection_errors(tmp_path):
    p = _write(tmp_path, _arm(True))
    with pytest.raises(InputError, match=r"^tip: .*2 leaves.*c, side"):
        load_urdf(p)
    with pytest.raises(InputError, match=r"^base: no link 'nope'"):
        load_urdf(p, base="nope", tip="c")
    with pytest.raises(InputError, match=r"^tip: .*not below the base link 'b'"):
        load_urdf(p, base="b", tip="a")
    sub = load_urdf(p, base="b", tip="c")  # a sub-chain: only j3 moves
    assert [j.name for j in sub.joints] == ["j3"]
    with pytest.raises(InputError, match="not found"):
        load_urdf(str(tmp_path / "missing.urdf"))
    floating = _arm(False).replace('type="prismatic"', 'type="floating"')
    with pytest.raises(InputError, match=r"j2.*'floating'.*revolute, continuous, prismatic, fixed"):
        load_urdf(_write(tmp_path, floating, "f.urdf"))
    with pytest.raises(InputError, match="cannot parse URDF"):
        load_urdf(_write(tmp_path, "<robot><link", "bad.urdf"))


def _yourdfpy_robot(path: str):
    yourdfpy = pytest.importorskip("yourdfpy")  # the oracle of the reader (tests' extra)
    return yourdfpy.URDF.load(path, build_scene_graph=False, load_meshes=False, build_collision_scene_graph=False,
                              load_collision_meshes=False).robot


def _same_as_yourdfpy(path: str) -> None:
    """Every field load_urdf reads is the same as yourdfpy's reading, to the bit."""
    from armrank.core.arms.urdf_xml import parse_urdf

    with open(path, "rb") as f:
        ours = parse_urdf(f.read(), "x.urdf")
    theirs = _yourdfpy_robot(path)

    def same(a, b) -> bool:
        return (a is None and b is None) or (a is not None and b is not None and np.array_equal(np.asarray(a, float), np.asarray(b, float)))

    assert ours.name == theirs.name
    assert [lk.name for lk in ours.links] == [lk.name for lk in theirs.links]
    for a, b in zip(ours.links, theirs.links, strict=True):
        assert (a.inertial is None) == (b.inertial is None)
        if a.inertial is not None:
            assert same(a.inertial.origin, b.inertial.origin) and same(a.inertial.inertia, b.inertial.inertia)
            assert same(a.inertial.mass, b.inertial.mass)
    assert [j.name for j in ours.joints] == [j.name for j in theirs.joints]
    for a, b in zip(ours.joints, theirs.joints, strict=True):
        assert (a.type, a.parent, a.child) == (b.type, b.parent, b.child)
        assert same(a.origin, b.origin) and same(a.axis, b.axis), a.name
        assert (a.mimic is None) == (b.mimic is None) and (a.mimic is None or a.mimic.joint == b.mimic.joint)
        for part, keys in (("limit", ("lower", "upper", "effort", "velocity")), ("dynamics", ("damping", "friction"))):
            x, y = getattr(a, part), getattr(b, part)
            assert (x is None) == (y is None)
            for k in keys if x is not None else ():
                vy = getattr(y, k)
                assert same(getattr(x, k), None if vy is None else float(vy)), (a.name, part, k)


@pytest.mark.parametrize("which", ["chain", "split", "merged"])
def test_reader_agrees_with_yourdfpy(tmp_path, which):
    rng = np.random.default_rng(3)
    text = planar_chain_urdf(3) if which == "chain" else _arm(which == "split")
    # a few rotated origins with awkward angles, and a default (absent) axis
    text = text.replace('rpy="0 0 0"', 'rpy="{:.17g} {:.17g} {:.17g}"'.format(*rng.uniform(-np.pi, np.pi, 3)), 1)
    text = text.replace('<axis xyz="0 1 0"/>', "", 1)
    _same_as_yourdfpy(_write(tmp_path, text))


@pytest.mark.oracle  # example-robot-data: installed by `make test-slow` (CI); skipped without it
def test_reader_agrees_with_yourdfpy_on_the_panda():
    path = example_urdf(PANDA)
    if path is None:
        pytest.skip("example-robot-data is not installed")
    _same_as_yourdfpy(path)


def test_urdf_needs_no_optional_package(tmp_path, monkeypatch):
    """The reader is the standard library's XML parser: URDF files load without yourdfpy (or trimesh, lxml)."""
    for mod in ("yourdfpy", "trimesh", "lxml"):
        monkeypatch.setitem(sys.modules, mod, None)
    assert load_urdf(_write(tmp_path, planar_chain_urdf(2))).n == 2


@pytest.mark.parametrize(("edit", "words"), [
    (lambda t: t.replace('<mass value="0.3"/>', '<mass value="heavy"/>', 1), r"link 'link1' mass.*'heavy' is not a number"),
    (lambda t: t.replace('xyz="0 0 -0.15"', 'xyz="0 -0.15"', 1), r"link 'link1' inertial origin xyz.*is not 3 numbers"),
    (lambda t: t.replace('<parent link="base"/>', "", 1), r"joint 'joint1'.*has no <parent"),
    (lambda t: t.replace('<link name="link1">', "<link>", 1), r"a <link>.*has no 'name'"),
    (lambda t: t.replace("<robot ", "<robut ", 1).replace("</robot>", "</robut>"), r"root element is <robut>"),
    (lambda t: '<!DOCTYPE r [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">'
               '<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;"><!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">'
               '<!ENTITY e "&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;"><!ENTITY f "&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;">'
               '<!ENTITY g "&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;"><!ENTITY h "&g;&g;&g;&g;&g;&g;&g;&g;&g;&g;">]>'
               '<robot name="&h;"/>', r"cannot parse URDF .*amplification"),
])
def test_reader_names_what_is_wrong(tmp_path, edit, words):
    with pytest.raises(InputError, match=words):
        load_urdf(_write(tmp_path, edit(planar_chain_urdf(2))))


@pytest.mark.slow  # 4-10 s: make test stays well under 10 minutes on CI; make test-slow (CI) runs it
def test_cli_analyze_urdf(tmp_path):
    p = _write(tmp_path, planar_chain_urdf(2))
    exe = [sys.executable, "-m", "armrank.cli.main"]
    out = subprocess.run(exe + ["analyze", p, "--sensed", "ee", "--at", "q=0.3,0.5", "--format", "json"],
                         capture_output=True, text=True, check=True).stdout
    d = json.loads(out)
    assert d["arm"]["name"] == "planar_chain" and d["arm"]["joint_types"] == ["R", "R"]
    assert d["techniques"]["reference"]["observability"]["full"] is True
    assert len(d["techniques"]["reference"]["D0"]) == 2  # x, z of the tip
    bad = subprocess.run(exe + ["analyze", p, "--tip", "nope"], capture_output=True, text=True)
    assert bad.returncode == 2 and "--tip" in bad.stderr and "Traceback" not in bad.stderr
    bad = subprocess.run(exe + ["analyze", "scara", "--tip", "x"], capture_output=True, text=True)
    assert bad.returncode == 2 and "only a URDF or MJCF target" in bad.stderr


def _panda():
    p = example_urdf(PANDA)
    if p is None:
        pytest.skip("example-robot-data (pip install 'armrank[urdf-examples]') is not installed")
    return p


@pytest.mark.oracle  # example-robot-data: installed by `make test-slow` (CI); skipped without it
def test_packaged_panda_end_to_end():
    m = load_urdf(_panda(), tip="panda_hand_tcp")
    assert m.n == 7 and m.all_rotational
    assert any("panda_finger_joint1" in s for s in m.notes)
    io = IO([0, 2, 4], ["ee"])
    q = np.array([0.1, -0.5, 0.2, -2.0, 0.1, 1.5, 0.7])
    a = analyze(m, operating_point(m, q, io), io)
    ref = a.techniques["reference"]
    assert ref.applicable and ref.A0.shape == (14, 14) and ref.D0.shape == (3, 14)
    W = m.eval(q).W
    assert np.allclose(W, W.T) and np.linalg.eigvalsh(W).min() > 0
    assert not a.point.equilibrium  # joints 2, 4, 6, 7 carry gravity without a motor
    acc = a.accessibility  # numeric chain: the exact depths 1-2, and why not deeper
    assert acc.computed and acc.controllability.computed_to == 2
    assert "numeric model (URDF)" in str(acc.controllability.not_computed)
    assert a.exact_linearization.theorem_applies is False  # passive joints: no feedback (21)


def _pin_reference(path: str, q: np.ndarray, io: IO, lock: tuple[str, ...] = ()):
    pin = pytest.importorskip("pinocchio")
    full = pin.buildModelFromUrdf(path)
    model = pin.buildReducedModel(full, [full.getJointId(j) for j in lock], pin.neutral(full)) if lock else full
    data = model.createData()
    return pin, model, data


@pytest.mark.oracle  # `make test-slow` (CI) installs Pinocchio so this runs there; skipped without it
@pytest.mark.parametrize("case", ["panda", "chain6"])  # ~2 s each with Pinocchio
def test_reference_linearization_agrees_with_pinocchio(case, tmp_path):
    if case == "panda":
        path, lock, tip = _panda(), ("panda_finger_joint1", "panda_finger_joint2"), "panda_hand_tcp"
        q = np.array([0.1, -0.5, 0.2, -2.0, 0.1, 1.5, 0.7])
    else:
        path, lock, tip = _write(tmp_path, planar_chain_urdf(6, damping=0.05, joint_type="revolute")), (), None
        q = np.linspace(-1.0, 1.2, 6)
    m = load_urdf(path, tip=tip)
    n = m.n
    io = IO([0, 2], [f"q{i + 1}" for i in range(n)])  # under-actuated: the arm accelerates, dW/dq matters
    point = operating_point(m, q, io)
    ref = analyze(m, point, io).techniques["reference"]
    pin, model, data = _pin_reference(path, q, io, lock)
    F = np.diag([j.friction for j in m.joints])
    pin.computeABADerivatives(model, data, q, np.zeros(n), point.u)
    Minv = np.triu(data.Minv) + np.triu(data.Minv, 1).T
    assert np.abs(ref.extras.acceleration_at_point).max() > 0.1
    assert np.abs(ref.A0[n:, :n] - data.ddq_dq).max() < 1e-8
    assert np.abs(ref.A0[n:, n:] - (data.ddq_dv - Minv @ F)).max() < 1e-8  # ABA has no damping: add -W^-1 F
    assert np.abs(ref.B0[n:] - Minv[:, io.actuated]).max() < 1e-8
    dq, u = np.linspace(-0.5, 0.5, n), np.linspace(1.0, -1.0, n)
    assert np.abs(pin.aba(model, data, q, dq, u - F @ dq) - m.accel(q, dq, u)).max() < 1e-8


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
@pytest.mark.oracle
def test_packaged_panda_report_and_nonlinear_tests(tmp_path):
    """CLI report of the packaged robot (HTML and JSON): the numeric model's W(q0) and X(q0), the
    accessibility test to depth 2 and theorem LEL with its closed-loop check, all on a URDF chain."""
    from click.testing import CliRunner

    from armrank.cli.main import cli

    path = _panda()
    q = "q=0.1,-0.5,0.2,-2.0,0.1,1.5,0.7"
    run = CliRunner().invoke
    for suffix in ("json", "html"):
        r = run(cli, ["report", path, "--tip", "panda_hand_tcp", "--sensed", "ee", "--at", q, "-o", str(tmp_path / f"p.{suffix}")])
        assert r.exit_code == 0, r.output
    d = json.loads((tmp_path / "p.json").read_text())
    d = d["analyses"][0] if "analyses" in d else d
    acc, lel = d["accessibility"], d["exact_linearization"]
    assert acc["computed"] and acc["controllability"]["full"] and acc["controllability"]["full_at_depth"] == 2  # fully actuated
    assert lel["lel"] and lel["jacobian_rank"] == 3 and lel["closed_loop_check"]["ok"]
    assert lel["closed_loop_check"]["max_abs_error_y"] < 1e-8  # y'' = u under the feedback (21)-(22)
    assert lel["singular_configurations"]["listed"] is False
    html = (tmp_path / "p.html").read_text()
    assert "numeric model (no symbolic terms)" in html and "W(q_0) =" in html


def test_cli_tui_checks_its_target(tmp_path):
    from click.testing import CliRunner

    from armrank.cli.main import cli

    p = _write(tmp_path, planar_chain_urdf(2))
    run = CliRunner().invoke
    for args, field in [([str(tmp_path / "none.urdf")], "TARGET"), ([p, "--tip", "nope"], "--tip"),
                        ([str(tmp_path)], "TARGET"), (["scara", "--tip", "x"], "--tip")]:
        r = run(cli, ["tui"] + args)
        assert r.exit_code == 2 and field in r.output and "Traceback" not in r.output, (args, r.output)
