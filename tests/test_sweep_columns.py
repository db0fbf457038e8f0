"""A sweep's points held as columns (core/sweep/points.py) against the records the batched path made before.

``evaluate_chunk_columns(..., columns=False)`` makes one record per point, the old path; every grid here is run both
ways and its grid JSON, ``.npz`` and HTML report compared byte for byte, and each point field by field: grids with
rank-losing points (the Pendubot's family, observability lost on the 2R's singular lines), friction (``A22 != 0``),
points that are not equilibria (``hold="any"``), parameter axes (one column block per model), the distance metric,
and a technique that does not apply (its points are records, beside the columns of the others).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from armrank.core.analysis.request import Request
from armrank.core.linear.rank import DECIDER
from armrank.core.sweep.escalate import KALMAN_BOUND
from armrank.core.sweep.evaluate import evaluate_chunk_columns
from armrank.core.sweep.grid import SweepOptions, SweepResult, parse_over
from armrank.core.sweep.gridarrays import from_arrays, load_npz
from armrank.core.sweep.models import model_for
from armrank.core.sweep.points import GridPoints
from armrank.core.sweep.run import run_sweep
from armrank.reports.sweep import render_sweep_html, sweep_json, sweep_npz

UNCLEAR = SweepOptions(staircase="unclear")
CASES = {
    "pendubot family": (Request.parse("pendubot", actuated="1"), ["q1=-pi:pi:13"],
                        SweepOptions(techniques=("reference", "linear"), staircase="unclear")),
    "2R horizontal, ee sensed": (Request("planar-chain", n=2, sets={"g": "0"}, sensed="ee"), ["q1=-pi:pi:5", "q2=0,0.7,pi"], UNCLEAR),
    "2R with friction": (Request("planar-chain", n=2, sets={"links.1.friction": "0.3", "links.2.friction": "0.1"}),
                         ["q1=-pi:pi:9", "q2=-pi:pi:9"], UNCLEAR),
    "2R staircase every": (Request("planar-chain", n=2), ["q1=-pi:pi:7", "q2=-pi:pi:7"], SweepOptions(staircase="every")),
    "pendubot moving": (Request("pendubot"), ["q1=-pi:pi:5", "q2=-pi:pi:5"], SweepOptions(staircase="unclear", hold="any")),
    "two-link masses": (Request("two-link"), ["q2=-pi:pi:7", "m2=0.5,1,2"], UNCLEAR),
    "scara (linear does not apply)": (Request("scara"), ["q2=-pi:pi:9"], UNCLEAR),
    "3-link distance": (Request("planar-chain", n=3), ["q2=-pi:pi:3"],
                        SweepOptions(metrics=("controllability", "observability", "distance"), staircase="unclear")),
}


def _result(recipe: Request, overs: list[str], opts: SweepOptions, columns: bool) -> SweepResult:
    """The sweep run in this process (its chunks as :func:`run_sweep` runs them), then its points again through the
    chunked evaluation with columns on or off, in two chunks (so a result holds more than one block)."""
    res = run_sweep(recipe, overs, opts)
    m = model_for(res.request)
    axes = [parse_over(o, m) for o in overs]
    total = len(res.points)
    pts = GridPoints(total)
    for part in (list(range(0, total // 2)), list(range(total // 2, total))):
        pts.put(evaluate_chunk_columns(res.request, axes, opts, part, columns=columns))
    res.points = pts
    return res


@pytest.mark.parametrize("case", list(CASES))
def test_columns_give_the_bytes_of_the_records(case):
    recipe, overs, opts = CASES[case]
    cols, recs = _result(recipe, overs, opts, True), _result(recipe, overs, opts, False)
    assert not recs.points.columns()  # the old path: one record per point
    assert sweep_json(cols) == sweep_json(recs)
    assert sweep_npz(cols) == sweep_npz(recs)
    assert render_sweep_html(cols, created="t") == render_sweep_html(recs, created="t")
    assert cols.points == recs.points and cols.done == recs.done == len(recs.points)
    for key, tid in (("ctrb_pbh", "reference"), ("ctrb_sigma_min", "reference"), ("ctrb_full", "reference"),
                     ("obsv_staircase", "reference"), ("equilibrium", None), ("lel_sigma_min", None)):
        assert np.array_equal(cols.grid(key, tid), recs.grid(key, tid), equal_nan=True), key
    # and the .npz read back gives the same grid file
    assert sweep_json(from_arrays(load_npz(sweep_npz(cols)))) == sweep_json(cols)


def test_the_fast_path_keeps_its_points_as_columns():
    """The 2R sweep of the benchmark: every point in columns, none made as records while it runs; reading a point
    makes its records, the same as iterating."""
    res = run_sweep(Request("planar-chain", n=2), ["q1=-pi:pi:21", "q2=-pi:pi:21"],
                    SweepOptions(techniques=("reference",), metrics=("controllability",), staircase="unclear"))
    assert sum(len(c) for c in res.points.columns()) == 441 and not list(res.points.records())
    listed = list(res.points)
    assert res.points == [res.points[i] for i in range(441)] and res.points == listed
    assert res.points[-1].index == listed[-1].index == [20, 20] and res.points[2:4][1].index == [0, 3]
    t = listed[220].techniques["reference"].controllability
    assert t.method == KALMAN_BOUND and t.full and t.rank == 4 and t.staircase is None and t.pbh > 0
    assert listed[220].index == [10, 10] and listed[220].q.tolist() == [0.0, 0.0]


def test_a_record_set_over_a_column_point_is_read_and_written():
    """``points[i] = record`` replaces the column point (a grid read back, a caller's edit): the JSON and ``.npz``
    then hold the record there, and the methods' codes are numbered in grid order over records and columns alike."""
    opts = SweepOptions(techniques=("reference",), metrics=("controllability",), staircase="unclear")
    res = run_sweep(Request("planar-chain", n=2), ["q1=-pi:pi:5", "q2=-pi:pi:5"], opts)
    listed = list(res.points)
    p = listed[3]
    tm = p.techniques["reference"].controllability
    edited = type(p)(p.index, p.q, p.u, p.equilibrium, p.solved_passive, p.lel_sigma_min,
                     {"reference": type(p.techniques["reference"])(True, None, type(tm)(True, 4, DECIDER, tm.sigma_min, tm.pbh, 0.25))})
    res.points[3] = edited
    res.points[-1] = None
    plain = SweepResult(res.request, res.model_name, res.n, res.axes, res.options, res.at, res.actuated, res.sensed,
                        listed[:3] + [edited] + listed[4:-1] + [None])
    assert res.done == 24 and res.points[3] is edited and res.points[24] is None
    assert sweep_json(res) == sweep_json(plain) and sweep_npz(res) == sweep_npz(plain)
    a = load_npz(sweep_npz(res))
    assert a["methods"].tolist() == [KALMAN_BOUND, DECIDER]  # the first point is decided in batch, the fourth by its staircase
    assert a["reference.ctrb_staircase"][3] == 0.25 and math.isnan(a["reference.ctrb_staircase"][4])


def test_npz_of_a_sweep_whose_technique_never_applies():
    """The SCARA's prismatic joint: the linear technique applies at no point, so its test columns are empty; the
    ``.npz`` is written (it raised a ValueError before) and reads back as the JSON."""
    res = run_sweep(Request("scara"), ["q2=-pi:pi:5"], SweepOptions(techniques=("reference", "linear"), staircase="unclear"))
    assert not any(p.techniques["linear"].applicable for p in res.points)
    a = load_npz(sweep_npz(res))
    assert not a["linear.ctrb"].any() and a["reference.ctrb"].all()
    assert sweep_json(from_arrays(a)) == sweep_json(res)


def test_json_from_columns_with_a_number_that_is_not_finite():
    """The JSON writes a non-finite number as text (``"inf"``); the vectorized rounding of the columns does not, so a
    block holding one is written from its records: the same text as a grid of records."""
    res = run_sweep(Request("planar-chain", n=2), ["q1=-pi:pi:3", "q2=-pi:pi:3"], UNCLEAR)
    [block] = res.points.columns()
    block.lel[4] = np.inf  # the end effector's Jacobian, where a model would give a non-finite number
    plain = SweepResult(res.request, res.model_name, res.n, res.axes, res.options, res.at, res.actuated, res.sensed, list(res.points))
    text = sweep_json(res)
    assert '"lel_sigma_min":"inf"' in text and text == sweep_json(plain)
