"""Numerical honesty: every doubtful number comes with a warning that carries the numbers,
and a technique that cannot be evaluated says so instead of returning NaN or a wrong verdict."""

import json
import re

import numpy as np
import pytest
from conftest import hao_model

from armrank.core.analysis.analyze import analyze
from armrank.core.arms.lagrange import derive
from armrank.core.arms.spec import spec_from_dict
from armrank.core.errors import ComputationError, InputError
from armrank.core.linear import TECHNIQUES
from armrank.core.linear.rank import RESOLVABLE, robust_test, staircase, svd_rank
from armrank.core.model.io import IO
from armrank.core.operating.point import operating_point
from armrank.reports.canonical import analysis_json


def _two_link(m2: float, inertia2: float | None = None, **kw):
    link2 = {"joint": "R", "mass": m2, "length": 0.5}
    if inertia2 is not None:
        link2["inertia"] = inertia2
    return derive(spec_from_dict({"kind": "planar", "links": [{"joint": "R", "mass": 1.0, "length": 0.5}, link2], **kw}))


def test_ill_conditioned_inertia_warns_with_its_condition_number_and_verdict_stays_right():
    """A light second link (1e-10 kg, no inertia): cond W(0) = 1.33e10.  Every technique warns with the
    number; the fully actuated arm stays controllable.  The staircase gets the relative tolerance
    SLICOT expects: an absolute one reports this arm uncontrollable (controllable dimension 2 of 4)
    while the Kalman rank and PBH say 4."""
    m = _two_link(1e-10, 0.0)
    c = np.linalg.cond(m.eval(np.zeros(2)).W)
    assert 1e10 < c < 1e14
    io = IO.default(2)
    op = operating_point(m, np.zeros(2), io)
    for tid in ("linearization", "linear", "modified_linear", "reference"):
        r = TECHNIQUES[tid](m, op, io)
        w = [x for x in r.warnings if "ill-conditioned" in x]
        assert w == [f"W(q) is ill-conditioned at origin: condition number {c:.3g} (warned above 1e+10); W^-1, and every "
                     f"A0, B0 built from it, may have lost about {np.log10(c):.0f} of 16 significant digits"], r.warnings
    ref = TECHNIQUES["reference"](m, op, io)
    assert ref.controllability.full and ref.controllability.rank == 4
    assert ref.controllability.details.staircase.blocks == [2, 2]
    assert ref.controllability.details.pbh.full and ref.controllability.details.kalman_svd.rank == 4


def test_singular_inertia_is_not_evaluated_and_json_has_no_nan():
    # the spec refuses a massless link (links.2.mass must be > 0), so the parameters are set on the
    # derived model directly, as a library user may: W(0) is singular
    m = _two_link(1.0, 0.0).with_params({"m2": 0.0, "I2": 0.0})
    with pytest.raises(InputError, match=r"links.2.mass: 0 is not positive \(allowed: > 0 kg\)"):
        _two_link(0.0, 0.0)
    a = analyze(m, lel_check=False)
    for tid, r in a.techniques.items():
        assert not r.applicable and r.A0 is None and r.B0 is None, tid
        assert r.reason.startswith("cannot be evaluated: W(q) is singular at origin (condition number"), r.reason
    d = json.loads(analysis_json(a))
    assert "nan" not in json.dumps(d["techniques"]).lower()
    assert all(t["A0"] is None and t["verdict"] == "not applicable" for t in d["techniques"].values())


def test_unresolvable_dynamic_range_gives_no_verdict():
    """The modified linear technique at |q| = 1e-99, where X(q) != 0, has -W^-1 X H of size ~1e99 beside the unit block
    of A0: no rank test can be decided, and it says so, without reaching SLICOT's DORMQR (which can
    crash the process on such input) and without the cleaning of round-off zeroing A0's identity block."""
    m = _two_link(1.0)  # angles from the horizontal: X(0) != 0, so -W^-1 X H grows like 1 / |q|
    io = IO([0], ["q1"])
    op = operating_point(m, np.array([1e-99, 0.0]), io)
    with pytest.raises(ComputationError) as e:
        TECHNIQUES["modified_linear"](m, op, io)
    msg = str(e.value)
    assert "cannot be decided at double precision" in msg and "no verdict is given" in msg
    big = float(re.search(r"entries of A0 up to (\S+) ", msg).group(1))
    assert 1e98 < big < 1e101
    tol = float(re.search(r"tolerance at (\S+) ", msg).group(1))
    assert tol >= RESOLVABLE
    a = analyze(m, op, io, lel_check=False)
    ml = a.techniques["modified_linear"]
    assert not ml.applicable and ml.reason.startswith("cannot be evaluated: the rank test cannot be decided")
    assert a.techniques["reference"].applicable  # the others are unaffected


def test_staircase_keeps_the_identity_block_and_refuses_only_past_resolution():
    A = np.array([[0.0, 1.0], [1e12, 0.0]])
    B = np.array([[0.0], [1.0]])
    st = staircase(A, B)  # tolerance 4 eps 1e12 = 8.9e-4 < 1e-2: decided
    assert st.dim == 2 and st.tolerance == pytest.approx(4 * np.finfo(float).eps * 1e12)
    A[1, 0] = 1e14
    with pytest.raises(ComputationError):
        staircase(A, B)


def test_small_singular_value_gap_warns_with_the_singular_values():
    """hao n = 6 driven at joint 1, only q1 sensed: the Kalman matrix's rank is decided at a gap of 761."""
    m = hao_model(6)
    io = IO([0], ["q1"])
    ref = TECHNIQUES["reference"](m, operating_point(m, np.zeros(6), io), io)
    t = ref.controllability
    sv, r = t.singular_values, t.details.kalman_svd.rank
    assert 0 < r < sv.size and t.gap == pytest.approx(sv[r - 1] / sv[r])
    assert t.gap < 1e3
    want = (f"controllability Kalman rank {r} decided with a small singular-value gap: sigma_{r} = {sv[r - 1]:.3e}, "
            f"sigma_{r + 1} = {sv[r]:.3e} (ratio {t.gap:.3g}), tolerance {t.tolerance:.3e}")
    assert want in t.warnings, t.warnings
    # the verdict is not the Kalman rank's: the staircase decides, and says the two differ
    assert t.rank == 12 and any("the Kalman matrix rank with numpy's default tolerance is 8 of 12" in w for w in t.warnings)


def test_direct_gap_and_margin_warnings():
    t = svd_rank(np.diag([1.0, 1e-15, 1e-16]), 3, "controllability")
    assert t.rank == 2 and t.gap == pytest.approx(10.0)
    assert t.warnings == ["controllability Kalman rank 2 decided with a small singular-value gap: sigma_2 = 1.000e-15, "
                          "sigma_3 = 1.000e-16 (ratio 10), tolerance 6.661e-16"]
    # full rank by a hair: the staircase's smallest block is 1e-13 against a tolerance of 8.9e-16
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1e-13]])
    t = robust_test(A, B, "controllability", np.hstack([B, A @ B]))
    assert t.full
    assert "controllability: the float64 staircase decided full rank with a small margin: smallest block singular value " \
           "1.000e-13, tolerance 8.882e-16; the verdict is undecided" in t.warnings
    assert t.details.decision == "undecided" and t.details.extended.float64_dim == 2


def test_method_disagreement_warns_with_both_ranks():
    m = hao_model(2)
    a = analyze(m, io=IO([0], ["q1"]), lel_check=False)
    ml, ref = a.techniques["modified_linear"], a.techniques["reference"]
    assert not ml.controllability.full and ref.controllability.full
    want = (f"Modified linear technique disagrees with the reference: it says {ml.verdict} (rank C0 {ml.controllability.rank}/4, "
            f"rank O0 {ml.observability.rank}/4), the exact linearization says {ref.verdict} (rank C0 4/4, rank O0 "
            f"{ref.observability.rank}/4)")
    assert want in a.warnings, a.warnings


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
def test_warnings_reach_every_output(tmp_path):
    """The ill-conditioned W warning is in the JSON, the Markdown, the HTML, the LaTeX and the terminal table."""
    from conftest import run_cli

    from armrank.reports.render import render_report

    spec = tmp_path / "light.toml"
    spec.write_text('kind = "planar"\n[[links]]\njoint = "R"\nmass = 1.0\nlength = 0.5\n'
                    '[[links]]\njoint = "R"\nmass = 1e-10\nlength = 0.5\ninertia = 0.0\n')
    r = run_cli("analyze", str(spec))
    assert r.returncode == 0, r.stderr
    assert "ill-conditioned" in r.stdout and "1.33e+10" in r.stdout.replace("\n", " ")
    m = _two_link(1e-10, 0.0)
    a = analyze(m, lel_check=False)
    for suffix in (".json", ".md", ".html", ".tex"):
        text = render_report([a], str(tmp_path / f"r{suffix}")).read_text()
        assert "ill-conditioned" in text and "1.33e+10" in text, suffix
