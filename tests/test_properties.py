"""Property tests (Hypothesis): invariants every valid arm must satisfy."""

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from armrank.core.analysis.analyze import analyze
from armrank.core.arms.presets import build_preset
from armrank.core.model.io import IO
from armrank.core.operating.point import operating_point
from armrank.reports.canonical import analysis_dict, analysis_json, plain

_MODELS = {n: build_preset("hao", n) for n in (1, 2, 3)}


@st.composite
def hao_arms(draw):
    n = draw(st.integers(1, 3))
    m = _MODELS[n]
    vals = {}
    for s in m.params:
        if s.name == "g":
            vals["g"] = draw(st.sampled_from([9.81, -9.81, 0.0]))
        else:
            vals[s.name] = draw(st.floats(0.05, 2.0))
    q = draw(st.lists(st.floats(-3.0, 3.0), min_size=n, max_size=n))
    return m.with_params(vals), np.array(q)


SETTINGS = settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(hao_arms())
def test_fully_actuated_reference_is_controllable_and_observable(arm):
    m, q = arm
    io = IO.default(m.n)
    a = analyze(m, operating_point(m, q, io), io)
    ref = a.techniques["reference"]
    assert ref.controllability.full
    assert ref.observability.full  # all joint positions measured


@SETTINGS
@given(hao_arms())
def test_reference_matches_central_differences(arm):
    m, q = arm
    io = IO.default(m.n)
    op = operating_point(m, q, io)
    ref = analyze(m, op, io).techniques["reference"]
    n = m.n

    def f(z, u):
        return np.concatenate([z[n:], m.accel(z[:n], z[n:], u)])

    z0 = np.concatenate([q, np.zeros(n)])
    h = 1e-6
    A = np.column_stack([(f(z0 + h * e, op.u) - f(z0 - h * e, op.u)) / (2 * h) for e in np.eye(2 * n)])
    scale = max(1.0, np.abs(A).max())
    np.testing.assert_allclose(ref.A0, A, atol=1e-5 * scale)


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
@SETTINGS
@given(hao_arms(), st.floats(0.1, 10.0))
def test_scaling_masses_and_inertias_keeps_verdicts(arm, k):
    m, q = arm
    io = IO([0], ["q1"])  # under-actuated, one sensor: verdicts can go either way
    a = analyze(m, operating_point(m, q, io), io)
    scaled = m.with_params({s.name: v * k for s, v in m.params.items() if s.name[0] in "mJ"})
    b = analyze(scaled, operating_point(scaled, q, io), io)
    for tid in a.techniques:
        ra, rb = a.techniques[tid], b.techniques[tid]
        if ra.applicable:
            assert ra.controllability.full == rb.controllability.full, tid
            assert ra.observability.full == rb.observability.full, tid


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
@SETTINGS
@given(hao_arms())
def test_json_round_trips(arm):
    m, q = arm
    io = IO.default(m.n)
    a = analyze(m, operating_point(m, q, io), io)
    text = analysis_json(a)
    assert json.loads(text) == json.loads(json.dumps(plain(analysis_dict(a)), sort_keys=True))
    assert json.dumps(json.loads(text), sort_keys=True, indent=2, ensure_ascii=False) + "\n" == text
