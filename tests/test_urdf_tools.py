"""URDF files as other tools write them: Drake's acrobot (a default namespace, an implicit ``world`` root link and a
``<transmission>`` on the elbow), ROS's transmission form, and what stays refused."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pytest

from armrank.core.analysis.pipeline import analyze_request, build
from armrank.core.analysis.request import Request
from armrank.core.arms.urdf import read_urdf
from armrank.core.errors import InputError

ACROBOT = os.path.join(os.path.dirname(__file__), "data", "acrobot_drake.urdf")
EQUILIBRIA = [(0.0, 0.0), (np.pi, 0.0), (0.0, np.pi), (np.pi, np.pi)]  # the acrobot hangs along -z at q = 0


def _by_hand(tmp_path) -> str:
    """The same acrobot with ``world`` declared, no namespace and no transmission: what armrank read before."""
    text = re.sub(r"<!--.*?-->", "", Path(ACROBOT).read_text(), flags=re.S)
    text = re.sub(r"<robot [^>]*>", '<robot name="Acrobot">\n  <link name="world"/>', text, flags=re.S)
    text = re.sub(r"<transmission.*?</transmission>", "", text, flags=re.S)
    p = tmp_path / "acrobot_by_hand.urdf"
    p.write_text(text)
    return str(p)


def test_drake_acrobot_loads_with_an_implicit_world_and_its_elbow_motor():
    arm = read_urdf(ACROBOT)
    m = arm.model
    assert m.n == 2 and [j.name for j in m.joints] == ["shoulder", "elbow"] and m.joint_types == ["R", "R"]
    assert arm.actuated == [1]  # the transmission drives the elbow only
    assert any("'world', which it does not declare" in s and "'base_weld' welds the base" in s for s in m.notes)
    assert any(s.startswith("Motors: the file's transmissions drive elbow") for s in m.notes)
    assert [j.friction for j in m.joints] == [0.1, 0.1] and [j.mass for j in m.joints] == [1.0, 1.0]
    # the defaults reach the analysis; --actuated overrides them
    a = analyze_request(Request.parse(ACROBOT))
    assert a.io.actuated == [1] and a.techniques["reference"].B0.shape == (4, 1)
    assert analyze_request(Request.parse(ACROBOT, actuated="all")).io.actuated == [0, 1]


@pytest.mark.parametrize("q", EQUILIBRIA)
def test_acrobot_at_its_equilibria_matches_world_declared_by_hand(q, tmp_path):
    hand = _by_hand(tmp_path)
    assert build(Request.parse(hand)).actuated is None  # no transmission: every joint has a motor
    a = analyze_request(Request.parse(ACROBOT, at=f"q={q[0]!r},{q[1]!r}"))
    b = analyze_request(Request.parse(hand, at=f"q={q[0]!r},{q[1]!r}", actuated="2"))
    assert a.point.equilibrium and np.abs(a.point.u).max() < 1e-12  # X(q) = 0: no torque holds it
    for tid, r in a.techniques.items():
        s = b.techniques[tid]
        assert r.applicable == s.applicable
        if r.applicable:
            for M, N in zip(r.system(), s.system(), strict=True):
                assert np.array_equal(M, N), tid
            assert r.verdict == s.verdict
    # the upright point is the one the acrobot's swing-up balances: controllable from the elbow alone
    ref = a.techniques["reference"]
    assert ref.controllability.full and ref.A0.shape == (4, 4)


@pytest.mark.parametrize("q", EQUILIBRIA)
def test_acrobot_A0_against_finite_differences_of_its_forward_dynamics(q):
    m = read_urdf(ACROBOT).model
    a = analyze_request(Request.parse(ACROBOT, at=f"q={q[0]!r},{q[1]!r}"))
    ref = a.techniques["reference"]
    q0, u0, n = np.asarray(q), np.asarray(a.point.u, float), m.n
    z0 = np.concatenate([q0, np.zeros(n)])

    def f(z, u2):
        return np.concatenate([z[n:], m.accel(z[:n], z[n:], np.array([u0[0], u0[1] + u2]))])

    h = 1e-6
    A = np.column_stack([(f(z0 + h * e, 0.0) - f(z0 - h * e, 0.0)) / (2 * h) for e in np.eye(2 * n)])
    B = ((f(z0, h) - f(z0, -h)) / (2 * h)).reshape(-1, 1)
    assert np.abs(A).max() > 1  # gravity stiffness: a real check, not zeros against zeros
    assert np.abs(ref.A0 - A).max() < 1e-7 and np.abs(ref.B0 - B).max() < 1e-7


ROS = """<?xml version="1.0"?>
<robot name="two">
  <link name="world"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="b"><inertial><origin xyz="0 0 -0.5"/><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="world"/><child link="a"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 -1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  {transmissions}
</robot>
"""
ROS_TRANSMISSION = """<transmission name="{name}">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="{joint}"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="{name}_motor"><mechanicalReduction>50</mechanicalReduction></actuator>
  </transmission>"""


def _ros(tmp_path, *joints: str) -> str:
    p = tmp_path / "two.urdf"
    p.write_text(ROS.format(transmissions="\n  ".join(ROS_TRANSMISSION.format(name=f"t{k}", joint=j) for k, j in enumerate(joints))))
    return str(p)


def test_ros_transmissions_are_the_default_motors(tmp_path):
    assert read_urdf(_ros(tmp_path, "j1")).actuated == [0]
    assert read_urdf(_ros(tmp_path, "j2")).actuated == [1]
    both = read_urdf(_ros(tmp_path, "j2", "j1"))
    assert both.actuated is None and any("drive j1, j2" in s for s in both.model.notes)  # every joint: as with none
    none = read_urdf(_ros(tmp_path))
    assert none.actuated is None and not any(s.startswith("Motors:") for s in none.model.notes)
    assert not any("does not declare" in s for s in none.model.notes)  # world declared: nothing implicit to say


def test_what_stays_refused(tmp_path):
    with pytest.raises(InputError, match=r"transmission 't0'.*drives joint 'j9', which the file does not declare.*allowed: j1, j2"):
        read_urdf(_ros(tmp_path, "j9"))
    p = tmp_path / "bad.urdf"  # a link named world as a child, undeclared, is still a missing link
    p.write_text(ROS.format(transmissions="").replace('<link name="world"/>', '<link name="w0"/>')
                 .replace('<parent link="world"/><child link="a"/>', '<parent link="w0"/><child link="a"/>')
                 .replace('<parent link="a"/><child link="b"/>', '<parent link="a"/><child link="world"/>'))
    with pytest.raises(InputError, match=r"joint 'j2'.*names link 'world', which the file does not declare"):
        read_urdf(str(p))
