"""The MATLAB report (``.mat``): written by ``armrank report``, read back with scipy.io.loadmat, every array equal
to the analysis's own, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.io as sio
from conftest import run_cli

from armrank.core.analysis.pipeline import analyze_request
from armrank.core.analysis.request import Request
from armrank.reports.matlab import SCHEMA, TECHNIQUES
from armrank.reports.render import BY_SUFFIX, FORMATS, render_report


def _text(x) -> str:
    """A MATLAB char array as loadmat returns it (``array(['word'])``, or an empty array for ``''``)."""
    return str(x[0]) if np.size(x) else ""


@pytest.fixture(scope="module")
def analyses():
    # the pendubot (one motor: the linear techniques disagree with the reference) at the origin and the upright
    return [analyze_request(Request.parse("pendubot")), analyze_request(Request.parse("pendubot", at="q=pi,0", actuated="1,2")),
            analyze_request(Request.parse("scara"))]


def test_mat_reads_back_with_the_analysis_arrays(analyses, tmp_path):
    out = render_report(analyses, str(tmp_path / "x.mat"))
    d = sio.loadmat(out)
    assert _text(d["schema"]) == SCHEMA == "armrank.mat/1"
    arr = d["analyses"]
    assert arr.shape == (1, 3)  # a struct array, in the report's order (two analyses of one arm stay two)
    for k, a in enumerate(analyses):
        e = arr[0, k]
        assert _text(e["arm"]) == a.model.name
        assert e["n"][0, 0] == a.model.n
        assert e["actuated"].tolist() == [[j + 1 for j in a.io.actuated]]
        assert [_text(s) for s in e["sensed"][0]] == list(a.io.sensed)
        assert np.array_equal(e["q"][:, 0], np.asarray(a.point.q, float)) and e["q"].shape == (a.model.n, 1)
        assert np.array_equal(e["u0"][:, 0], np.asarray(a.point.u, float))
        pt = e["point"][0, 0]
        assert _text(pt["label"]) == a.point.label and bool(pt["equilibrium"][0, 0]) == bool(a.point.equilibrium)
        assert set(TECHNIQUES) <= set(e.dtype.names)
        for tid, r in a.techniques.items():
            s = e[tid][0, 0]
            assert bool(s["applicable"][0, 0]) is bool(r.applicable)
            assert _text(s["verdict"]) == r.verdict and _text(s["reason"]) == (r.reason or "")
            if not r.applicable:
                assert s["A0"].size == 0
                continue
            for name, M in zip(("A0", "B0", "D0"), r.system(), strict=True):
                assert s[name].dtype == np.float64 and np.array_equal(s[name], M), (tid, name)  # exact, not close
            for kind, rt in zip(("controllability", "observability"), r.tests(), strict=True):
                t = s[kind][0, 0]
                assert (t["rank"][0, 0], t["required"][0, 0]) == (rt.rank, rt.required)
                assert bool(t["full"][0, 0]) is rt.full and bool(t["decided"][0, 0]) is rt.decided
                assert _text(t["word"]) == rt.word
                assert _text(t["decision"]) == (rt.details.decision or "float64 staircase")
    # the facts differ where they should: pendubot's one motor against both, and the verdicts the paper discusses
    e0, e1 = arr[0, 0], arr[0, 1]
    assert e0["actuated"].tolist() == [[1]] and e1["actuated"].tolist() == [[1, 2]]
    assert np.array_equal(e1["q"][:, 0], [np.pi, 0.0])
    assert bool(e1["reference"][0, 0]["controllability"][0, 0]["full"][0, 0])


def test_mat_variables_and_their_classes(analyses):
    """Three variables as MATLAB's ``whos`` lists them; the flags are written as numpy bools (MATLAB's logical
    class), which loadmat returns as uint8 0 / 1."""
    import io

    from armrank.reports.matlab import mat_bytes

    raw = mat_bytes(analyses[:1])
    assert [(name, cls) for name, _, cls in sio.whosmat(io.BytesIO(raw))] == [("schema", "char"), ("version", "char"), ("analyses", "struct")]
    e = sio.loadmat(io.BytesIO(raw))["analyses"][0, 0]
    flag = e["reference"][0, 0]["controllability"][0, 0]["full"]
    assert flag.dtype == np.uint8 and flag.tolist() == [[int(analyses[0].techniques["reference"].controllability.full)]]


def test_mat_is_a_registered_format_and_the_cli_writes_it(tmp_path):
    assert ".mat" in FORMATS and BY_SUFFIX[".mat"].name == "MAT"
    out = tmp_path / "p.mat"
    r = run_cli("report", "pendubot", "-o", str(out))
    assert r.returncode == 0, r.stderr
    d = sio.loadmat(str(out))
    a = analyze_request(Request.parse("pendubot"))
    assert np.array_equal(d["analyses"][0, 0]["reference"][0, 0]["A0"], a.techniques["reference"].A0)
    assert [p.name for p in tmp_path.iterdir()] == ["p.mat"]  # written atomically: no temporary file left
    r = run_cli("report", "pendubot", "-o", str(tmp_path / "p.docx"))
    assert r.returncode == 2 and ".mat" in r.stderr.split("allowed:")[1]
    r = run_cli("report", "--help")
    assert ".mat" in r.stdout


def test_a_cancelled_mat_writes_nothing(analyses, tmp_path):
    from armrank.core.errors import Cancelled
    from armrank.reports.files import Cancellation

    out = tmp_path / "x.mat"
    out.write_bytes(b"old")
    c = Cancellation()
    c.cancel()
    with pytest.raises(Cancelled):
        render_report(analyses[:1], str(out), cancel=c)
    assert out.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["x.mat"]
