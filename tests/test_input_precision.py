"""Verdicts at the input's precision (core/linear/inputs.py): a point typed as a decimal is known to 16
digits, and a full rank stands only if every arm within that precision has it.  The oracles are exact
ranks (tests/test_certified.py's rational Kalman matrices) at the exact point the decimal stands for."""

from __future__ import annotations

import json

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from armrank.core.analysis.pipeline import build_analysis
from armrank.core.linear.rank import decisive
from armrank.core.operating.point import exact_hint, exact_text

HALF = repr(np.pi / 2)  # 1.5707963267948966: what a script, a grid or a copied value gives


def _flat2(tmp_path) -> str:
    from test_certified import FLAT2

    lines = ['name = "planar-flat2"', 'kind = "planar"', 'plane = "vertical"', "gravity = 9.81", 'angles = "relative"',
             'zero = "down"', 'friction_model = "absolute"']
    for lk in FLAT2["links"]:
        lines.append("[[links]]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in lk.items()]
    path = tmp_path / "planar-flat2.toml"
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def test_pendubot_at_a_decimal_singular_point_is_uncontrollable_at_the_inputs_precision():
    """The issue's first reproduction: link 1 horizontal, typed as a float.  At pi/2 exactly the
    reference has rank 2; at the decimal, 50 digits see a coupling of 1e-17, far inside the 16 digits."""
    a = build_analysis("pendubot", at=f"q={HALF},0")
    c = a.techniques["reference"].controllability
    assert (c.rank, c.full) == (2, False)
    assert c.details.decision == "deficient at the input's precision"
    assert c.details.decided_by == "input precision"
    ip = c.details.input_precision
    assert ip.decisive <= ip.perturbation and "q1" in ip.inexact and "q2" not in ip.inexact
    assert ip.before.rank == 4 and ip.modes == [[0.0, 0.0]]
    assert any("q=pi/2,0" in w for w in c.warnings)  # the hint names the point itself
    exact = build_analysis("pendubot", at="q=pi/2,0").techniques["reference"].controllability
    assert (exact.rank, exact.full) == (2, False) and exact.details.decision != "deficient at the input's precision"


def test_planar_flat2_at_decimals_answers_the_exact_rank(tmp_path):
    from conftest import run_cli

    path = _flat2(tmp_path)
    out = {}
    for at in (f"q={HALF},-{HALF}", "q=pi/2,-pi/2"):
        r = run_cli("analyze", path, "--at", at, "--actuated", "1", "--sensed", "q1", "--format", "json")
        assert r.returncode == 0, r.stderr
        out[at] = json.loads(r.stdout)["techniques"]["reference"]["controllability"]
    dec, ex = out[f"q={HALF},-{HALF}"], out["q=pi/2,-pi/2"]
    assert (ex["rank"], ex["full"]) == (2, False) and ex["details"]["decision"].endswith("at 50 digits")
    assert (dec["rank"], dec["full"]) == (2, False) and dec["details"]["decision"] == "deficient at the input's precision"
    np.testing.assert_allclose(sorted(m[0] for m in dec["details"]["input_precision"]["uncontrollable_modes"]),
                               [-94.906, -1.3968], rtol=1e-4)
    text = run_cli("analyze", path, "--at", f"q={HALF},-{HALF}", "--actuated", "1", "--sensed", "q1",
                   env={"COLUMNS": "200"}).stdout
    assert "input precision" in text and "uncontrollable at the input's precision" in text


@pytest.mark.parametrize("target,at,want", [
    ("pendubot", "q=0.3,0.1", (True, True)),  # a generic point: the rule does not touch it
    ("acrobot", "origin", (True, True)),
    ("lee-3link", "q=0.2,-0.4,0.7", (True, True)),
])
def test_generic_points_keep_their_verdicts(target, at, want):
    a = build_analysis(target, at=at)
    ref = a.techniques["reference"]
    assert (ref.controllability.full, ref.observability.full) == want
    for t in ref.tests():
        assert t.details.decision != "deficient at the input's precision"


def test_exact_equilibria_are_decided_at_the_point_itself():
    """The pendubot's up-up point is (pi, 0) in closed form: chosen as equilibrium:3 it stays exact."""
    a = build_analysis("pendubot", at="equilibrium:3")
    assert [x.text for x in a.point.exact] == ["pi", "0"]
    for r in a.techniques.values():
        if r.applicable:
            for t in r.tests():
                assert t.decided, (r.id, t.warnings)
                assert t.details.decision != "deficient at the input's precision"


def test_exact_text_names_multiples_of_pi():
    assert [exact_text(x) for x in (np.pi / 2, -np.pi / 2, np.pi, 2 * np.pi / 3, 0.0, 2.0, 0.3)] == \
        ["pi/2", "-pi/2", "pi", "2*pi/3", "0", "2", "0.3"]
    assert exact_hint([np.pi, 0.0]) == "q=pi,0"


def _no_full_rank_at_zero_distance(a) -> None:
    for r in a.techniques.values():
        if not r.applicable:
            continue
        for t in r.tests():
            ub = decisive(t)
            if t.full:
                assert ub is None or ub > 0, (a.model.name, a.point.label, r.id, t.kind, t.warnings)
                ip = t.details.input_precision
                if ip is not None:
                    assert ub > ip.perturbation, (a.model.name, a.point.label, r.id, t.kind)


POINTS = [("pendubot", f"q={HALF},0"), ("pendubot", "q=pi/2,0"), ("pendubot", "equilibrium:1"), ("acrobot", f"q={HALF},0"),
          ("two-link", "origin"), ("lee-3link", f"q=-{HALF},-{HALF},-{HALF}")]


@pytest.mark.parametrize("target,at", POINTS)
def test_no_row_pairs_a_full_rank_with_a_zero_distance(target, at):
    _no_full_rank_at_zero_distance(build_analysis(target, at=at))


@pytest.mark.slow
def test_no_full_rank_at_zero_distance_over_presets_examples_and_their_equilibria():
    from importlib.resources import files

    from armrank.core.arms.presets import all_presets
    from armrank.core.arms.targets import resolve
    from armrank.core.model.io import IO
    from armrank.core.operating.equilibria import find_equilibria

    targets = [p.name for p in all_presets() if p.name != "planar-chain"] + [str(f) for f in files("armrank.core.examples").iterdir()
                                                              if str(f).endswith(".toml")]
    for target in targets:
        model, act, _ = resolve(target)
        io = IO(act if act is not None else list(range(model.n)), [])
        points = ["origin"]
        try:
            eqs = find_equilibria(model, io).points[:4]
        except Exception:  # noqa: BLE001 - a numeric chain lists none
            eqs = []
        for k, p in enumerate(eqs):
            points += [f"equilibrium:{k}", "q=" + ",".join(repr(float(v)) for v in p.q)]
        for at in points:
            _no_full_rank_at_zero_distance(build_analysis(target, at=at))


@pytest.mark.slow
@settings(max_examples=20, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(-11, 12), st.integers(-11, 12), st.floats(0.05, 2.0), st.floats(0.05, 2.0))
def test_random_two_link_arms_at_decimal_multiples_of_pi_over_12(k1, k2, m1, m2):
    from test_certified import exact_ranks, link, planar

    from armrank.core.analysis.analyze import analyze
    from armrank.core.arms.lagrange import derive
    from armrank.core.arms.spec import spec_from_dict
    from armrank.core.linear.reference import reference  # noqa: F401
    from armrank.core.model.io import IO
    from armrank.core.operating.point import parse_at

    spec = planar([link(mass=round(m1, 3), length=0.5, friction=0.1), link(mass=round(m2, 3), length=0.3, friction=0.05)],
                  friction_model="absolute")
    model = derive(spec_from_dict(spec, name="random"))
    io = IO([0], ["q1"])
    q = [sp.pi * k1 / 12, sp.pi * k2 / 12]
    point = parse_at("q=" + ",".join(repr(float(v)) for v in q), model, io)
    if not point.equilibrium:
        return
    a = analyze(model, point=point, io=io, lel_check=False)
    _no_full_rank_at_zero_distance(a)
    exact = exact_ranks(model, q, io)
    c = a.techniques["reference"].controllability
    if exact[0] < 4:  # exactly deficient at the point the decimal stands for: deficient at the input's precision
        assert not c.full and c.rank == exact[0], (k1, k2, c.warnings)


def test_the_perturbation_norm_is_the_largest_singular_value():
    # inputs._largest_singular_value (the Gram matrix of the nonzero rows or columns) against numpy's SVD, on
    # random matrices and on a derivative's shape [[0, 0], [dA21, dA22]] beside [0; dB2]
    from armrank.core.linear.inputs import _largest_singular_value

    rng = np.random.default_rng(4)
    for shape in ((3, 5), (6, 2), (1, 1), (8, 8)):
        M = rng.standard_normal(shape) * 10.0 ** rng.integers(-8, 8)
        assert _largest_singular_value(M) == pytest.approx(np.linalg.norm(M, 2), rel=1e-13)
    n = 5
    dA = np.block([[np.zeros((n, n)), np.zeros((n, n))], [rng.standard_normal((n, n)), np.zeros((n, n))]])
    dB = np.vstack([np.zeros((n, 2)), rng.standard_normal((n, 2))])
    M = np.hstack([dA, dB])
    assert _largest_singular_value(M) == pytest.approx(np.linalg.norm(M, 2), rel=1e-13)
    assert _largest_singular_value(np.zeros((4, 6))) == 0.0
