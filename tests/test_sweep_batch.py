"""Decide in batch, escalate the few (core/sweep/escalate.py), and the .npz grid file (core/sweep/gridarrays.py)."""

from __future__ import annotations

import io
import json
import math
import zipfile

import numpy as np
import pytest

from armrank.core.analysis.request import Request
from armrank.core.errors import InputError
from armrank.core.linear.rank import DECIDER
from armrank.core.sweep.escalate import KALMAN_BOUND, kalman_clear
from armrank.core.sweep.evaluate import evaluate_chunk
from armrank.core.sweep.grid import SweepOptions, parse_over
from armrank.core.sweep.gridarrays import from_arrays, load_npz
from armrank.core.sweep.gridfile import result_from_dict
from armrank.core.sweep.models import model_for
from armrank.core.sweep.run import run_sweep
from armrank.reports.sweep import render_sweep_html, sweep_json, sweep_npz


def _both(recipe: Request, overs: list[str], opts: SweepOptions):
    """The pointwise analyses and the batched path that escalates only the unclear points, on one chunk."""
    m = model_for(recipe)
    axes = [parse_over(o, m) for o in overs]
    idx = list(range(int(np.prod([len(a.values) for a in axes]))))
    escalating = SweepOptions(opts.techniques, opts.metrics, opts.hold, staircase="unclear")
    return evaluate_chunk(recipe, axes, opts, idx, batched=False), evaluate_chunk(recipe, axes, escalating, idx, batched=True)


def _tests(points):
    for _, p in points:
        for tid, t in (p.techniques or {}).items():
            for kind in ("controllability", "observability"):
                x = getattr(t, kind)
                if x is not None:
                    yield (tuple(p.index), tid, kind), x


def _compare(pointwise, batched) -> dict[str, int]:
    """Same verdicts and ranks at every test of every point; the margins to 1e-9; the staircase's margin equal where
    the batched path ran it.  Counts of how each batched verdict was decided."""
    a, b = dict(_tests(pointwise)), dict(_tests(batched))
    assert a.keys() == b.keys() and a
    counts = {DECIDER: 0, KALMAN_BOUND: 0, "lost": 0}
    for k, x in a.items():
        y = b[k]
        assert (x.full, x.rank) == (y.full, y.rank), k
        assert y.sigma_min == pytest.approx(x.sigma_min, rel=1e-9, abs=1e-12), k
        assert y.pbh == pytest.approx(x.pbh, rel=1e-9, abs=1e-12), k
        assert y.method in (DECIDER, KALMAN_BOUND), k
        if y.method == DECIDER:
            assert y.staircase == pytest.approx(x.staircase, rel=1e-9, abs=1e-12), k
        else:
            assert y.staircase is None and y.full and x.method == DECIDER, k  # the staircase would have said full
        counts[y.method] += 1
        counts["lost"] += not y.full
    return counts


def test_batched_verdicts_equal_pointwise_where_rank_is_lost():
    """The Pendubot on its family of equilibria (joint 1 driven): controllability is lost where link 1 is horizontal
    (q1 = +-pi/2, on the grid), and the fully actuated 2R arm with the end effector measured, whose observability is
    lost on the singular lines in a horizontal plane.  Every lost rank is escalated to the staircase; the clear
    points are decided in batch."""
    c = _compare(*_both(Request.parse("pendubot", actuated="1"), ["q1=-pi:pi:13"], SweepOptions(techniques=("reference", "linear"))))
    assert c["lost"] >= 4 and c[DECIDER] >= c["lost"] and c[KALMAN_BOUND] > 0, c
    recipe = Request("planar-chain", n=2, sets={"g": "0"}, sensed="ee")
    c = _compare(*_both(recipe, ["q1=-pi:pi:5", "q2=0,0.7,pi"], SweepOptions(techniques=("reference", "linearization"))))
    assert c["lost"] >= 10 and c[KALMAN_BOUND] > 0, c


def test_margins_near_the_tolerance_escalate_and_keep_full_rank():
    """A 3-link chain driven at joint 1 only: full rank everywhere (exact ranks, tests/test_properties.py), but its
    Kalman matrix is too ill-conditioned for the bound to make it clear, so every verdict goes to the staircase,
    which says full rank as the pointwise test does."""
    recipe = Request("planar-chain", n=3, actuated="1")
    pointwise, batched = _both(recipe, ["q2=-1:1:3", "q3=0.3,1.1"], SweepOptions(techniques=("reference",),
                                                                              metrics=("controllability",), hold="any"))
    c = _compare(pointwise, batched)
    assert c[DECIDER] == 6 and c[KALMAN_BOUND] == 0 and c["lost"] == 0, c


def test_only_the_requested_rank_test_is_computed(monkeypatch):
    """``--metric controllability`` computes no observability test: no staircase of the dual pair, and at the clear
    points no staircase at all."""
    import armrank.core.sweep.batch as batch

    calls: list[int] = []
    real = batch.staircase_stack
    monkeypatch.setattr(batch, "staircase_stack", lambda A, B: calls.append(len(A)) or real(A, B))
    res = run_sweep(Request("planar-chain", n=2), ["q1=-pi:pi:7", "q2=-pi:pi:7"],
                    SweepOptions(techniques=("reference",), metrics=("controllability",), staircase="unclear"))
    assert sum(calls) == 0 and res.done == 49
    assert all(p.techniques["reference"].observability is None for p in res.points)  # type: ignore[union-attr,index]
    assert {p.techniques["reference"].controllability.method for p in res.points} == {KALMAN_BOUND}  # type: ignore[union-attr,index]


def test_kalman_bound_is_not_clear_at_an_uncontrollable_pair():
    """The rule itself: a pair with an uncontrollable mode is never clear; a well-conditioned one is; a NaN is not."""
    A = np.array([[[0.0, 1.0], [-2.0, -0.3]], [[1.0, 0.0], [0.0, 2.0]], [[0.0, 1.0], [-2.0, -0.3]]])
    B = np.array([[[0.0], [1.0]], [[1.0], [0.0]], [[np.nan], [1.0]]])
    K = np.concatenate([B, A @ B], axis=2)
    sv = np.full((3, 2), np.nan)
    sv[:2] = np.linalg.svd(K[:2], compute_uv=False)
    assert kalman_clear(A, B, sv[:, 1], sv[:, 0]).tolist() == [True, False, False]


# --- the .npz grid file --------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def grid():
    """A Pendubot sweep with a parameter axis, points that are not equilibria (no verdicts), an inapplicable technique
    (the linear technique is all-rotational only: here it applies; modified_linear at the origin too) and both tests."""
    return run_sweep(Request("pendubot"), ["q1=-pi:pi:9", "m2=0.2,0.5"], SweepOptions(staircase="unclear"))


def _npz_result(res):
    return from_arrays(load_npz(sweep_npz(res)))


def test_npz_reads_back_as_the_json_does(grid):
    from_json = result_from_dict(json.loads(sweep_json(grid)))
    from_npz = _npz_result(grid)
    assert from_npz.shape == from_json.shape == (9, 2) and from_npz.done == from_json.done == grid.done
    assert [a.name for a in from_npz.axes] == ["q1", "m2"]
    for a, b, c in zip(from_json.points, from_npz.points, grid.points, strict=True):
        assert (a is None) == (b is None) == (c is None)
        if a is None:
            continue
        assert (a.index, a.equilibrium, a.solved_passive) == (b.index, b.equilibrium, b.solved_passive)
        assert np.array_equal(a.q, b.q) and np.array_equal(a.u, b.u)  # the JSON's numbers, to the bit
        assert np.allclose(b.q, c.q, rtol=1e-11, atol=0)
        assert b.techniques == a.techniques  # every verdict, rank, method and margin, as the JSON has them
        assert b.lel_sigma_min == a.lel_sigma_min
    a, b = render_sweep_html(from_json), render_sweep_html(from_npz)
    i = next((k for k, (x, y) in enumerate(zip(a, b, strict=False)) if x != y), None)
    assert a == b, (a[i - 400 : i + 100], b[i - 400 : i + 100]) if i is not None else len(a) - len(b)  # the same report


def test_cli_writes_and_reports_an_npz(tmp_path):
    from click.testing import CliRunner

    from armrank.cli.main import cli

    r = CliRunner()
    for suffix in ("json", "npz"):
        out = r.invoke(cli, ["sweep", "pendubot", "--over", "q1=-pi:pi:7", "-o", str(tmp_path / f"g.{suffix}")])
        assert out.exit_code == 0, out.output
        rep = r.invoke(cli, ["report", str(tmp_path / f"g.{suffix}"), "-o", str(tmp_path / f"r-{suffix}.html")])
        assert rep.exit_code == 0, rep.output
    assert (tmp_path / "r-json.html").read_bytes() == (tmp_path / "r-npz.html").read_bytes()
    bad = r.invoke(cli, ["sweep", "pendubot", "--over", "q1=0,1", "-o", str(tmp_path / "g.npy")])
    assert bad.exit_code == 2 and ".npz" in bad.output


def _rezip(arrays: dict[str, np.ndarray], **kw) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays, **kw)
    return buf.getvalue()


def _arrays(res) -> dict[str, np.ndarray]:
    return load_npz(sweep_npz(res))


@pytest.mark.parametrize("edit, field", [
    (lambda a: a.pop("reference.ctrb_pbh"), "reference.ctrb_pbh"),  # missing
    (lambda a: a.update({"q": a["q"].astype(np.float32).astype(str)}), "q"),  # wrong dtype
    (lambda a: a.update({"computed": a["computed"][:-1]}), "computed"),  # wrong shape
    (lambda a: a.update({"reference.ctrb_rank": a["reference.ctrb_rank"] + 9}), "reference.ctrb_rank"),  # out of range
    (lambda a: a.update({"reference.ctrb_method": a["reference.ctrb_method"] + 5}), "reference.ctrb_method"),
    (lambda a: a["reference.obsv_pbh"].__setitem__(3, -1.0), "reference.obsv_pbh[3]"),  # not a margin
    (lambda a: a.update({"extra": np.zeros(3)}), "extra"),  # an array no grid file has
    (lambda a: a.update({"header": np.array("{}")}), "target"),  # a header that is not a sweep's
])
def test_npz_refuses_a_tampered_file_naming_the_field(grid, edit, field):
    a = _arrays(grid)
    edit(a)
    with pytest.raises(InputError) as e:
        from_arrays(load_npz(_rezip(a)))
    assert e.value.field.startswith("target") and field in f"{e.value.field} {e.value.message}", (e.value.field, e.value.message)


def test_npz_refuses_pickles_bombs_and_non_zips(grid, monkeypatch):
    import armrank.core.sweep.gridarrays as ga

    a = _arrays(grid)
    pickled = _rezip({**a, "header": np.array([{"x": 1}], dtype=object)}, allow_pickle=True)
    with pytest.raises(InputError, match="not a plain typed array"):
        load_npz(pickled)
    with pytest.raises(InputError, match="not an .npz"):
        load_npz(b"PK\x03\x04 nothing")
    monkeypatch.setattr(ga, "NPZ_MAX_MEMBER_BYTES", 1000)  # an array that inflates past the cap is not inflated
    with pytest.raises(InputError, match="inflates to"):
        load_npz(_rezip({**a, "q": np.zeros((4000,))}))
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("notes.txt", "hello")
    with pytest.raises(InputError, match="not an .npy array"):
        load_npz(buf.getvalue())


def test_a_version_1_grid_file_still_reads(grid):
    d = json.loads(sweep_json(grid))
    d["schema"] = "armrank.sweep/1"
    assert result_from_dict(d).done == grid.done
    d["schema"] = "armrank.sweep/3"
    with pytest.raises(InputError, match="not an armrank sweep"):
        result_from_dict(d)


def test_npz_keeps_non_finite_free_margins_and_nans_for_absent_ones(grid):
    a = _arrays(grid)
    rec = a["reference.ctrb"]
    assert rec.any() and np.isfinite(a["reference.ctrb_pbh"][rec]).all()
    assert np.isnan(a["reference.ctrb_tau"]).all()  # no --metric distance: never computed
    ran = ~np.isnan(a["reference.ctrb_staircase"])
    methods = a["methods"].tolist()
    assert {methods[k] for k in a["reference.ctrb_method"][rec & ran]} <= {DECIDER}
    assert all(math.isfinite(v) for v in a["q"][a["computed"]].ravel())


def test_npz_rounding_is_the_json_rounding_bit_for_bit():
    from armrank.reports.canonical import number as _num
    from armrank.reports.sweep import rounded

    rng = np.random.default_rng(25)
    x = np.concatenate([rng.normal(size=20000) * 10.0 ** rng.integers(-25, 25, 20000), rng.uniform(-4, 4, 20000),
                        np.linspace(-np.pi, np.pi, 181), [0.0, -0.0, 1.0, 10.0, 1e-30, 1e30, 0.5, 2.5e-15, 1e12, 0.1 + 0.2,
                                                          999999999999.5, 1.0000000000005, 123456789012.5]])
    want = np.array([_num(v) for v in x.tolist()], dtype=float)
    assert rounded(x).view(np.int64).tolist() == want.view(np.int64).tolist()
    assert np.isnan(rounded(np.array([np.nan, 1.0])))[0]


def test_the_api_decides_as_the_command_line_and_names_a_wrong_rule():
    import armrank
    from armrank.core.errors import InputError

    fast = armrank.sweep("two-link", "q2=-pi/2:pi/2:3")
    every = armrank.sweep("two-link", "q2=-pi/2:pi/2:3", staircase="every")
    assert [p.techniques["reference"].controllability.method for p in fast.points] == ["kalman bound"] * 3
    assert [p.techniques["reference"].controllability.method for p in every.points] == ["staircase"] * 3
    assert [p.techniques["reference"].controllability.full for p in fast.points] == \
        [p.techniques["reference"].controllability.full for p in every.points]
    with pytest.raises(InputError, match=r"staircase.*allowed: every, unclear"):
        armrank.sweep("two-link", "q2=0:1:2", staircase="sometimes")
