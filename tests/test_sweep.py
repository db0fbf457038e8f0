"""Sweeps: grid parsing, metrics against direct computation, equilibria, chunking, pool, Dask, CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from armrank.core.analysis.analyze import analyze
from armrank.core.analysis.request import Request
from armrank.core.arms.urdf import planar_chain_urdf
from armrank.core.errors import InputError
from armrank.core.model.io import IO
from armrank.core.model.numeric import planar_chain
from armrank.core.operating.point import operating_point
from armrank.core.sweep.grid import SweepOptions, parse_over
from armrank.core.sweep.margins import pbh_margin
from armrank.core.sweep.roundoff import quantum, to_quantum
from armrank.core.sweep.run import run_sweep
from armrank.reports.canonical import sweep_dict, technique_point_dict

L = 0.3


@pytest.fixture(scope="module")
def p2(tmp_path_factory):
    p = tmp_path_factory.mktemp("urdf") / "p2.urdf"
    p.write_text(planar_chain_urdf(2, l=L))
    return str(p)


def test_parse_over():
    m = planar_chain(3)
    a = parse_over("q2=-pi:pi:5", m)
    assert (a.kind, a.index) == ("q", 1) and np.allclose(a.values, [-math.pi, -math.pi / 2, 0, math.pi / 2, math.pi])
    assert np.array_equal(parse_over("m3=0.1,0.5", m).values, [0.1, 0.5])
    for bad, field in [("q4=0:1:3", "over"), ("zz=0:1:2", "over"), ("q1=0:1", "over q1"), ("q1=0:1:x", "over q1"),
                       ("q1=0:1:0", "over q1"), ("m1=-1,2", "over m1"), ("q1", "over"), ("q1=0:bogus:3", "over q1")]:
        with pytest.raises(InputError) as e:
            parse_over(bad, m)
        assert e.value.field == field, bad


def test_lel_and_observability_maps_of_the_2r_arm(p2):
    opts = SweepOptions(techniques=("reference",))
    res = run_sweep(Request(p2, sensed="ee"), ["q1=-pi/2:pi/2:3", "q2=0:pi:3"], opts)
    assert res.shape == (3, 3) and res.done == 9 and not res.interrupted
    lel = res.grid("lel_sigma_min")
    # the 2R Jacobian is singular at q2 = 0 and pi, for every q1; at q2 = pi/2: l * sqrt((3 - sqrt 5) / 2)
    assert np.abs(lel[:, [0, 2]]).max() < 1e-12
    assert np.allclose(lel[:, 1], L * math.sqrt((3 - math.sqrt(5)) / 2), rtol=1e-12)
    obs = res.grid("obsv_full", "reference")
    # stretched horizontally (q1 = +-pi/2, q2 = 0): gravity adds nothing, the tip is blind to one direction
    assert obs[0, 0] == 0 and obs[2, 0] == 0 and obs[1, 0] == 1 and obs[0, 1] == 1
    assert res.grid("obsv_pbh", "reference")[0, 0] < 1e-12 < res.grid("obsv_pbh", "reference")[1, 1]
    # horizontal plane (no gravity): observability is lost on the whole singular lines
    flat = run_sweep(Request(p2, sets=(("g", "0"),), sensed="ee"), ["q1=-pi/2:pi/2:3", "q2=0:pi:3"], opts)
    assert np.array_equal(flat.grid("obsv_full", "reference"), [[0, 1, 0]] * 3)


def test_margins_equal_a_direct_analysis(p2):
    res = run_sweep(Request(p2, sensed="ee", actuated="1", at="q=0.3,0"), ["m2=0.2,0.6", "q2=0.4,1.1"], SweepOptions(hold="any"))
    from armrank.core.arms.urdf import load_urdf

    base = load_urdf(p2)
    io = IO([0], ["ee"])
    for i, m2 in enumerate([0.2, 0.6]):
        for j, q2 in enumerate([0.4, 1.1]):
            m = base.with_params({"m2": m2})
            a = analyze(m, operating_point(m, np.array([0.3, q2]), io), io)
            for tid, r in a.techniques.items():
                t = res.points[i * 2 + j].techniques[tid]
                assert t.controllability.full == r.controllability.full and t.observability.rank == r.observability.rank
                # written to its error, the Kalman test's tolerance: the analysis JSON's digits of the same value
                tol = r.controllability.tolerance
                assert t.controllability.sigma_min == pytest.approx(to_quantum(float(r.controllability.singular_values[3]), tol),
                                                                    rel=1e-12, abs=quantum(tol))
                assert t.observability.pbh == pytest.approx(pbh_margin(r.A0, r.D0, True), rel=1e-6)
                assert t.controllability.pbh == pytest.approx(pbh_margin(r.A0, r.B0, False), rel=1e-6)
            assert res.points[i * 2 + j].equilibrium is False  # hold=any: a moving arm, flagged
    assert res.grid("ctrb_pbh", "reference")[0, 0] != res.grid("ctrb_pbh", "reference")[1, 0]


def test_pbh_margin_is_zero_exactly_when_uncontrollable():
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    assert pbh_margin(A, np.array([[0.0], [1.0]]), False) > 0.1
    assert pbh_margin(A, np.array([[1.0], [0.0]]), False) < 1e-12
    assert pbh_margin(A, np.array([[1.0, 0.0]]), True) > 0.1
    assert pbh_margin(A, np.array([[0.0, 1.0]]), True) < 1e-12


def test_under_actuated_sweep_follows_the_equilibria(p2):
    """Pendubot-like (joint 1 driven): only points with link 2 vertical can be held."""
    res = run_sweep(Request(p2, actuated="1"), ["q1=-1.2:1.2:7"], SweepOptions(techniques=("reference",)))
    assert any("held only on its equilibria" in s and "solved for X = 0" in s for s in res.notes)
    for p in res.points:
        assert p.equilibrium and p.solved_passive == (abs(p.q[0]) > 0)
        assert abs(math.remainder(p.q[0] + p.q[1], 2 * math.pi)) < 1e-9  # link 2 hangs straight down
        assert p.techniques["reference"].controllability.full
    assert np.all(res.grid("ctrb_pbh", "reference") > 1e-3)
    # both joints on axes: nothing to solve, off-equilibrium points have no verdicts
    both = run_sweep(Request(p2, actuated="1"), ["q1=0,0.5", "q2=-0.5,0"], SweepOptions(techniques=("reference",)))
    eq = both.grid("equilibrium")
    assert np.array_equal(eq, [[0, 1], [1, 0]])
    assert both.points[0].techniques is None and np.isnan(both.grid("ctrb_pbh", "reference")[0, 0])


def test_chunking_and_process_pool_do_not_change_the_result(p2):
    from armrank.reports.sweep import sweep_json

    overs = ["q1=-1:1:4", "q2=-pi:pi:5"]
    opts = SweepOptions(techniques=("linearization", "reference"))
    r = Request(p2, sensed="ee", actuated="1,2")
    one = run_sweep(r, overs, opts)
    tiny = run_sweep(r, overs, opts, chunk=3)
    pool = run_sweep(r, overs, opts, workers=2, chunk=4)
    assert sweep_json(one) == sweep_json(tiny)
    one.workers = pool.workers
    assert sweep_json(one) == sweep_json(pool)


def test_an_interrupted_process_pool_leaves_no_worker_running():
    """Ctrl-C in the parent (here: from the progress callback) keeps the points done and terminates the pool's
    workers (found by the pids their initializer reported, not the executor's private attributes) instead of
    letting them finish the chunks queued for them."""
    import multiprocessing as mp

    def stop(done, total):
        raise KeyboardInterrupt

    res = run_sweep(Request("pendubot"), ["q1=0:1:4000"], SweepOptions(techniques=("reference",), metrics=("controllability",)),
                    workers=2, chunk=20, progress=stop)
    assert res.interrupted and 0 < res.done < 4000
    import time

    deadline = time.monotonic() + 5  # a worker that started too late to be named is stopped by the stop event
    while mp.active_children() and time.monotonic() < deadline:  # (it skips the chunks queued for it) within a chunk
        time.sleep(0.05)
    assert mp.active_children() == []


def test_dask_local_cluster_equals_local(p2):
    distributed = pytest.importorskip("distributed")
    from armrank.reports.sweep import sweep_json

    overs = ["q1=-1:1:3", "q2=0:pi:4"]
    opts = SweepOptions(techniques=("reference", "linear"))
    local = run_sweep(Request(p2, sensed="ee"), overs, opts)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp", host="127.0.0.1",
                                  scheduler_port=0, dashboard_address=None) as cluster:
        remote = run_sweep(Request(p2, sensed="ee"), overs, opts, scheduler=cluster.scheduler_address, chunk=2)
    assert remote.scheduler.startswith("tcp://127.0.0.1")
    remote.scheduler, remote.workers = None, local.workers
    assert sweep_json(remote) == sweep_json(local)


def test_interrupt_keeps_what_is_done(p2):
    calls = []

    def progress(done, total):
        calls.append(done)
        if len(calls) == 2:
            raise KeyboardInterrupt

    res = run_sweep(Request(p2), ["q2=0:1:20"], SweepOptions(techniques=("reference",)), chunk=5, progress=progress)
    assert res.interrupted and res.done == 10 and res.points[10] is None
    d = sweep_dict(res)
    assert d["complete"] is False and d["done"] == 10


def test_symbolic_preset_sweeps_too():
    res = run_sweep(Request("hao", n=2, sensed="ee"), ["q2=0,1"], SweepOptions(techniques=("reference",)))
    lel = res.grid("lel_sigma_min")  # eq. (9) uses absolute angles: q1 = q2 is the stretched arm
    assert lel[0] < 1e-12 < lel[1] and res.done == 2


def test_cli_sweep_writes_grid_and_figures(p2, tmp_path):
    from click.testing import CliRunner

    from armrank.cli.main import cli

    run = CliRunner().invoke
    args = ["sweep", p2, "--over", "q1=-pi:pi:5", "--over", "q2=-pi:pi:5", "--sensed", "ee", "--technique", "reference"]
    out = tmp_path / "s.json"
    r = run(cli, args + ["-o", str(out), "--plot", str(tmp_path / "s.png")])
    assert r.exit_code == 0, r.output
    assert "wrote" in r.output and (tmp_path / "s-lel.png").stat().st_size > 1000
    assert (tmp_path / "s-obsv-reference.png").exists() and (tmp_path / "s-ctrb-reference.png").exists()
    d = json.loads(out.read_text())
    assert d["schema"] == "armrank.sweep/2" and d["shape"] == [5, 5] and d["complete"] is True
    first = out.read_bytes()
    assert run(cli, args + ["-o", str(out)]).exit_code == 0
    assert out.read_bytes() == first  # canonical: same input, same bytes
    for extra, field in [(["--over", "q9=0:1:2"], "--over"), (["--over", "q1=0:1:2", "-o", "x.csv"], "-o"),
                         (["--over", "q1=0:1:2", "--plot", "x.pdf"], "--plot"), (["--over", "q1=0:1:2", "--tip", "nope"], "--tip")]:
        r = run(cli, ["sweep", p2] + extra + (["-o", str(out)] if "-o" not in extra else []))
        assert r.exit_code == 2 and field in r.output and "Traceback" not in r.output, (extra, r.output)


def test_pendubot_preset_follows_its_family_of_equilibria():
    """`pendubot` drives joint 1 only (its preset default): each point solves q2 for X2 = 0 on the branch
    through the start, over the whole circle of q1; linear controllability is lost at q1 = +-pi/2."""
    for at, branch in (("origin", 0.0), ("q=0,pi", math.pi)):
        res = run_sweep(Request("pendubot", sensed="q1", at=at), ["q1=-pi:pi:13"], SweepOptions(techniques=("reference",)))
        assert res.actuated == [0] and any("held only on its equilibria" in s for s in res.notes)
        q1 = np.linspace(-math.pi, math.pi, 13)
        for p, want_q1 in zip(res.points, q1, strict=True):
            assert p.equilibrium and p.q[0] == pytest.approx(want_q1)
            # link 2 stays on one branch (hanging: q1 + q2 = 0; upright: q1 + q2 = pi), also for |q1| > pi/2
            assert abs(math.remainder(p.q[0] + p.q[1] - branch, 2 * math.pi)) < 1e-9, (at, p.q)
        full = res.grid("ctrb_full", "reference")
        pbh = res.grid("ctrb_pbh", "reference")
        horizontal = np.isclose(np.abs(q1), math.pi / 2)
        assert horizontal.sum() == 2
        assert np.all(full[horizontal] == 0) and np.all(full[~horizontal] == 1), at
        assert pbh[horizontal].max() < 1e-9 < 1e-3 < pbh[~horizontal].min()
    # the margin at a family point is the direct analysis' (same model, same point)
    from armrank.core.analysis.pipeline import build_analysis

    p = res.points[4]  # q1 = -pi/3 on the upright branch
    a = build_analysis("pendubot", sensed="q1", at="q=" + ",".join(repr(float(x)) for x in p.q))
    ref = a.techniques["reference"]
    assert a.point.equilibrium and ref.controllability.full
    assert p.techniques["reference"].controllability.pbh == pytest.approx(pbh_margin(ref.A0, ref.B0, False), rel=1e-9)


def test_sweep_report_shows_the_singular_lines(p2, tmp_path):
    from armrank.core.sweep.gridfile import result_from_dict
    from armrank.reports.sweep import sweep_json, write_sweep_report

    res = run_sweep(Request(p2, sets=(("g", "0"),), sensed="ee"), ["q1=-pi:pi:5", "q2=-pi:pi:9"], SweepOptions(techniques=("reference",)))
    with open(write_sweep_report(res, str(tmp_path / "s.html"))) as f:
        html = f.read()
    assert html.count('src="data:image/png;base64,') == 3  # LEL, observability, controllability maps
    # the 2R Jacobian is singular on the lines q2 = 0, +-pi; without gravity the tip is blind there too
    assert html.count("along the whole line(s) q2 = -3.142, 0, 3.142") == 2
    assert "rank-deficient at 15 point(s)" in html and "Sweep of planar_chain over q1 × q2" in html
    back = result_from_dict(json.loads(sweep_json(res)))
    assert sweep_json(back) == sweep_json(res)
    with pytest.raises(InputError, match="not an armrank sweep"):
        result_from_dict({"schema": "armrank.analysis/1"})


def test_cli_sweep_report_and_report_of_a_grid(p2, tmp_path):
    from click.testing import CliRunner
    from pypdf import PdfReader

    from armrank.cli.main import cli

    run = CliRunner().invoke
    grid = tmp_path / "g.json"
    r = run(cli, ["sweep", p2, "--over", "q1=0,1", "--over", "q2=-pi:pi:5", "--sensed", "ee", "--technique", "reference",
                  "-o", str(grid), "--report", str(tmp_path / "g.pdf")])
    assert r.exit_code == 0, r.output
    text = "".join(pg.extract_text() for pg in PdfReader(str(tmp_path / "g.pdf")).pages)
    assert "Sweep of planar_chain" in text and "q2 = -3.142, 0, 3.142" in text
    r = run(cli, ["report", str(grid), "-o", str(tmp_path / "g.html")])
    assert r.exit_code == 0 and "wrote" in r.output, r.output
    assert "along the whole line(s) q2 = -3.142, 0, 3.142" in (tmp_path / "g.html").read_text()
    r = run(cli, ["sweep", p2, "--over", "q1=0,1", "-o", str(grid), "--report", str(tmp_path / "g.docx")])
    assert r.exit_code == 2 and "--report" in r.output and "Traceback" not in r.output


@pytest.mark.slow
def test_181_by_181_map_of_the_2r_arm(p2):
    """The issue's grid: q1 x q2 at 2 degrees, end effector measured, two local workers."""
    res = run_sweep(Request(p2, sensed="ee"), ["q1=-pi:pi:181", "q2=-pi:pi:181"], SweepOptions(techniques=("reference",)), workers=2)
    assert res.done == 181 * 181
    lel = res.grid("lel_sigma_min")
    q2 = np.linspace(-math.pi, math.pi, 181)
    singular = np.isclose(np.sin(q2), 0, atol=1e-12)
    assert singular.sum() == 3 and lel[:, singular].max() < 1e-12 and lel[:, ~singular].min() > 1e-3
    obs = res.grid("obsv_full", "reference")
    lost = np.argwhere(obs == 0)  # with gravity only the stretched horizontal arm is blind: q1 = +-pi/2 on those lines
    assert len(lost) == 6 and set(np.round(np.abs(np.linspace(-math.pi, math.pi, 181)[lost[:, 0]]), 6)) == {round(math.pi / 2, 6)}


def test_end_effector_kernels_compile_once_and_follow_the_parameters():
    """``h`` and ``J`` are compiled once per model and shared by ``with_params`` copies; ``J`` agrees with
    central differences of ``h`` and ``h`` with the 2R arm's closed form for each length."""
    from armrank.core.arms.targets import resolve

    base = resolve("planar-chain", 2, {})[0]
    assert base.symbolic
    q = np.array([0.4, -1.1])
    base.ee_jacobian(q)
    compiled = dict(base.kernels._built)
    for l1 in (0.2, 0.45):
        m = base.with_params({"l1": l1})
        assert m.kernels is base.kernels
        J = m.ee_jacobian(q)
        h = 1e-6
        fd = np.column_stack([(m.ee_position(q + h * e) - m.ee_position(q - h * e)) / (2 * h) for e in np.eye(2)])
        assert np.allclose(J, fd, atol=1e-8)
        # relative angles hanging down: the tip is l1 (sin q1, -cos q1) + l2 (sin(q1+q2), -cos(q1+q2)) in (x, z)
        tip = l1 * np.array([math.sin(q[0]), -math.cos(q[0])]) + L * np.array([math.sin(q.sum()), -math.cos(q.sum())])
        assert np.allclose(m.ee_position(q), tip, atol=1e-12)
    assert base.kernels._built["eeJ"] is compiled["eeJ"]  # not re-compiled for the copies


# --- batched evaluation (core/sweep/batch.py) against the pointwise analyses --------------------------------
def _same_points(a, b, rel=1e-9):
    """Same verdicts and ranks; margins to ``rel`` relative (margins that are round-off of zero: to 1e-12 absolute)."""
    assert [f for f, _ in a] == [f for f, _ in b]
    compared = 0
    for (_, pa), (_, pb) in zip(a, b, strict=True):
        assert (pa.index, pa.equilibrium, pa.solved_passive) == (pb.index, pb.equilibrium, pb.solved_passive)
        assert np.array_equal(pa.q, pb.q) and np.allclose(pa.u, pb.u, rtol=rel, atol=1e-12)
        assert (pa.lel_sigma_min is None) == (pb.lel_sigma_min is None)
        if pa.lel_sigma_min is not None:
            assert pb.lel_sigma_min == pytest.approx(pa.lel_sigma_min, rel=rel, abs=1e-12)
        assert (pa.techniques is None) == (pb.techniques is None)
        for tid, ta in (pa.techniques or {}).items():
            tb = pb.techniques[tid]
            assert (ta.applicable, ta.reason) == (tb.applicable, tb.reason), tid
            for kind in ("controllability", "observability"):
                x, y = getattr(ta, kind), getattr(tb, kind)
                assert (x is None) == (y is None)
                if x is None:
                    continue
                assert (x.full, x.rank, x.method) == (y.full, y.rank, y.method), (tid, kind, pa.q)
                for f in ("sigma_min", "pbh", "staircase"):
                    assert getattr(y, f) == pytest.approx(getattr(x, f), rel=rel, abs=1e-12), (tid, kind, f, pa.q)
                compared += 1
    return compared


def _random_axis(name, rng, k, lo=-math.pi, hi=math.pi, extra=()):
    return f"{name}=" + ",".join(repr(float(v)) for v in [*rng.uniform(lo, hi, k), *extra])


def _chunk_both(recipe, overs, opts, **choice):
    from armrank.core.sweep.evaluate import evaluate_chunk
    from armrank.core.sweep.models import model_for

    recipe = recipe.with_choice(**choice)
    m = model_for(recipe)
    axes = [parse_over(o, m) for o in overs]
    idx = list(range(int(np.prod([len(a.values) for a in axes]))))
    return evaluate_chunk(recipe, axes, opts, idx, batched=False), evaluate_chunk(recipe, axes, opts, idx, batched=True)


@pytest.mark.slow  # 2 x 20 s; test_batched_points_are_not_evaluated_pointwise keeps the batched path in make test
@pytest.mark.parametrize("engine", ["symbolic", "numeric"])
def test_batched_equals_pointwise_on_random_grids(engine, p2):
    rng = np.random.default_rng(14)
    recipe = Request("planar-chain", n=2) if engine == "symbolic" else Request(p2)
    assert _model_for_engine(recipe) == engine
    # random configurations, plus the singular lines q2 = 0, pi (repeated eigenvalues: the pointwise rule decides)
    # and the origin (the modified linear technique's H(z1) is set to 0 there, eq. 26)
    overs = [_random_axis("q1", rng, 5, extra=(math.pi / 2, 0.0)), _random_axis("q2", rng, 5, extra=(0.0, math.pi))]
    n = _same_points(*_chunk_both(recipe, overs, SweepOptions(), sensed="ee"))
    assert n == 7 * 7 * 4 * 2  # every technique, both tests, every point
    # a parameter axis (one model per value), an under-actuated arm held on its equilibria, a moving arm
    _same_points(*_chunk_both(recipe, [overs[1], "m2=0.1,0.45"], SweepOptions(techniques=("reference", "linearization")), sensed="ee,dq1"))
    _same_points(*_chunk_both(recipe, [overs[0]], SweepOptions(techniques=("reference", "linear")), actuated="1"))
    _same_points(*_chunk_both(recipe, overs, SweepOptions(hold="any"), actuated="2", sensed="q1"))


def _model_for_engine(recipe):
    from armrank.core.sweep.models import model_for

    return model_for(recipe).engine


@pytest.mark.slow  # 40 s
def test_batched_three_link_chains_equal_pointwise(tmp_path):
    """Symbolic (a length axis) and numeric (a mass axis) 3-link chains, two motors, a moving arm."""
    rng = np.random.default_rng(3)
    urdf = tmp_path / "p3.urdf"
    urdf.write_text(planar_chain_urdf(3, l=L))
    for recipe, param in ((Request("planar-chain", n=3), "l2=0.25,0.4"), (Request(str(urdf)), "m2=0.2,0.7")):
        overs = [_random_axis("q1", rng, 3), _random_axis("q3", rng, 3), param]
        assert _same_points(*_chunk_both(recipe, overs, SweepOptions(hold="any"), sensed="ee", actuated="1,3")) == 18 * 4 * 2


def test_batched_points_are_not_evaluated_pointwise(p2, monkeypatch):
    """The batched path falls back to no pointwise analysis, singular lines (q2 = 0, pi) and horizontal links
    (a defective double zero eigenvalue, q1 + q2 = pi/2) included."""
    import armrank.core.operating.point as point
    from armrank.core.sweep.evaluate import evaluate_chunk
    from armrank.core.sweep.models import model_for

    calls = []
    real = point.operating_point
    monkeypatch.setattr(point, "operating_point", lambda *a, **k: calls.append(a) or real(*a, **k))
    rng = np.random.default_rng(5)
    overs = [_random_axis("q1", rng, 6, extra=(math.pi / 2, 0.0)), _random_axis("q2", rng, 6, extra=(0.0, math.pi))]
    axes = [parse_over(o, model_for(Request(p2))) for o in overs]
    evaluate_chunk(Request(p2, sensed="ee"), axes, SweepOptions(), list(range(64)))  # all four techniques, the origin too
    assert [a for a in calls if a[3:] == ("sweep point",)] == [] and len(calls) == 1  # only parse_at's --at point


@pytest.mark.slow  # 17 s: a process pool and a Dask cluster start
def test_batched_pool_and_dask_equal_pointwise(p2):
    """The chunks of a process pool and of a Dask cluster, evaluated batched, against the pointwise analyses."""
    distributed = pytest.importorskip("distributed")
    from armrank.core.sweep.evaluate import evaluate_chunk
    from armrank.core.sweep.models import model_for

    rng = np.random.default_rng(8)
    overs = [_random_axis("q1", rng, 4), _random_axis("q2", rng, 4, extra=(0.0,))]
    opts = SweepOptions(techniques=("reference", "linearization"))
    r = Request(p2, sensed="ee")
    axes = [parse_over(o, model_for(r)) for o in overs]
    pointwise = evaluate_chunk(r, axes, opts, list(range(20)), batched=False)
    pool = run_sweep(r, overs, opts, workers=2, chunk=6)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp", host="127.0.0.1",
                                  scheduler_port=0, dashboard_address=None) as cluster:
        dask = run_sweep(r, overs, opts, scheduler=cluster.scheduler_address, chunk=7)
    for res in (pool, dask):
        _same_points(pointwise, list(enumerate(res.points)))


def test_distance_metric_records_the_bracket_of_each_test():
    # opt-in: without it no tau; with it every recorded test has tau <= its PBH margin and the same bracket as
    # distance() on the point's own matrices (batched and pointwise paths alike)
    from armrank.core.analysis.pipeline import Request, analyze_request
    from armrank.core.linear.distance import distance

    plain = run_sweep(Request("pendubot"), ["q1=-0.5:0.5:3"], SweepOptions(techniques=("reference", "linear")))
    assert "ctrb_tau" not in technique_point_dict(plain.points[0].techniques["reference"])
    res = run_sweep(Request("pendubot"), ["q1=-0.5:0.5:3"],
                    SweepOptions(techniques=("reference", "linear"), metrics=("controllability", "observability", "distance")))
    for p in res.points:
        for tid in ("reference", "linear"):
            t = p.techniques[tid]
            for test in (t.controllability, t.observability):
                assert 0 < test.tau_lower <= test.tau <= test.pbh * (1 + 1e-9)
                assert test.tau <= 1.02 * test.tau_lower * (1 + 1e-9)  # certified
    q = res.points[2].q
    a = analyze_request(Request("pendubot", at=f"q={float(q[0])!r},{float(q[1])!r}"))
    A, B, D = a.techniques["reference"].system()
    want = distance(A, B)
    assert res.grid("ctrb_tau", "reference")[2] == pytest.approx(want.upper, rel=1e-6)
    assert res.grid("obsv_tau", "reference")[2] == pytest.approx(distance(A.T, D.T).upper, rel=1e-6)
    from armrank.core.sweep.gridfile import result_from_dict

    back = result_from_dict(json.loads(json.dumps(sweep_dict(res), default=lambda x: x.tolist())))
    assert back.points[1].techniques["reference"].controllability.tau == res.points[1].techniques["reference"].controllability.tau


def test_distance_metric_needs_a_rank_test():
    with pytest.raises(InputError) as e:
        run_sweep(Request("pendubot"), ["q1=0:1:2"], SweepOptions(metrics=("lel", "distance")))
    assert e.value.field == "metric"


def test_lost_rank_counts_points_and_only_whole_lines_with_a_verdict():
    """A 2-D map where most points have no verdict (not equilibria: NaN) and 4 lost rank: the summary says
    4 points and names them, never "along the whole line(s)" (issue 27: pendubot over q1 x q2)."""
    from types import SimpleNamespace

    from armrank.reports.sweep import lost_rank

    q1, q2 = np.linspace(-np.pi, np.pi, 41), np.linspace(-np.pi, np.pi, 41)
    res = SimpleNamespace(axes=[SimpleNamespace(name="q1", values=q1), SimpleNamespace(name="q2", values=q2)], shape=(41, 41))
    G = np.full((41, 41), np.nan)
    G[:, 10] = G[:, 30] = 1.0  # the equilibria: two lines of q2 have a verdict
    G[10, 10] = G[30, 10] = G[10, 30] = G[30, 30] = 0.0  # 4 of them lost rank
    text = lost_rank(res, G, 1e-9)
    assert "whole line" not in text
    assert text.startswith("at 4 grid point(s) (of the 82 with a verdict; 1599 without one): (q1 = -1.571, q2 = -1.571)")
    # a line counts as whole when every point on it has a verdict and lost it
    G[:, 10] = 0.0
    assert "along the whole line(s) q2 = -1.571" in lost_rank(res, G, 1e-9)
    assert "q1 =" not in lost_rank(res, G, 1e-9).split("whole line(s)")[1]
    assert lost_rank(res, np.ones((41, 41)), 1e-9) == "nowhere on the grid"
