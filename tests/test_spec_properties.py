"""Property tests (Hypothesis) on random valid *spec* arms: planar, n <= 4, mixed R/P joints, both planes.

Each arm is a random spec dict validated by ``armrank.core.arms.spec`` and derived by ``armrank.core.arms.lagrange``.
Models are cached by geometry (joint types, plane, angles, zero, friction model): a new arm of a
known geometry reuses the compiled kernels through ``with_params``, so only the numbers change.

The invariants:

- fully actuated: the reference linearization is controllable (``B0 = [0; W0^-1]`` has rank n in
  the velocity rows and ``A0 B0`` fills the position rows);
- all joint positions sensed: observable (``D0 = [I 0]``, ``D0 A0 = [0 I]``);
- the reference ``A0, B0`` equal central finite differences of ``z' = f(z, u)`` (eq. 19);
- canonical JSON round-trips, and ``diff(a, a)`` reports no change;
- scaling every mass, inertia and friction coefficient by one factor ``k`` multiplies the whole
  equation of motion by ``k`` (same ``A0``, ``B0 / k``), so no verdict changes.  (Friction is scaled
  too: with friction held fixed, the scaled arm is a different system.)
"""

from __future__ import annotations

import json
import math
from contextlib import contextmanager
from unittest import mock

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from armrank.core.analysis.analyze import analyze
from armrank.core.arms.lagrange import derive
from armrank.core.arms.spec import spec_from_dict
from armrank.core.model.io import IO
from armrank.core.operating.point import operating_point
from armrank.reports.canonical import analysis_json, dumps
from armrank.reports.diff import diff_docs, format_diff

SETTINGS = settings(max_examples=25, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

_MODELS: dict = {}


def model_of(spec):
    """The derived model of ``spec``, compiled once per geometry (the numbers are kernel arguments)."""
    key = (tuple(spec.joint_types), spec.plane, spec.angles, spec.zero, spec.friction_model)
    m = derive(spec)
    base = _MODELS.setdefault(key, m)
    return m if base is m else base.with_params({s.name: v for s, v in m.params.items()})


@contextmanager
def linear_only():
    """The techniques and the reference without the symbolic nonlinear tests (accessibility,
    theorem LEL), which the invariants here do not touch and which cost seconds at n = 4."""
    from armrank.core.analysis.analyze import NonlinearTests

    with mock.patch("armrank.core.analysis.analyze.nonlinear_tests", lambda *a, **k: NonlinearTests(None, None)):
        yield


@st.composite
def spec_dicts(draw, max_n: int = 4):
    n = draw(st.integers(1, max_n))
    links = []
    for _ in range(n):
        length = draw(st.floats(0.1, 2.0))
        mass = draw(st.floats(0.05, 5.0))
        lk = {"joint": draw(st.sampled_from(["R", "P"])), "mass": mass, "length": length}
        if draw(st.booleans()):
            lk["com"] = length * draw(st.floats(0.0, 1.0))
        if draw(st.booleans()):  # > 0: a rotating link with com = 0 and no inertia makes W singular (test_honesty.py)
            lk["inertia"] = draw(st.floats(1e-4, 0.5))
        if draw(st.booleans()):
            lk["friction"] = draw(st.floats(0.0, 2.0))
        links.append(lk)
    return {
        "name": "random-arm",
        "kind": "planar",
        "plane": draw(st.sampled_from(["vertical", "horizontal"])),
        "angles": draw(st.sampled_from(["relative", "absolute"])),
        "zero": draw(st.sampled_from(["horizontal", "down", "up"])),
        "friction_model": draw(st.sampled_from(["relative", "absolute"])),
        "gravity": draw(st.sampled_from([9.81, 1.62, 0.0])),
        "links": links,
    }


@st.composite
def arms(draw, max_n: int = 4):
    """A validated spec, its model, and an operating point (angles in rad, slides in m)."""
    d = draw(spec_dicts(max_n))
    spec = spec_from_dict(d)  # every generated dict is valid: the validator must accept it
    m = model_of(spec)
    q = np.array([draw(st.floats(-math.pi, math.pi)) if j == "R" else draw(st.floats(-0.3, 0.3)) for j in spec.joint_types])
    return d, m, q


@st.composite
def io_of(draw, n: int):
    act = sorted(draw(st.sets(st.integers(0, n - 1), max_size=n)))
    outs = [f"q{i + 1}" for i in range(n)] + [f"dq{i + 1}" for i in range(n)]
    sensed = [o for o in outs if o in draw(st.sets(st.sampled_from(outs), min_size=1))]
    return IO(act, sensed)


@SETTINGS
@given(arms())
def test_fully_actuated_reference_is_controllable_and_observable(arm):
    _, m, q = arm
    io = IO.default(m.n)
    with linear_only():
        a = analyze(m, operating_point(m, q, io), io)
    ref = a.techniques["reference"]
    assert ref.applicable, ref.reason
    assert ref.controllability.full, (m.name, m.joint_types, q, ref.controllability.details)
    assert ref.observability.full, (m.joint_types, q, ref.observability.details)
    assert ref.controllability.rank == ref.observability.rank == 2 * m.n


def _f(m, n):
    def f(z, u):
        return np.concatenate([z[n:], m.accel(z[:n], z[n:], u)])

    return f


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
@SETTINGS
@given(arms(), st.data())
def test_reference_matches_central_differences(arm, data):
    _, m, q = arm
    n = m.n
    io = data.draw(io_of(n))
    op = operating_point(m, q, io)
    with linear_only():
        ref = analyze(m, op, io).techniques["reference"]
    f = _f(m, n)
    z0 = np.concatenate([q, np.zeros(n)])
    h = 1e-6
    A = np.column_stack([(f(z0 + h * e, op.u) - f(z0 - h * e, op.u)) / (2 * h) for e in np.eye(2 * n)])
    S = io.input_map(m)  # the generalized forces of the motors (a motor drives its relative rate; README, actuation)
    B = np.column_stack([(f(z0, op.u + h * S[:, c]) - f(z0, op.u - h * S[:, c])) / (2 * h) for c in range(S.shape[1])]) \
        if S.shape[1] else np.zeros((2 * n, 0))
    scale = max(1.0, float(np.abs(A).max()))
    np.testing.assert_allclose(ref.A0, A, rtol=0, atol=1e-5 * scale)
    np.testing.assert_allclose(ref.B0, B.reshape(ref.B0.shape), rtol=0, atol=1e-5 * max(1.0, float(np.abs(B).max(initial=0))))


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
@SETTINGS
@given(arms(), st.data(), st.floats(0.1, 10.0))
def test_scaling_masses_inertias_and_friction_keeps_verdicts(arm, data, k):
    d, m, q = arm
    n = m.n
    io = data.draw(io_of(n))
    s = spec_from_dict(d)
    scaled_d = {**d, "links": [{"joint": lk.joint, "length": lk.length, "com": lk.com, "mass": lk.mass * k,
                                "inertia": lk.inertia * k, "friction": lk.friction * k} for lk in s.links]}
    m2 = model_of(spec_from_dict(scaled_d))
    with linear_only():
        a = analyze(m, operating_point(m, q, io), io)
        b = analyze(m2, operating_point(m2, q, io), io)
    ra, rb = a.techniques["reference"], b.techniques["reference"]
    assert ra.applicable and rb.applicable, (ra.reason, rb.reason)
    scale = max(1.0, float(np.abs(ra.A0).max()))
    np.testing.assert_allclose(rb.A0, ra.A0, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(rb.B0 * k, ra.B0, rtol=0, atol=1e-9 * max(1.0, float(np.abs(ra.B0).max(initial=0))))
    for tid in a.techniques:
        x, y = a.techniques[tid], b.techniques[tid]
        assert x.applicable == y.applicable, tid
        if x.applicable:
            assert (x.controllability.rank, x.observability.rank) == (y.controllability.rank, y.observability.rank), \
                (tid, k, x.controllability.details, y.controllability.details)


@settings(SETTINGS, max_examples=8)
@given(arms(max_n=3), st.data())
def test_json_round_trips_and_diff_of_itself_is_empty(arm, data):
    _, m, q = arm
    io = data.draw(io_of(m.n))
    a = analyze(m, operating_point(m, q, io), io)  # the whole analysis, nonlinear tests included
    text = analysis_json(a)
    doc = json.loads(text)
    assert dumps(doc) == text  # canonical form is a fixed point: parse and write back, same bytes
    d = diff_docs(doc, json.loads(text))
    assert not d.changed, format_diff(d)
    assert format_diff(d).startswith("no change")
    assert analysis_json(a) == text  # and the same analysis gives the same bytes


# ---------------------------------------------------------------------------------------------
# random invalid specs through the command line: exit 2, one line naming the field, no traceback

def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def to_toml(d: dict) -> str:
    out = [f"{k} = {_toml(v)}" for k, v in d.items() if k != "links"]
    for lk in d.get("links", []):
        out += ["", "[[links]]"] + [f"{k} = {_toml(v)}" for k, v in lk.items()]
    return "\n".join(out) + "\n"


LINK_BREAKERS = {
    # field: values that must be refused (the message must name links.K.field)
    "mass": [-1.0, -1e-9, math.nan, math.inf, "heavy", True, [1.0]],
    "length": [0.0, -0.5, math.nan, -math.inf, "long", False],
    "com": [-0.01, 99.0, math.nan, "middle"],
    "inertia": [-0.1, math.inf, "big"],
    "friction": [-2.0, math.nan, "sticky"],
    "joint": ["Q", "r", "", 1, "RP"],
    "actuated": ["yes", 1, 0.5],
    "offset": ["sideways", "pi/0", "__import__", math.nan],
    "label": [3, ["a"]],
}
TOP_BREAKERS = {
    "kind": ["spatial", 3, ""],
    "plane": ["diagonal", 0],
    "angles": ["absolut", True],
    "zero": ["left", 1.0],
    "friction_model": ["coulomb"],
    "gravity": [-9.81, math.nan, math.inf, "earth"],
    "sensed": [["q9"], ["x1"], "q1", [1], ["q1", "q1"], ["dq0"]],
    "name": ["", 5],
    "description": [7],
}
TYPOS = {"mass": ["mas", "masss", "Mass"], "length": ["lenght", "len"], "friction": ["frcition"], "inertia": ["inerta"]}
TOP_TYPOS = {"plane": ["plain", "planes"], "gravity": ["gravty"], "links": ["link"], "sensed": ["sensors", "sense"]}


@st.composite
def invalid_specs(draw):
    """A valid spec dict broken in one random place; returns (toml text, field path the message must name)."""
    d = draw(spec_dicts(max_n=3))
    n = len(d["links"])
    how = draw(st.sampled_from(["link", "top", "typo", "toptypo", "missing", "count", "syntax"]))
    if how == "link":
        k = draw(st.integers(0, n - 1))
        f = draw(st.sampled_from(sorted(LINK_BREAKERS)))
        v = draw(st.sampled_from(LINK_BREAKERS[f]))
        if f == "com" and isinstance(v, float) and v > 0:
            v = d["links"][k]["length"] * 1.5
        d["links"][k][f] = v
        return to_toml(d), f"links.{k + 1}.{f}"
    if how == "top":
        f = draw(st.sampled_from(sorted(TOP_BREAKERS)))
        d[f] = draw(st.sampled_from(TOP_BREAKERS[f]))
        return to_toml(d), f
    if how == "typo":
        k = draw(st.integers(0, n - 1))
        f = draw(st.sampled_from(sorted(TYPOS)))
        typo = draw(st.sampled_from(TYPOS[f]))
        d["links"][k][typo] = d["links"][k].pop(f, 1.0)
        return to_toml(d), f"links.{k + 1}.{typo}"
    if how == "toptypo":
        f = draw(st.sampled_from(sorted(TOP_TYPOS)))
        typo = draw(st.sampled_from(TOP_TYPOS[f]))
        d[typo] = d.pop(f, ["q1"])
        return to_toml(d), typo
    if how == "missing":
        k = draw(st.integers(0, n - 1))
        f = draw(st.sampled_from(["joint", "mass", "length"]))
        del d["links"][k][f]
        return to_toml(d), f"links.{k + 1}.{f}"
    if how == "count":
        d["links"] = [] if draw(st.booleans()) else [dict(d["links"][0]) for _ in range(31)]
        return to_toml(d), "links"
    # a TOML syntax error at a known line: a bare word as a value
    lines = to_toml(d).splitlines()
    at = draw(st.integers(0, len(lines) - 1))
    lines.insert(at, "broken = value without quotes")
    return "\n".join(lines) + "\n", f"line {at + 1}, column"


@settings(SETTINGS, max_examples=150)
@given(invalid_specs())
def test_invalid_specs_exit_2_naming_the_field(tmp_path_factory, bad):
    from click.testing import CliRunner

    from armrank.cli.main import cli

    text, field = bad
    p = tmp_path_factory.mktemp("spec") / "arm.toml"
    p.write_text(text)
    r = CliRunner().invoke(cli, ["analyze", str(p), "--format", "json"])
    err = r.stderr
    assert r.exit_code == 2, (r.exit_code, err, r.stdout, text)
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    assert "Traceback" not in err + r.stdout
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("armrank: error: arm.toml"), err
    if field.startswith("line "):
        assert "TOML syntax error" in err and field in err, err
    else:
        assert f"arm.toml: {field}:" in err, (field, err)
        assert "(allowed: " in err or "missing" in err, err
    assert r.stdout == ""


@pytest.mark.parametrize("args, field", [
    (["--actuated", "3"], "--actuated"), (["--actuated", "1,1"], "--actuated"), (["--actuated", "x"], "--actuated"),
    (["--sensed", "q3"], "--sensed"), (["--sensed", "dq"], "--sensed"), (["--sensed", "q1,q1"], "--sensed"),
    (["--at", "q=1"], "--at"), (["--at", "q=nan,0"], "--at"), (["--at", "q=1e999,0"], "--at"), (["--at", "q=__import__,0"], "--at"),
    (["--at", "equilibrium:x"], "--at"), (["--at", "equilibrium:99"], "--at"), (["--at", "somewhere"], "--at"),
    (["--set", "links.1.mass=-1"], "--set links.1.mass"), (["--set", "links.3.mass=1"], "--set links.3.mass"),
    (["--set", "links.1.mass=nan"], "--set links.1.mass"), (["--set", "links.1.com=5"], "--set links.1.com"),
    (["--set", "gravity=-1"], "--set gravity"), (["--set", "nothing"], "--set"), (["--set", "plane=up"], "--set plane"),
    (["--set", "links.x.mass=1"], "--set links.x.mass"), (["--set", "links.1.com.2=1"], "--set links.1.com.2"),
    (["--n", "3"], "--n"), (["--n", "0"], "--n"),
])
def test_invalid_options_on_a_spec_exit_2(tmp_path, args, field):
    from click.testing import CliRunner

    from armrank.cli.main import cli

    p = tmp_path / "arm.toml"
    p.write_text(to_toml({"kind": "planar", "links": [{"joint": "R", "mass": 1.0, "length": 0.5},
                                                      {"joint": "R", "mass": 1.0, "length": 0.5}]}))
    r = CliRunner().invoke(cli, ["analyze", str(p), "--format", "json", *args])
    err = r.stderr
    assert r.exit_code == 2, (args, r.exit_code, err, r.stdout[:300])
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert f"armrank: error: {field}" in err, err
