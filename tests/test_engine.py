"""The symbolic and numeric engines (armrank.core.arms.engine): same matrices and verdicts, the dispatch, the model cache."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from armrank.core.analysis.analyze import analyze
from armrank.core.arms import engine
from armrank.core.arms.targets import resolve
from armrank.core.errors import InputError
from armrank.core.model.io import IO
from armrank.core.operating.point import operating_point

TECHS = ("linearization", "linear", "modified_linear", "reference")


def _pair(target, n=None, sets=None):
    return resolve(target, n, sets, engine="symbolic")[0], resolve(target, n, sets, engine="numeric")[0]


def _close(a, b, rtol=1e-9):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape
    scale = max(1.0, float(np.abs(a).max()) if a.size else 1.0)
    assert float(np.abs(a - b).max()) <= rtol * scale, (a, b)


def _same_analysis(sym, num, io, q):
    a = analyze(sym, operating_point(sym, q, io), io, lel_check=False)
    b = analyze(num, operating_point(num, q, io), io, lel_check=False)
    for tid in TECHS:
        ra, rb = a.techniques[tid], b.techniques[tid]
        assert ra.applicable == rb.applicable, tid
        if not ra.applicable:
            continue
        _close(ra.A0, rb.A0)
        _close(ra.B0, rb.B0)
        _close(ra.D0, rb.D0)
        for part in ("controllability", "observability"):
            pa, pb = getattr(ra, part), getattr(rb, part)
            assert (pa.full, pa.rank) == (pb.full, pb.rank), (tid, part)
        if all(t.decided for t in ra.tests() + rb.tests()):  # a numeric chain has no 50 digits: undecided, and said so
            assert ra.verdict == rb.verdict, tid
    assert a.exact_linearization.lel == b.exact_linearization.lel
    return a, b


@pytest.mark.parametrize("n", [2, pytest.param(3, marks=pytest.mark.slow), pytest.param(4, marks=pytest.mark.slow),
                               pytest.param(5, marks=pytest.mark.slow), pytest.param(6, marks=pytest.mark.slow)])
def test_planar_chain_same_matrices_and_verdicts(n):
    sym, num = _pair("planar-chain", n)
    assert (sym.engine, num.engine) == ("symbolic", "numeric")
    assert sorted(map(str, sym.params)) == sorted(map(str, num.params))
    full = IO(list(range(n)), [f"q{i + 1}" for i in range(n)] + ["ee"])
    joint1 = IO([0], [f"q{i + 1}" for i in range(n)])
    a, b = _same_analysis(sym, num, full, np.zeros(n))
    assert a.techniques["reference"].controllability.full  # fully actuated hanging chain: controllable
    a, b = _same_analysis(sym, num, joint1, np.zeros(n))
    assert a.techniques["reference"].controllability.full  # driven at joint 1 only: controllable (vertical plane)
    q = np.linspace(0.3, -0.5, n)  # not an equilibrium: u0 = X(q), a0 != 0 for the passive joints' share
    _same_analysis(sym, num, full, q)
    _same_analysis(sym, num, IO([0], ["ee"]), q)


@pytest.mark.parametrize("sets", [
    {"m2": "0.7", "b1": "0.2", "lc2": "0.1", "I1": "0.05"},
    {"zero": "horizontal", "links.2.offset": "0.4"},
    {"zero": "up", "plane": "horizontal"},
    {"links.2.joint": "P"},
])
def test_spec_variants_same_model(sets):
    sym, num = _pair("planar-chain", 3, sets)
    rng = np.random.default_rng(7)
    for q in (np.zeros(3), rng.uniform(-2, 2, 3)):
        es, en = sym.eval(q), num.eval(q)
        for k in ("W", "dW", "X", "dX", "Vlin", "F"):
            _close(getattr(es, k), getattr(en, k), 1e-12)
        import sympy as sp

        tip = np.array(sp.lambdify([sym.q], sym.numeric(sym.ee))(list(q)), float).ravel()
        _close(tip, num.ee_position(q), 1e-12)
    # a parameter edit gives the same model on both engines
    s2, n2 = sym.with_params({"m1": 1.3}), num.with_params({"m1": 1.3})
    _close(s2.eval(np.full(3, 0.2)).W, n2.eval(np.full(3, 0.2)).W, 1e-12)


def test_auto_threshold_and_refusals():
    assert resolve("planar-chain", engine.AUTO_NUMERIC_ABOVE)[0].engine == "symbolic"
    big = resolve("planar-chain", engine.AUTO_NUMERIC_ABOVE + 1)[0]
    assert big.engine == "numeric" and "auto" in big.engine_reason
    assert resolve("hao", 2)[0].engine == "symbolic"
    assert resolve("lee-3link", engine="auto")[0].engine == "symbolic"  # absolute angles
    for target, n in (("hao", 8), ("scara", None), ("two-link", None), ("lee-3link", None)):
        with pytest.raises(InputError) as e:
            resolve(target, n, engine="numeric")
        assert e.value.field == "engine"
    with pytest.raises(InputError) as e:
        resolve("planar-chain", 3, engine="fast")
    assert "auto, symbolic, numeric" in str(e.value)


def test_cache_returns_the_fresh_derivation():
    from armrank.core.arms.arm_specs import planar_chain_spec
    from armrank.core.arms.lagrange import derive as model_from_spec
    from armrank.core.arms.spec import apply_sets

    engine.clear_cache()
    first = engine.model_for_spec(planar_chain_spec(3), "symbolic")
    other = apply_sets(planar_chain_spec(3), {"m2": "0.9", "links.3.actuated": "false", "sensed": '["ee"]'})
    assert engine.cached(other, "symbolic") is not None  # same geometry, other values, motors and sensors
    hit = engine.model_for_spec(other, "symbolic")
    fresh = model_from_spec(other)
    assert hit.kernels is first.kernels  # nothing re-derived or re-compiled
    assert hit.W == fresh.W and hit.V == fresh.V and hit.X == fresh.X and hit.friction == fresh.friction
    assert {s.name: v for s, v in hit.params.items()} == {s.name: v for s, v in fresh.params.items()}
    q = np.array([0.1, -0.4, 0.7])
    for k in ("W", "dW", "X", "dX", "F"):
        np.testing.assert_array_equal(getattr(hit.eval(q), k), getattr(fresh.eval(q), k))
    # the numeric engine caches too, and a hit equals a fresh build
    n_hit = engine.model_for_spec(other, "numeric")
    n_hit = engine.model_for_spec(other, "numeric")
    n_fresh = engine.chain_from_spec(other)
    np.testing.assert_array_equal(n_hit.eval(q).W, n_fresh.eval(q).W)
    np.testing.assert_array_equal(n_hit.eval(q).dX, n_fresh.eval(q).dX)
    # another geometry is another entry
    assert engine.cached(apply_sets(planar_chain_spec(3), {"links.2.joint": "P"}), "symbolic") is None


def test_the_analysis_path_uses_the_core_cache():
    from armrank.core.analysis import pipeline
    from armrank.core.arms.arm_specs import planar_chain_spec
    from armrank.core.arms.spec import apply_sets

    engine.clear_cache()
    spec = planar_chain_spec(2)
    assert engine.cached(spec) is None
    first = pipeline.build(pipeline.Request(spec=spec))
    assert engine.cached(spec) is not None
    # other motors and another mass: the same geometry, so the cached model with its kernels
    again = pipeline.build(pipeline.Request(spec=apply_sets(spec, {"m2": "0.5"}), actuated=[0]))
    assert again.model.kernels is first.model.kernels and again.model.params[_sym(again.model, "m2")] == 0.5
    out = pipeline.run(pipeline.Request("planar-chain", n=8, params={"m3": 0.5}))
    assert out.arm.model.engine == "numeric" and out.analysis.model.params["m3"] == 0.5 and out.built


def _sym(model, name):
    return next(s for s in model.params if s.name == name)


def test_json_records_the_engine():
    env_py = sys.executable
    out = subprocess.run([env_py, "-m", "armrank.cli.main", "analyze", "planar-chain", "--n", "8", "--format", "json"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    arm = json.loads(out.stdout)["arm"]
    assert arm["engine"]["name"] == "numeric" and "n = 8 > 6" in arm["engine"]["reason"]
    bad = subprocess.run([env_py, "-m", "armrank.cli.main", "analyze", "hao", "--engine", "numeric"],
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "--engine" in bad.stderr and "Traceback" not in bad.stderr


def test_equation_cache_on_disk_gives_the_same_drawing(tmp_path, monkeypatch):
    from armrank.reports import mathsvg

    latex = r"W_{11} = \begin{bmatrix} a & b \\ c & d \end{bmatrix}"
    monkeypatch.setenv("ARMRANK_CACHE_DIR", "")
    mathsvg.latex_svg.cache_clear()
    fresh = mathsvg.latex_svg(latex)
    monkeypatch.setenv("ARMRANK_CACHE_DIR", str(tmp_path))
    mathsvg.latex_svg.cache_clear()
    assert mathsvg.latex_svg(latex) == fresh  # typeset and stored
    files = list(tmp_path.rglob("*.svg"))
    assert len(files) == 1 and files[0].read_text() == mathsvg.entry_text(fresh)
    other = '<svg xmlns="http://www.w3.org/2000/svg" width="1" height="1"><rect x="0" y="0" width="1" height="1" fill="red" /></svg>'
    files[0].write_text(mathsvg.entry_text(other))
    mathsvg.latex_svg.cache_clear()
    assert mathsvg.latex_svg(latex) == other  # read back, not typeset again
    mathsvg.latex_svg.cache_clear()


# --- DH specs: the numeric chain against the symbolic derivation and an independent computation --------------
def _dh_spec(rng, alphas, joints):
    from armrank.core.arms.spec import spec_from_dict

    links = [{"joint": jt, "mass": float(rng.uniform(0.2, 1.0)), "a": float(rng.uniform(0.1, 0.4)), "alpha": al,
              "d": float(rng.uniform(0.0, 0.2)), "theta": float(rng.choice([0.0, np.pi / 2, -0.7])),
              "com": [float(x) for x in rng.uniform(-0.1, 0.1, 3)], "inertia": [float(x) for x in rng.uniform(0.001, 0.02, 3)],
              "friction": float(rng.uniform(0.0, 0.1))} for jt, al in zip(joints, alphas, strict=True)]
    return spec_from_dict({"name": "random-dh", "kind": "dh", "gravity": 9.81, "links": links})


@pytest.mark.parametrize("alphas, joints", [(["pi/2", 0.0], "RR"), pytest.param([0.0, "pi", 0.0], "RPR", marks=pytest.mark.slow)])
def test_dh_numeric_chain_equals_the_symbolic_derivation(alphas, joints):
    rng = np.random.default_rng(len(joints))
    spec = _dh_spec(rng, alphas, joints)
    sym, num = engine.model_for_spec(spec, "symbolic", cache=False), engine.model_for_spec(spec, "numeric", cache=False)
    assert (sym.engine, num.engine) == ("symbolic", "numeric")
    for q in rng.uniform(-2.0, 2.0, (3, len(joints))):
        a, b = sym.eval(q), num.eval(q)
        for k in ("W", "X", "dX", "dW", "F"):
            _close(np.asarray(getattr(a, k)), np.asarray(getattr(b, k)), 1e-12)
        _close(sym.ee_jacobian(q), num.ee_jacobian(q), 1e-12)
    edit = {"m2": 0.9, "a1": 0.35}
    _close(sym.with_params(edit).eval(q).W, num.with_params(edit).eval(q).W, 1e-12)


def test_dh_symbolic_derivation_with_half_pi_twists_equals_the_numeric_chain():
    """alpha = +-pi/2 with --engine symbolic: the derivation (exact twists, reduced modulo sin^2 + cos^2 = 1, no
    trigsimp) gives W, X and their derivatives, V (through V dq = bias - F dq - X), the friction and the tip
    Jacobian of the numeric DH chain at random points."""
    rng = np.random.default_rng(314)
    spec = _dh_spec(rng, ["pi/2", "-pi/2", "pi/2"], "RPR")
    sym, num = engine.model_for_spec(spec, "symbolic", cache=False), engine.model_for_spec(spec, "numeric", cache=False)
    assert (sym.engine, num.engine) == ("symbolic", "numeric")
    for q, dq in zip(rng.uniform(-2.5, 2.5, (4, 3)), rng.uniform(-2.0, 2.0, (4, 3)), strict=True):
        a, b = sym.eval(q), num.eval(q)
        for k in ("W", "X", "dX", "dW", "F"):
            _close(np.asarray(getattr(a, k)), np.asarray(getattr(b, k)), 1e-9)
        _close(sym.bias(q, dq), num.bias(q, dq), 1e-9)  # V(q, dq) dq + F dq + X
        _close(sym.ee_jacobian(q), num.ee_jacobian(q), 1e-9)


def _dh_oracle(spec, q, h=1e-6):
    """W, X and the tip Jacobian of a DH chain from its transforms alone (central differences, no dynamics code)."""
    def frames(q):
        T, out = np.eye(4), []
        for lk, qi in zip(spec.links, q, strict=True):
            th, d = lk.theta + (qi if lk.joint == "R" else 0.0), lk.d + (qi if lk.joint == "P" else 0.0)
            ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(lk.alpha), np.sin(lk.alpha)
            T = T @ np.array([[ct, -st * ca, st * sa, lk.a * ct], [st, ct * ca, -ct * sa, lk.a * st], [0, sa, ca, d], [0, 0, 0, 1]])
            out.append(T)
        return out

    n = len(q)
    com = lambda q: [F[:3, :3] @ np.asarray(lk.com) + F[:3, 3] for F, lk in zip(frames(q), spec.links, strict=True)]  # noqa: E731
    E = np.eye(n) * h
    Jc = [np.column_stack([(com(q + e)[i] - com(q - e)[i]) / (2 * h) for e in E]) for i in range(n)]
    Fs = frames(q)
    z = [np.array([0.0, 0.0, 1.0])] + [F[:3, 2] for F in Fs[:-1]]
    W = np.zeros((n, n))
    for i, (F, lk) in enumerate(zip(Fs, spec.links, strict=True)):
        Jw = np.column_stack([z[j] if j <= i and spec.links[j].joint == "R" else np.zeros(3) for j in range(n)])
        R = F[:3, :3]
        W += lk.mass * Jc[i].T @ Jc[i] + Jw.T @ R @ np.asarray(lk.inertia) @ R.T @ Jw
    P = lambda q: sum(lk.mass * spec.gravity * c[2] for lk, c in zip(spec.links, com(q), strict=True))  # noqa: E731
    X = np.array([(P(q + e) - P(q - e)) / (2 * h) for e in E])
    J = np.column_stack([(frames(q + e)[-1][:3, 3] - frames(q - e)[-1][:3, 3]) / (2 * h) for e in E])
    return W, X, J


@pytest.mark.parametrize("n", [2, 3, 4])
def test_dh_numeric_chain_with_twists_of_half_pi_against_its_transforms(n):
    """alpha = +-pi/2 (where the symbolic derivation takes seconds): auto takes the numeric chain, and its
    W, X, tip Jacobian agree with central differences of the DH transforms themselves."""
    rng = np.random.default_rng(40 + n)
    spec = _dh_spec(rng, [("pi/2", "-pi/2", 0.0, "pi/2")[i] for i in range(n)], "RRPR"[:n])
    used, why = engine.choose(spec, "auto")
    assert used == "numeric" and "twist" in why
    m = engine.model_for_spec(spec, cache=False)
    assert m.engine == "numeric" and m.engine_reason == why
    for q in rng.uniform(-2.0, 2.0, (3, n)):
        W, X, J = _dh_oracle(spec, q)
        ev = m.eval(q)
        _close(ev.W, W, 1e-8)
        _close(ev.X, X, 1e-7)
        _close(m.ee_jacobian(q), J, 1e-8)
