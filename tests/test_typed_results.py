"""Typed sub-results and explicit rank options (issue 23, "One contract").

A rank test's details are frozen records (core/linear/details.py) that the canonical JSON writes under the keys it
always had; the switches that sweeps and the input-precision probe flip are a ``RankOptions`` passed at the call.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import pytest

from armrank.core.analysis.pipeline import Request, analyze_request
from armrank.core.linear import details as det
from armrank.core.linear.options import DEFAULT, SWEEP, RankOptions
from armrank.core.linear.registry import REGISTRY
from armrank.core.model.io import IO
from armrank.core.operating.point import parse_at
from armrank.reports.canonical import details_dict, report_json

GOLDEN = Path(__file__).parent / "golden"
RENAMED = {"dim": "{subspace}_dim", "modes": "{modes}"}  # the only fields whose JSON key depends on the test's kind
NOT_WRITTEN = {det.Distance: {"evaluations", "tests"}}  # a minimiser's cost, not a result


def _keys(cls, kind: str) -> set[str]:
    subspace = "controllable" if kind == "controllability" else "observable"
    modes = "uncontrollable_modes" if kind == "controllability" else "unobservable_modes"
    names = {f.name for f in dataclasses.fields(cls)} - NOT_WRITTEN.get(cls, set())
    return {RENAMED.get(n, n).format(subspace=subspace, modes=modes) for n in names}


@pytest.fixture(scope="module")
def at_input():
    """The pendubot at the float64 value of pi/2: every record present somewhere (extended runs, a verdict lost at
    the input's precision with the one before it, modes moved, distance brackets)."""
    return analyze_request(Request("pendubot", at="q=1.5707963267948966,0"))


def test_every_field_of_every_record_is_written(at_input):
    """The serializer is explicit per record: a field added to a record and not to the JSON fails here."""
    seen = set()
    for r in at_input.techniques.values():
        for t in r.tests():
            d, out = t.details, details_dict(t.details, t.kind)
            assert set(out) == {f.name for f in dataclasses.fields(det.RankDetails) if getattr(d, f.name) is not None}
            for name, cls in (("staircase", det.StaircaseTest), ("pbh", det.Pbh), ("kalman_svd", det.KalmanTest),
                              ("distance", det.Distance)):
                assert set(out[name]) == _keys(cls, t.kind), name
                seen.add(name)
            if d.extended is not None and d.extended.runs is not None:
                assert set(out["extended"]) == _keys(det.Extended, t.kind)
                assert all(set(x) == _keys(det.ExtendedRun, t.kind) for x in out["extended"]["runs"])
                seen.add("extended")
            if d.input_precision is not None and d.input_precision.before is not None:
                assert set(out["input_precision"]) == _keys(det.InputPrecision, t.kind)
                assert out["input_precision"]["before"] == {"rank": 4, "decision": d.input_precision.before.decision}
                seen.add("input_precision")
            if d.modes_moved is not None:
                assert all(set(m) == _keys(det.MovedMode, t.kind) for m in out["modes_moved"])
                seen.add("modes_moved")
    assert seen == {"staircase", "pbh", "kalman_svd", "distance", "extended", "input_precision", "modes_moved"}


def test_a_verdict_lost_at_the_input_precision_is_a_new_record(at_input):
    """The reference's controllability at the float64 pi/2: 50 digits decide rank 4 of the pair as evaluated (float64
    said 2), the input's 16 digits lose mode 0 (rank 2): the typed record and its JSON say the same."""
    c = at_input.techniques["reference"].controllability
    ip = c.details.input_precision
    assert (c.rank, c.full, c.details.decision, c.details.decided_by) == (2, False, "deficient at the input's precision",
                                                                           "input precision")
    assert ip is not None and ip.before == det.PriorVerdict(4, "decided at 50 digits") and not ip.holds and ip.proved
    assert ip.dim == 2 and ip.modes == [[0.0, 0.0]] and ip.inexact[0] == "q1" and "q2" not in ip.inexact
    assert [m.states for m in c.details.modes_moved or []] == [[2, 3]]  # dq1 and dq2
    js = json.loads(report_json([at_input]))["techniques"]["reference"]["controllability"]["details"]
    assert js["input_precision"]["controllable_dim"] == 2 and js["input_precision"]["uncontrollable_modes"] == [[0, 0]]
    assert js["extended"]["runs"][0]["controllable_dim"] == 4 and js["modes_moved"] == [{"eigenvalue": [0, 0], "states": [2, 3]}]
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.details.decision = "float64 staircase"  # type: ignore[misc]


def test_the_golden_json_is_the_typed_records_serialized():
    """paper.json's rank-test details, field by field, are the records of a fresh analysis serialized (the byte
    comparison is tests/test_reports.py::test_golden[json])."""
    from armrank.reports.canonical import determined

    golden = json.loads((GOLDEN / "paper.json").read_text(encoding="utf-8"))
    analyses = [analyze_request(Request(name)) for name in ("scara", "two-link")]
    for a, g in zip(analyses, golden["analyses"], strict=True):
        for tid, r in a.techniques.items():
            for t in r.tests() if r.applicable else ():
                path = ("techniques", tid, t.kind, "details")
                assert determined(details_dict(t.details, t.kind), path) == g["techniques"][tid][t.kind]["details"]


def test_bare_kalman_test_has_empty_details():
    import numpy as np

    from armrank.core.linear.rank import svd_rank

    t = svd_rank(np.eye(2), 2, "controllability")
    assert t.details == det.RankDetails() and details_dict(t.details, t.kind) == {} and t.decided


# -- explicit options --------------------------------------------------------------------------------------------


def _pendubot_point(at: str):
    import armrank

    m = armrank.load("pendubot")
    io = IO([0], ["q1", "q2"])
    return m, parse_at(at, m, io), io


def test_sweep_options_give_float64_decisions_at_a_sweep_point():
    """The pendubot at q = (pi/2, 0), motor 1: float64 cannot settle controllability of the techniques whose B0 keeps
    W's coupling (its staircase and Kalman rank disagree).  With ``SWEEP`` (what every sweep point runs) the verdict
    is float64's, undecided, rank 2, no distance; by default 50 digits confirm it.  The numbers are those the former
    ContextVars ``float64_only()`` and ``distance.skipped()`` gave at this point."""
    m, pt, io = _pendubot_point("q=pi/2,0")
    want = {"linearization": (2, False, "undecided"), "linear": (2, False, "undecided"),
            "modified_linear": (4, True, "float64 staircase"), "reference": (2, False, "undecided")}
    for t in REGISTRY:
        c, o = t.run(m, pt, io, options=SWEEP).tests()
        assert (c.rank, c.full, c.details.decision) == want[t.id], t.id
        assert (o.rank, o.full, o.details.decision) == (4, True, "float64 staircase"), t.id
        assert c.details.distance is None and o.details.distance is None and c.details.pbh is not None
    ref = REGISTRY[-1].run(m, pt, io)
    assert ref.controllability.details.decision == "confirmed at 50 digits" and ref.controllability.details.distance is not None
    assert ref.controllability.rank == 2
    # one option at a time: the distance alone, extended precision alone
    only_f64 = REGISTRY[-1].run(m, pt, io, options=RankOptions(float64_only=True)).controllability
    assert only_f64.details.decision == "undecided" and only_f64.details.distance is not None
    no_dist = REGISTRY[-1].run(m, pt, io, options=RankOptions(distance=False)).controllability
    assert no_dist.details.decision == "confirmed at 50 digits" and no_dist.details.distance is None
    assert RankOptions() == DEFAULT and not DEFAULT.float64_only and DEFAULT.distance


def test_a_sweep_records_what_the_sweep_options_decide():
    """The pointwise sweep of that point (the path the batched one is tested against) records the same verdicts and
    margins as the techniques run with ``SWEEP``: the sweep sets nothing else."""
    from armrank.core.analysis.request import Request
    from armrank.core.sweep.evaluate import evaluate_chunk
    from armrank.core.sweep.grid import SweepOptions, parse_over
    from armrank.core.sweep.margins import margins_of
    from armrank.core.sweep.models import model_for

    r = Request("pendubot", actuated="1", sensed="q1,q2", at="q=0,0")
    opts = SweepOptions(hold="any")
    axes = [parse_over(o, model_for(r)) for o in ("q1=1.5707963267948966", "q2=0")]
    [(_, point)] = evaluate_chunk(r, axes, opts, [0], batched=False)
    m, pt, io = _pendubot_point("q=1.5707963267948966,0")
    for t in REGISTRY:
        res = t.run(m, pt, io, options=SWEEP)
        (A, B, D), (c, o) = res.system(), res.tests()
        tp = point.techniques[t.id]
        assert tp.controllability == margins_of(c, A, B, False) and tp.observability == margins_of(o, A, D, True), t.id
    ref = point.techniques["reference"].controllability
    assert (ref.full, ref.rank, ref.pbh) == (False, 2, 0.0) and math.isclose(ref.staircase, 1.0)
