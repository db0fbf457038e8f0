"""`armrank diff`: exit codes, ordering of changes, tolerances, both report shapes, schema mismatch."""

import copy
import json
from pathlib import Path

import pytest
from conftest import run_cli

GOLDEN = Path(__file__).parent / "golden" / "paper.json"


@pytest.fixture(scope="module")
def base() -> dict:
    return json.loads(GOLDEN.read_text())


def write(tmp_path, name, doc) -> str:
    p = tmp_path / name
    p.write_text(json.dumps(doc))
    return str(p)


def test_no_change_exit_0(tmp_path, base):
    r = run_cli("diff", str(GOLDEN), write(tmp_path, "same.json", base))
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("no change")


def test_verdict_flip_listed_first_exit_1(tmp_path, base):
    new = copy.deepcopy(base)
    t = new["analyses"][1]["techniques"]["modified_linear"]
    t["controllability"].update(rank=3, full=False)
    t["verdict"] = "uncontrollable, observable"
    t["A0"][2][1] = 0.5
    t["warnings"].append("a new warning")
    new["analyses"][0]["techniques"]["linear"]["applicable"] = True
    r = run_cli("diff", str(GOLDEN), write(tmp_path, "new.json", new))
    assert r.returncode == 1, r.stderr
    out = r.stdout
    assert out.index("Verdict flips (1)") < out.index("Changed matrices") < out.index("Applicability") < out.index("Warnings")
    assert "two-link@origin modified_linear controllability: rank 4/4 (full) -> rank 3/4 (deficient)" in out
    assert "two-link@origin modified_linear A0: 1 entries moved\n    (3,2): 0 -> 0.5" in out
    assert "scara@origin linear: false -> true" in out
    assert "new: two-link@origin modified_linear: a new warning" in out
    assert "verdict" not in out.split("Other changes")[-1] if "Other changes" in out else True


def test_tolerance_only_change(tmp_path, base):
    new = copy.deepcopy(base)
    b = new["analyses"][0]["techniques"]["reference"]["B0"]
    b[3][0] = b[3][0] * (1 + 1e-7)
    p = write(tmp_path, "tol.json", new)
    strict = run_cli("diff", str(GOLDEN), p)
    assert strict.returncode == 1 and "scara@origin reference B0: 1 entries moved" in strict.stdout
    loose = run_cli("diff", str(GOLDEN), p, "--rtol", "1e-6")
    assert loose.returncode == 0, loose.stdout
    absolute = run_cli("diff", str(GOLDEN), p, "--rtol", "0", "--atol", "1e-3")
    assert absolute.returncode == 0


def test_single_analysis_shape_and_json_format(tmp_path, base):
    one = copy.deepcopy(base["analyses"][1])
    other = copy.deepcopy(one)
    other["techniques"]["linearization"]["observability"].update(rank=2, full=False)
    r = run_cli("diff", write(tmp_path, "a.json", one), write(tmp_path, "b.json", other), "--format", "json")
    assert r.returncode == 1
    d = json.loads(r.stdout)
    assert d["changed"] is True
    assert d["verdicts"] == [{"analysis": "two-link@origin", "technique": "linearization", "test": "observability",
                              "old": {"rank": 4, "required": 4, "full": True}, "new": {"rank": 2, "required": 4, "full": False}}]


def test_markdown_format_for_a_pull_request(tmp_path, base):
    new = copy.deepcopy(base)
    new["analyses"] = new["analyses"][:1]
    r = run_cli("diff", str(GOLDEN), write(tmp_path, "gone.json", new), "--format", "markdown")
    assert r.returncode == 1
    assert r.stdout.startswith("## armrank diff:")
    assert "### Applicability changes (1)" in r.stdout and "two-link@origin: true -> false analysis removed" in r.stdout


def test_schema_mismatch_is_a_clear_error(tmp_path, base):
    new = copy.deepcopy(base)
    new["schema"] = "armrank.analysis/2"
    r = run_cli("diff", str(GOLDEN), write(tmp_path, "v2.json", new))
    assert r.returncode == 2
    assert "schema: " in r.stderr and "different schema versions cannot be compared" in r.stderr
    assert "'armrank.analysis/1'" in r.stderr and "'armrank.analysis/2'" in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("content, needle", [
    (None, "does not exist"),
    ("{not json", "is not JSON"),
    ('{"a": 1}', "is not an armrank report"),
])
def test_bad_input_exit_2(tmp_path, content, needle):
    p = tmp_path / "bad.json"
    if content is not None:
        p.write_text(content)
    r = run_cli("diff", str(p), str(GOLDEN))
    assert r.returncode == 2 and needle in r.stderr and "OLD" in r.stderr
    assert "Traceback" not in r.stderr


def test_negative_tolerance_rejected():
    r = run_cli("diff", str(GOLDEN), str(GOLDEN), "--rtol", "-1")
    assert r.returncode == 2


def _distance(doc: dict) -> dict:
    return doc["analyses"][0]["techniques"]["linearization"]["observability"]["details"]["distance"]


def test_each_field_is_compared_at_its_own_precision(base):
    """reports/precision.py: a bracket's bound is known to ~3 digits (accuracy 2e-2), so a move in its 5th
    digit is no change even at rtol 0; the minimiser s is not compared at all (older reports still hold it);
    a 12-digit field still follows --rtol/--atol, and a bound that moves by more than a unit of its 3rd
    digit is reported."""
    from armrank.reports.diff import diff_docs

    new = copy.deepcopy(base)
    d = _distance(new)
    d["lower"] = d["lower"] * (1 + 3e-5)
    d["upper"] = d["upper"] * (1 - 3e-5)
    d["s"] = [x * 1.001 + 1e-4 for x in d.get("s", [0.5, 0.1])]
    assert not diff_docs(base, new, rtol=0, atol=0).changed
    del d["s"]
    assert not diff_docs(base, new, rtol=0, atol=0).changed
    d["upper"] = _distance(base)["upper"] * 1.05
    paths = [o["path"] for o in diff_docs(base, new, rtol=0, atol=0).other]
    assert paths == ["scara@origin: techniques.linearization.observability.details.distance.upper"]
    new = copy.deepcopy(base)
    new["analyses"][0]["techniques"]["linearization"]["observability"]["details"]["distance"]["scale"] *= 1 + 1e-6
    assert diff_docs(base, new, rtol=1e-9, atol=0).changed and not diff_docs(base, new, rtol=1e-5, atol=0).changed


def test_a_round_off_residual_is_compared_in_absolute_terms(base):
    from armrank.reports.diff import diff_docs

    pend = json.loads((GOLDEN.parent / "placement-pendubot.json").read_text())
    st = pend["techniques"]["modified_linear"]["controllability"]["details"]["staircase"]
    new = copy.deepcopy(pend)
    new["techniques"]["modified_linear"]["controllability"]["details"]["staircase"]["neglected"] = st["tolerance"] / 3
    assert not diff_docs(pend, new, rtol=0, atol=0).changed  # both below the tolerance: round-off, no change
    new["techniques"]["modified_linear"]["controllability"]["details"]["staircase"]["neglected"] = st["tolerance"] * 50
    assert diff_docs(pend, new, rtol=0, atol=0).changed


def test_matrix_rows_are_written_at_once_as_entry_by_entry():
    """precision.apply rounds a matrix row of floats in one to_quanta call: the same floats as written() entry by
    entry (the analysis' A0 of the 30-link chain is 60 rows of 60)."""
    import numpy as np

    from armrank.core.analysis.pipeline import build_analysis
    from armrank.reports import precision
    from armrank.reports.canonical import analysis_dict

    doc = analysis_dict(build_analysis("planar-chain", n=5, at="q=0.3,0.1,-0.2,0.4,0.2"))
    rows = doc["techniques"]["reference"]["A0"]
    assert len(rows[0]) > 8
    rng = np.random.default_rng(0)
    raw = [[float(v) * (1 + 1e-13 * rng.standard_normal()) for v in row] for row in rows]
    fast = {"techniques": {"reference": {"A0": [list(r) for r in raw]}}}
    precision.apply(fast)
    anc_rule = precision.rule_for("techniques.reference.A0.#.#")
    assert anc_rule is not None and anc_rule.kind == "absolute"
    for row, got in zip(raw, fast["techniques"]["reference"]["A0"], strict=True):
        anc = ({"techniques": {"reference": {"A0": raw}}}, {"reference": {"A0": raw}}, {"A0": raw}, raw, row)
        assert got == [precision.written(v, anc_rule, anc) for v in row]
