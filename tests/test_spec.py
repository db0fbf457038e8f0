"""TOML specs: validation messages (one validator), round trip, --set paths, the CLI's exit 2."""

import glob
import os
import tomllib

import pytest
from conftest import REPO, run_cli

from armrank.core.arms.spec import apply_sets, load_spec, spec_from_dict, spec_to_toml
from armrank.core.errors import InputError

EXAMPLES = sorted(glob.glob(os.path.join(REPO, "core", "examples", "*.toml")))

GOOD = """
name = "two"
kind = "planar"
plane = "vertical"
[[links]]
joint = "R"
mass = 1.0
length = 0.5
[[links]]
joint = "R"
mass = 1.0
length = 0.5
"""


def test_examples_exist_for_each_kind():
    kinds = {load_spec(p).kind for p in EXAMPLES}
    assert kinds == {"planar", "dh"}
    assert any(not all(lk.actuated for lk in load_spec(p).links) for p in EXAMPLES)  # an under-actuated one


@pytest.mark.parametrize("path", EXAMPLES)
def test_round_trip(path):
    s = load_spec(path)
    s2 = spec_from_dict(tomllib.loads(spec_to_toml(s)))
    assert s2 == s


def test_defaults_and_units():
    s = spec_from_dict(tomllib.loads(GOOD))
    assert s.links[0].com == 0.25 and s.links[0].inertia == pytest.approx(1.0 * 0.25 / 12)
    assert (s.angles, s.zero, s.friction_model, s.gravity) == ("relative", "horizontal", "relative", 9.81)


def _err(d):
    with pytest.raises(InputError) as e:
        spec_from_dict(d)
    return e.value


def _links(**kw):
    lk = {"joint": "R", "mass": 1.0, "length": 0.5}
    lk.update(kw)
    return {"kind": "planar", "links": [dict(joint="R", mass=1.0, length=0.5), lk]}


def test_validation_messages():
    e = _err({**_links(), "gravty": 9.81})
    assert e.field == "gravty" and "did you mean 'gravity'" in str(e)
    e = _err(_links(mas=1.0))
    assert e.field == "links.2.mas" and "did you mean 'mass'" in str(e) and "joint, mass, length" in e.allowed
    d = _links()
    del d["links"][1]["mass"]
    e = _err(d)
    assert (e.field, str(e).split(": ")[1].split(" (")[0]) == ("links.2.mass", "missing field")
    e = _err(_links(mass=-1))
    assert e.field == "links.2.mass" and "negative" in str(e) and e.allowed == "> 0 kg"
    e = _err(_links(com=0.7))
    assert e.field == "links.2.com" and "beyond the link" in str(e) and "0 <= com <= 0.5 m" in e.allowed
    e = _err(_links(joint="X"))
    assert e.field == "links.2.joint" and e.allowed == "R, P"
    e = _err(_links(mass="heavy"))
    assert e.field == "links.2.mass" and "not a number" in str(e)
    e = _err(_links(actuated="yes"))
    assert e.field == "links.2.actuated" and e.allowed == "true, false"
    e = _err({**_links(), "plane": "diagonal"})
    assert e.field == "plane" and e.allowed == "vertical, horizontal"
    e = _err({"kind": "dh", "angles": "absolute", "links": [{"joint": "R", "mass": 1}]})
    assert e.field == "angles"
    e = _err({"kind": "dh", "links": [{"joint": "R", "mass": 1, "inertia": [[1, 2, 0], [0, 1, 0], [0, 0, 1]]}]})
    assert e.field == "links.1.inertia" and "symmetric" in str(e)
    e = _err({"kind": "planar", "links": []})
    assert e.field == "links"
    e = _err({"links": [{"joint": "R", "mass": 1, "length": 1}]})
    assert e.field == "kind" and "missing" in str(e)


def test_apply_sets_paths():
    s = spec_from_dict(tomllib.loads(GOOD))
    t = apply_sets(s, {"links.2.friction": "0.1", "gravity": "0", "plane": "horizontal", "m1": "2.5", "links.1.actuated": "false"})
    assert (t.links[1].friction, t.gravity, t.plane, t.links[0].mass, t.links[0].actuated) == (0.1, 0.0, "horizontal", 2.5, False)
    assert s.links[1].friction == 0.0  # the original is untouched
    t = apply_sets(s, {"l2": "1.0"})  # com follows the length
    assert (t.links[1].length, t.links[1].com) == (1.0, 0.5)
    for sets, field in (({"links.3.mass": "1"}, "set links.3.mass"), ({"links.1.mas": "1"}, "set links.1.mas"),
                        ({"gravty": "1"}, "set gravty"), ({"links.1.mass": "-2"}, "set links.1.mass"),
                        ({"plane": "sideways"}, "set plane")):
        with pytest.raises(InputError) as e:
            apply_sets(s, sets)
        assert e.value.field == field, (sets, str(e.value))


def _write(tmp_path, text, name="arm.toml"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


BAD = [
    (GOOD.replace("plane =", "plaen ="), "arm.toml: plaen: unknown key; did you mean 'plane'?", "allowed: name, description, kind"),
    (GOOD.replace("mass = 1.0\nlength = 0.5\n[[links]]", "length = 0.5\n[[links]]", 1), "arm.toml: links.1.mass: missing field",
     "allowed: mass in kg"),
    (GOOD.replace("mass = 1.0", "mass = -1.0", 1), "arm.toml: links.1.mass: -1 is negative", "allowed: > 0 kg"),
    (GOOD.replace("length = 0.5\n[[links]]", "length = 0.5\ncom = 0.9\n[[links]]", 1),
     "arm.toml: links.1.com: centre of mass at 0.9 m is beyond the link", "allowed: 0 <= com <= 0.5 m"),
    (GOOD.replace('joint = "R"', 'joint = "Q"', 1), "arm.toml: links.1.joint: 'Q' is not allowed", "allowed: R, P"),
    (GOOD.replace('kind = "planar"', 'kind = planar'), "arm.toml: TOML syntax error", "line 3, column 8"),
]


@pytest.mark.parametrize("text, needle, allowed", BAD)
def test_cli_bad_spec_exits_2(tmp_path, text, needle, allowed):
    r = run_cli("analyze", _write(tmp_path, text))
    assert r.returncode == 2, r.stdout + r.stderr
    assert needle in r.stderr and allowed in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_cli_analyze_spec_file_and_set(tmp_path):
    import json

    p = _write(tmp_path, GOOD)
    r = run_cli("analyze", p, "--format", "json", "--set", "links.2.actuated=false", "--set", "links.2.friction=0.2")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["arm"]["kind"] == "derived" and d["actuated"] == [1]
    assert d["arm"]["parameters"]["b2"] == 0.2
    r = run_cli("analyze", p, "--set", "links.9.mass=1")
    assert r.returncode == 2 and "--set links.9.mass: link 9 does not exist (allowed: 1..2)" in r.stderr
    r = run_cli("analyze", p, "--n", "3")
    assert r.returncode == 2 and "--n" in r.stderr
