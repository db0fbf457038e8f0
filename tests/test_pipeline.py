"""One path from a target to an Analysis: the command line and the golden files agree byte for byte.

The oracle of the golden file is the README's own CI recipe run as a user would (``armrank report``
then ``armrank diff``, in a fresh process and an empty directory); tests/tui/test_one_path_pilot.py
holds the TUI's side.
"""

from __future__ import annotations

import json
import math
import os
import shutil

import pytest
from conftest import REPO, run_cli

from armrank.core.analysis import pipeline
from armrank.core.analysis.pipeline import Cancelled, Request, analyze_request, run
from armrank.core.errors import InputError
from armrank.reports.canonical import analysis_json

GOLDEN = os.path.join(REPO, "tests", "golden", "paper.json")
EXAMPLES = os.path.join(REPO, "core", "examples")


def test_readme_ci_recipe_exits_0_on_a_clean_checkout(tmp_path):
    """README: `armrank report scara two-link -o new.json` then `armrank diff tests/golden/paper.json new.json`."""
    clean = {"ARMRANK_CACHE_DIR": str(tmp_path / "cache"), "XDG_CACHE_HOME": str(tmp_path / "xdg")}
    made = run_cli("report", "scara", "two-link", "-o", "new.json", cwd=str(tmp_path), env=clean)
    assert made.returncode == 0, made.stderr
    diff = run_cli("diff", GOLDEN, "new.json", cwd=str(tmp_path), env=clean)
    assert diff.returncode == 0, diff.stdout + diff.stderr
    assert "no change" in diff.stdout
    with open(GOLDEN, encoding="utf-8") as f:
        assert (tmp_path / "new.json").read_text(encoding="utf-8") == f.read()  # not only within tolerance: the same bytes


def test_the_recipe_catches_a_changed_report(tmp_path):
    """The recipe is not vacuous: a report that differs from the golden one exits 1 and names the change."""
    with open(GOLDEN, encoding="utf-8") as f:
        golden = json.load(f)
    golden["analyses"][0]["arm"]["engine"]["reason"] = ""
    (tmp_path / "old.json").write_text(json.dumps(golden), encoding="utf-8")
    diff = run_cli("diff", str(tmp_path / "old.json"), GOLDEN, cwd=str(tmp_path))
    assert diff.returncode == 1 and "engine.reason" in diff.stdout, diff.stdout + diff.stderr


def test_defaults_come_from_the_arm_and_choices_override_them(tmp_path):
    a = analyze_request(Request("acrobot"))
    assert a.io.actuated == [1] and a.io.sensed == ["q1", "q2"]
    b = analyze_request(Request("acrobot", actuated="all", sensed="q2,dq1"))
    assert b.io.actuated == [0, 1] and b.io.sensed == ["q2", "dq1"]
    c = analyze_request(Request("acrobot", actuated=(0,), sensed=()))  # sequences: 0-based joints, an empty choice is honoured
    assert c.io.actuated == [0] and c.io.sensed == []
    spec = tmp_path / "s.toml"
    shutil.copy(os.path.join(EXAMPLES, "underactuated_3link.toml"), spec)
    from armrank.core.arms.spec import load_spec

    on_disk, in_memory = analyze_request(Request(str(spec))), analyze_request(Request(spec=load_spec(str(spec))))
    assert analysis_json(on_disk) == analysis_json(in_memory)


def test_a_request_checks_its_choices_with_the_one_grammar():
    with pytest.raises(InputError) as e:
        analyze_request(Request("scara", actuated=(3,)))
    assert e.value.field.lstrip("-") == "actuated" and str(e.value).endswith("joint 4 does not exist (allowed: 1..3)")
    with pytest.raises(InputError) as e:
        analyze_request(Request("scara", sensed=("ee",)))
    assert "end-effector" in str(e.value)
    with pytest.raises(InputError) as e:
        analyze_request(Request("two-link", params={"m9": 1.0}))
    assert str(e.value) == "m9: not a parameter of 'two-link' (allowed: J1, J2, g, l2, m2)"
    with pytest.raises(InputError):
        Request()
    from armrank.core.arms.spec import load_spec

    rrp = load_spec(os.path.join(EXAMPLES, "planar_rrp.toml"))
    with pytest.raises(InputError):
        Request("scara", spec=rrp)
    with pytest.raises(InputError) as e:
        Request(spec=rrp, n=4)
    assert e.value.field == "n"
    with pytest.raises(InputError) as e:
        Request(spec=rrp, tip="link3")
    assert e.value.field == "tip"


def test_parameter_edit_reuses_the_arm_and_matches_a_fresh_build():
    first = run(Request("scara"))
    assert first.built and first.compiled
    again = run(Request("scara", params={"m3": 0.6}), arm=first.arm)
    assert not again.built and not again.compiled
    assert again.analysis.model.kernels is first.arm.model.kernels
    fresh = analyze_request(Request("scara", sets={"m3": "0.6"}))
    assert analysis_json(again.analysis) == analysis_json(fresh)
    assert analysis_json(again.analysis) != analysis_json(first.analysis)


def test_progress_reports_the_stages_and_cancel_stops_between_them():
    seen = []
    run(Request("two-link"), progress=lambda k, total, text: seen.append((k, total, text)))
    from armrank.core.linear.registry import REGISTRY

    # stage 3 names each technique as it starts (the registry's titles), then the nonlinear tests
    assert [k for k, _, _ in seen] == [0, 1, 2] + [3] * (len(REGISTRY) + 2) + [4] and {t for _, t, _ in seen} == {pipeline.STAGES}
    assert [text for k, _, text in seen if k == 3][1:-1] == [t.info.title for t in REGISTRY]
    assert seen[0][2] == "deriving the model of two-link" and seen[-1][2] == "done"
    calls = []

    def cancel_after_build() -> bool:
        calls.append(1)
        return len(calls) > 1

    with pytest.raises(Cancelled):
        run(Request("two-link"), cancelled=cancel_after_build)
    assert len(calls) == 2  # asked before the build and once after it, then stopped


def test_a_request_holds_typed_values_parsed_once():
    """Text in the command line's grammar is read when the request is made (one parser for every front end):
    the request holds the point, the motors (0-based), the outputs and the overrides typed, and is hashable."""
    from armrank.core.numbers import Number
    from armrank.core.operating.point import Configuration, Equilibrium, Origin

    r = Request("pendubot", at="q=pi/2, -0.5", actuated="2,1", sensed="q1, dq2", sets=["m2=0.5", "g=9.8", "m2=0.4"])
    assert r.at == Configuration((Number("pi/2", math.pi / 2), Number("-0.5", -0.5)))
    assert r.actuated == (0, 1) and r.sensed == ("q1", "dq2") and r.sets == (("g", "9.8"), ("m2", "0.4"))
    assert Request("pendubot", at="equilibrium:3").at == Equilibrium(3) and Request("pendubot").at == Origin()
    assert Request("pendubot", actuated="all").actuated == "all" and Request("pendubot", actuated="none").actuated == ()
    assert hash(r) == hash(Request("pendubot", at="q=pi/2,-0.5", actuated=[0, 1], sensed=["q1", "dq2"], sets={"g": "9.8", "m2": "0.4"}))
    assert str(r.at) == "q=pi/2,-0.5"
    # syntax fails at the door, before anything is derived; what needs the arm fails when it is built
    for kw, field in (({"at": "q=1,,2"}, "at"), ({"at": "equilibrium:x"}, "at"), ({"actuated": "1,x"}, "actuated"),
                      ({"actuated": "2,2"}, "actuated"), ({"sensed": "q1,speed"}, "sensed"), ({"sensed": ""}, "sensed"),
                      ({"sets": ["m2"]}, "set"), ({"params": {"m2": "heavy"}}, "params")):
        with pytest.raises(InputError) as e:
            Request("pendubot", **kw)
        assert e.value.field == field, kw
    with pytest.raises(InputError, match="joint 3 does not exist"):
        analyze_request(Request("pendubot", actuated="3"))
    with pytest.raises(InputError, match="3 coordinates, the arm has 2 joints"):
        analyze_request(Request("pendubot", at="q=0,0,0"))


@pytest.mark.parametrize("target", ["scara", "pendubot"])
def test_the_analysis_tree_is_plain_so_the_json_writes_it_as_is(target):
    """analysis_json writes analysis_dict's tree without another plain() pass: that tree is plain already (built-in
    types only, floats at their determined digits then 12), so a second pass changes nothing and the text is
    dumps()' text."""
    from armrank.reports.canonical import analysis_dict, dumps, plain

    a = analyze_request(Request(target))
    tree = analysis_dict(a)
    assert plain(tree) == tree
    assert analysis_json(a) == dumps(tree)

    def kinds(x):
        if isinstance(x, dict):
            return set().union({type(k) for k in x}, *(kinds(v) for v in x.values()))
        if isinstance(x, list):
            return set().union(*(kinds(v) for v in x)) if x else set()
        return {type(x)}

    assert kinds(tree) <= {str, int, float, bool, type(None)}
