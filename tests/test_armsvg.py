"""The arm's SVG figure (reports/armsvg.py) and its layout (reports/armdraw.py): drawn from the model's pose,
the same bytes on every run, every joint, motor, sensor and centre of mass marked."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from armrank.core.arms.targets import load_model
from armrank.reports.armdraw import Marks, panels
from armrank.reports.armsvg import MOTOR, SENSOR, arm_svg


def _count(svg: str, pattern: str) -> int:
    return len(re.findall(pattern, svg))


def test_planar_layout_is_the_models_kinematics():
    m = load_model("pendubot")
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(-3, 3, 2)
        (p,) = panels(m, q)
        assert p.planar and np.abs(p.tip - m.ee_position(q)).max() < 1e-12  # x across, z up: h(q)'s (across, up)
        assert np.abs(p.joints[1] - m.pose(q).joints[1][[0, 2]]).max() < 1e-12
        assert np.abs(p.gravity - [0.0, -1.0]).max() < 1e-12


def test_spatial_arm_has_two_views():
    ps = panels(load_model("scara"), [0.3, 0.4, 0.05])
    assert [p.view.title for p in ps] == ["from above (x–y)", "from the front (x–z)"]
    assert ps[0].gravity is None and ps[0].gravity_into == 1 and ps[1].gravity is not None


def test_horizontal_plane_draws_gravity_into_the_page():
    (p,) = panels(load_model("lee-3link", sets={"plane": "horizontal"}), [0.1, 0.2, 0.3])
    assert p.planar and p.gravity is None and p.gravity_into != 0


@pytest.mark.parametrize("target,q,act,sensed", [("pendubot", [0.4, 0.3], {0}, ("q1",)), ("scara", [0.3, 0.5, 0.1], {0, 1, 2}, ("q1", "q2", "q3")),
                                                 ("core/examples/planar_rrp.toml", [0.2, 0.4, 0.05], {0, 1, 2}, ("ee",))])
def test_svg_marks_every_part_and_is_deterministic(target, q, act, sensed):
    m = load_model(target)
    marks = Marks(frozenset(act), sensed)
    svg = arm_svg(m, q, marks, ghosts=[np.asarray(q) + 0.2])
    assert svg == arm_svg(m, q, marks, ghosts=[np.asarray(q) + 0.2])
    ET.fromstring(svg)  # well-formed
    assert " id=" not in svg  # nothing to collide with the other figures of a page
    views = len(panels(m, q))
    nR = sum(t == "R" for t in m.joint_types)
    joints = _count(svg, r'<circle [^>]*r="(5\.5|6\.5)"')
    assert joints == nR * views
    assert _count(svg, f'r="6.5" fill="{MOTOR}"') == sum(1 for i in act if m.joint_types[i] == "R") * views
    assert _count(svg, f'<polygon [^>]*fill="{SENSOR}" stroke') == len(sensed) * views
    for v in m.pose(q).variables:
        assert v in svg
    assert "stroke-dasharray=\"5,3\"" in svg  # the displaced pose


def test_a_model_without_kinematics_says_so():
    class NoPose:
        name = "x"

        def pose(self, q):
            return None

    with pytest.raises(ValueError, match="no kinematics"):
        panels(NoPose(), [0.0])
