"""``armrank diff`` says why first: the inputs that changed (parameters, point, motors, sensors, engine) before the
verdict flips; one arm at another point is one analysis whose point changed, not one removed and one added."""

from __future__ import annotations

import json

import pytest

import armrank
from armrank.reports.canonical import analysis_dict
from armrank.reports.diff import diff_docs, format_diff


def doc(*analyses) -> dict:
    return json.loads(json.dumps({"schema": "armrank.analysis/1", "analyses": [analysis_dict(a) for a in analyses]}))


@pytest.fixture(scope="module")
def origin():
    return armrank.analyze("pendubot")


def test_a_parameter_and_the_sensors_come_before_the_verdict_flip(origin):
    d = diff_docs(doc(origin), doc(armrank.analyze("pendubot", sets={"m2": "0.05"}, sensed="q1")))
    assert d.inputs == [
        {"analysis": "pendubot@origin", "input": "parameter", "name": "m2", "old": 0.3, "new": 0.05},
        {"analysis": "pendubot@origin", "input": "sensed", "name": "sensors", "old": ["q1", "q2"], "new": ["q1"]},
    ]
    text = format_diff(d)
    assert text.index("Inputs changed (2):") < text.index("Verdict flips (1):")
    assert "  pendubot@origin m2: 0.3 -> 0.05\n" in text
    assert "pendubot@origin modified_linear observability: rank 4/4 (full) -> rank 2/4 (deficient)" in text
    assert "arm.parameters" not in text and "sensed" not in text.split("Other changes")[-1]  # not listed twice
    md = format_diff(d, "markdown")
    assert "### Inputs changed (2)" in md and "- pendubot@origin m2: 0.3 -> 0.05" in md


def test_the_motors_changed(origin):
    d = diff_docs(doc(origin), doc(armrank.analyze("pendubot", actuated="2")))
    assert [(i["name"], i["old"], i["new"]) for i in d.inputs] == [("motors", [1], [2])]


def test_one_arm_at_another_point_is_a_point_change(origin):
    d = diff_docs(doc(origin), doc(armrank.analyze("pendubot", at="equilibrium:3")))
    assert not [x for x in d.applicability if x["technique"] is None]  # no "analysis removed" / "analysis added"
    assert len(d.inputs) == 1
    i = d.inputs[0]
    assert i["analysis"].startswith("pendubot@origin -> equilibrium:3") and i["name"] == "operating point"
    assert i["old"] == "origin (q = [0.0, 0.0])" and i["new"].endswith("(q = [3.14159265359, 0.0])")  # _num: 12 digits
    assert format_diff(d).startswith("Inputs changed (1):\n  pendubot@origin -> equilibrium:3")
    assert d.matrices  # A0 at the upright point: gravity's terms change sign


def test_another_arm_is_still_added_and_removed(origin):
    d = diff_docs(doc(origin), doc(armrank.analyze("acrobot")))
    assert [(x["analysis"], x["what"]) for x in d.applicability] == [("pendubot@origin", "analysis removed"),
                                                                     ("acrobot@origin", "analysis added")]
    assert d.inputs == []


def test_same_report_has_no_inputs_changed(origin):
    d = diff_docs(doc(origin), doc(origin))
    assert not d.changed and d.inputs == []
