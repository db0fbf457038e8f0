"""Hostile input (issue 16): every file or option an adversary controls ends in exit 2 naming the field,
in bounded time and memory."""

import functools
import math
import os
import time

import pytest
from conftest import run_cli

from armrank.core.errors import InputError

ZERO = "/dev/zero"
needs_zero = pytest.mark.skipif(not os.path.exists(ZERO), reason="no /dev/zero")


# ----------------------------------------------------------------------------- part 1: bounded reads

@needs_zero
def test_read_capped_stops_at_the_cap():
    from armrank.core.readcap import read_capped

    with pytest.raises(InputError) as e:
        read_capped(ZERO, "target", 1000, "spec file")
    assert e.value.field == "target" and "larger than" in e.value.message


def test_read_capped_reads_a_file_at_the_cap_exactly(tmp_path):
    from armrank.core.readcap import read_capped

    p = tmp_path / "f"
    p.write_bytes(b"x" * 1000)
    assert read_capped(str(p), "target", 1000) == b"x" * 1000
    p.write_bytes(b"x" * 1001)
    with pytest.raises(InputError):
        read_capped(str(p), "target", 1000)


def test_read_capped_text_refuses_non_utf8(tmp_path):
    from armrank.core.readcap import read_capped_text

    p = tmp_path / "f.toml"
    p.write_bytes(b"name = '\xff'")
    with pytest.raises(InputError, match="not UTF-8"):
        read_capped_text(str(p), "target", 100)


@pytest.mark.parametrize("args", [["diff", "big.json", "big.json"], ["report", "big.json", "-o", "x.html"]], ids=["diff", "report"])
def test_json_that_would_fill_the_memory_is_refused_before_parsing(tmp_path, args):
    """24 MiB of ``{},`` parses into 8 million dicts (about 0.6 GB): refused from the text, at once."""
    (tmp_path / "big.json").write_text("[" + "{}," * (8 << 20) + "{}]")
    t = time.monotonic()
    r = run_cli(*args, cwd=str(tmp_path))
    assert r.returncode == 2 and time.monotonic() - t < 20, r.stderr
    assert "'big.json' would take about 832 MiB of memory to parse (allowed: a " in r.stderr and len(r.stderr.splitlines()) == 1
    assert not (tmp_path / "x.html").exists()


def test_the_json_memory_estimate_bounds_what_parsing_takes():
    """From above, for the documents armrank writes (an analysis, a sweep grid): measured with tracemalloc."""
    import json
    import tracemalloc

    from armrank.core.analysis.request import Request
    from armrank.core.readcap import json_memory
    from armrank.core.sweep.run import run_sweep
    from armrank.reports.sweep import sweep_json

    golden = os.path.join(os.path.dirname(__file__), "golden", "paper.json")  # the paper's two arms, every technique
    with open(golden, encoding="utf-8") as f:
        docs = [f.read(), sweep_json(run_sweep(Request("two-link"), ["q1=0:1:6", "m2=1,2"]))]
    for text in docs:
        tracemalloc.start()
        doc = json.loads(text)
        used = tracemalloc.get_traced_memory()[0]
        tracemalloc.stop()
        assert used <= json_memory(text) <= 4 * used, (used, json_memory(text))
        del doc


@needs_zero
def test_every_loader_is_capped(tmp_path):
    from armrank.core.arms.spec import load_spec
    from armrank.reports.diff import load_report

    for ext in ("toml", "json", "urdf"):
        os.symlink(ZERO, tmp_path / f"z.{ext}")
    with pytest.raises(InputError, match="larger than"):
        load_spec(str(tmp_path / "z.toml"))
    with pytest.raises(InputError, match="larger than") as e:
        load_report(str(tmp_path / "z.json"), "NEW")
    assert e.value.field == "NEW"
    from armrank.core.arms.urdf import load_urdf

    with pytest.raises(InputError, match="larger than"):
        load_urdf(str(tmp_path / "z.urdf"))


def test_deeply_nested_json_report_is_refused(tmp_path):
    from armrank.reports.diff import load_report

    p = tmp_path / "deep.json"
    p.write_text("[" * 200_000 + "]" * 200_000)
    with pytest.raises(InputError) as e:
        load_report(str(p), "OLD")
    assert e.value.field == "OLD"


@needs_zero
@pytest.mark.parametrize("args", [("analyze", ZERO), ("diff", "OLD.json", ZERO)])
def test_cli_dev_zero_exits_2_quickly(tmp_path, args):
    (tmp_path / "OLD.json").write_text('{"schema": "armrank.analysis/1"}')
    t = time.monotonic()
    r = run_cli(*args, cwd=str(tmp_path), timeout=30)
    assert time.monotonic() - t < 15  # interpreter start included, on a loaded machine
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "larger than" in lines[0]


# ----------------------------------------------------------------------------- part 2: URDF bounds and validation

def _urdf(tmp_path, text: str, name: str = "r.urdf") -> str:
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def _chain(n: int = 2) -> str:
    from armrank.core.arms.urdf import planar_chain_urdf

    return planar_chain_urdf(n)


LOOP = '<joint name="back" type="continuous"><parent link="link2"/><child link="link1"/><axis xyz="0 1 0"/></joint></robot>'
CYCLE = ('<link name="a"/><link name="b"/><joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>'
         '<joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint></robot>')


@pytest.mark.parametrize("edit, field, words", [
    (lambda t: t.replace("</robot>", LOOP), "r.urdf: link 'link1'", "several parents"),
    (lambda t: t.replace("</robot>", CYCLE), "r.urdf: link 'a'", "loop"),
    (lambda t: t.replace('<mass value="0.3"/>', '<mass value="-1"/>', 1), "r.urdf: link 'link1' mass", "not a mass"),
    (lambda t: t.replace('<mass value="0.3"/>', '<mass value="nan"/>', 1), "r.urdf: link 'link1' mass", "not a mass"),
    (lambda t: t.replace('<mass value="0.3"/>', '<mass value="inf"/>', 1), "r.urdf: link 'link1' mass", "not a mass"),
    (lambda t: t.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 0 0"/>', 1), "r.urdf: joint 'joint1' axis", "not a direction"),
    (lambda t: t.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 nan 0"/>', 1), "r.urdf: joint 'joint1' axis", "not a direction"),
    (lambda t: t.replace('ixx="0.00225"', 'ixx="-0.00225"', 1), "r.urdf: link 'link1' inertia", "principal moments"),
    (lambda t: t.replace('ixx="0.00225"', 'ixx="5"', 1), "r.urdf: link 'link1' inertia", "principal moments"),
])
def test_urdf_bad_topology_and_inertials_name_the_link(tmp_path, edit, field, words):
    from armrank.core.arms.urdf import load_urdf

    text = _chain()
    assert 'ixx="0.00225"' in text  # the edits above find what they replace
    with pytest.raises(InputError) as e:
        load_urdf(_urdf(tmp_path, edit(text)))
    assert e.value.field == field and words in e.value.message


def test_urdf_axis_is_normalized(tmp_path):
    from armrank.core.arms.urdf import load_urdf

    m = load_urdf(_urdf(tmp_path, _chain().replace('<axis xyz="0 1 0"/>', '<axis xyz="0 2 0"/>', 1)))
    assert m.joints[0].axis == (0.0, 1.0, 0.0)


def test_urdf_chain_longer_than_30_moving_joints_is_refused(tmp_path):
    from armrank.core.arms.urdf import MAX_JOINTS, load_urdf

    assert load_urdf(_urdf(tmp_path, _chain(MAX_JOINTS))).n == MAX_JOINTS
    with pytest.raises(InputError, match=f"has {MAX_JOINTS + 1} moving joints") as e:
        load_urdf(_urdf(tmp_path, _chain(MAX_JOINTS + 1)))
    assert e.value.field == "tip"


def test_malformed_urdf_prints_one_line_with_the_syntax_error(tmp_path):
    _urdf(tmp_path, '<robot name="x"><link name="a"/>\n<link name="b" <joint>', "bad.urdf")
    r = run_cli("analyze", "bad.urdf", cwd=str(tmp_path), timeout=60)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "line 2, column 16" in r.stderr, r.stderr


# ----------------------------------------------------------------------------- part 3: sweeps

@pytest.fixture(scope="module")
def grid_dict():
    """A real sweep file's content (pendubot on a 3 x 2 grid), to tamper with."""
    import json

    from armrank.core.analysis.request import Request
    from armrank.core.sweep.grid import SweepOptions
    from armrank.core.sweep.run import run_sweep
    from armrank.reports.canonical import dumps, sweep_dict

    res = run_sweep(Request("pendubot"), ["q1=0:1:3", "q2=0,0.5"], SweepOptions(techniques=("reference", "linear"),
                    metrics=("controllability", "observability", "lel", "distance")))
    return json.loads(dumps(sweep_dict(res)))


def test_the_untampered_grid_reads_back(grid_dict):
    from armrank.core.sweep.gridfile import result_from_dict

    res = result_from_dict(grid_dict)
    assert res.done == 6 and res.shape == (3, 2)


def _set(path, value):
    def edit(d):
        *head, last = path
        for k in head:
            d = d[k]
        d[last] = value
    return edit


@pytest.mark.parametrize("edit, field", [
    (_set(("points", 3), "garbage"), "target points[3]"),
    (_set(("points",), [1] * 6), "target points[0]"),
    (_set(("points",), [None] * 5), "target points"),
    (_set(("points", 0, "index"), [2, 1]), "target points[0].index"),
    (_set(("points", 0, "q"), [0.0, float("nan")]), "target points[0].q"),
    (_set(("points", 0, "techniques", "bogus"), {"applicable": True}), "target points[0].techniques"),
    (_set(("points", 0, "techniques", "reference", "ctrb_rank"), 99), "target points[0].techniques.reference.ctrb_rank"),
    (_set(("points", 0, "techniques", "reference", "ctrb_pbh"), "big"), "target points[0].techniques.reference.ctrb_pbh"),
    (_set(("points", 0, "techniques", "reference", "ctrb_tau"), -1.0), "target points[0].techniques.reference.ctrb_tau"),
    (_set(("points", 0, "techniques", "reference", "obsv_tau_lower"), 1e9), "target points[0].techniques.reference.obsv_tau_lower"),
    (_set(("techniques",), ["bogus"]), "target techniques"),
    (_set(("techniques",), []), "target techniques"),
    (_set(("metrics",), ["nope"]), "target metrics"),
    (_set(("actuated",), [0, 99]), "target actuated"),
    (_set(("sensed",), ["q7"]), "target sensed"),
    (_set(("axes", 0, "values", 0), float("nan")), "target axes[0].values"),
    (_set(("axes", 0, "name"), "q9"), "target axes[0].name"),
    (_set(("arm", "n"), 10**6), "target arm"),
    (_set(("hold",), "sometimes"), "target hold"),
])
def test_a_tampered_grid_is_refused_naming_the_field(grid_dict, edit, field):
    import copy

    from armrank.core.sweep.gridfile import result_from_dict

    d = copy.deepcopy(grid_dict)
    edit(d)
    with pytest.raises(InputError) as e:
        result_from_dict(d)
    assert e.value.field == field, e.value


def test_cli_tampered_grid_exits_2_not_a_report(grid_dict, tmp_path):
    import json

    d = dict(grid_dict, techniques=["bogus"])
    (tmp_path / "g.json").write_text(json.dumps(d))
    r = run_cli("report", "g.json", "-o", "r.html", cwd=str(tmp_path), timeout=60)
    assert r.returncode == 2 and r.stderr.startswith("armrank: error: TARGET techniques:"), r.stderr
    assert not (tmp_path / "r.html").exists()


def test_huge_axis_count_is_refused_before_allocating():
    import resource

    from armrank.core.arms.targets import load_model
    from armrank.core.sweep.grid import MAX_POINTS, parse_over

    m = load_model("pendubot")
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    for text in ("q1=0:1:1000000000000", f"q1=0:1:{MAX_POINTS + 1}", "q1=0:1:" + "9" * 5000):
        with pytest.raises(InputError, match="out of range") as e:
            parse_over(text, m)
        assert e.value.field == "over q1"
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 100_000  # kB: nothing big was allocated
    assert len(parse_over(f"q1=0:1:{1000}", m).values) == 1000


@pytest.mark.parametrize("text", ["garbage", "tcp://", "tcp://host", "http://h:1", "tcp://h:99999", "tcp://h:1/x"])
def test_scheduler_address_is_checked(text):
    from armrank.core.sweep.executors import check_scheduler

    with pytest.raises(InputError) as e:
        check_scheduler(text)
    assert e.value.field == "scheduler"
    assert check_scheduler("tcp://127.0.0.1:8786") == "tcp://127.0.0.1:8786"


@pytest.mark.slow  # 4-10 s: make test stays well under 10 minutes on CI; make test-slow (CI) runs it
def test_a_scheduler_that_never_answers_times_out(monkeypatch):
    """A local socket that accepts and never replies (127.0.0.1 only): the sweep gives up after the connect timeout."""
    pytest.importorskip("distributed")
    import socket

    from armrank.core.analysis.request import Request
    from armrank.core.sweep import executors
    from armrank.core.sweep.grid import SweepOptions
    from armrank.core.sweep.run import run_sweep

    monkeypatch.setattr(executors, "CONNECT_TIMEOUT_S", 1)
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(4)
    try:
        t = time.monotonic()
        with pytest.raises(InputError, match="no answer within 1 s|Timed out") as e:
            run_sweep(Request("pendubot"), ["q1=0:1:2"], SweepOptions(techniques=("reference",)),
                      scheduler=f"tcp://127.0.0.1:{srv.getsockname()[1]}")
        assert e.value.field == "scheduler" and time.monotonic() - t < 10
    finally:
        srv.close()


@pytest.mark.parametrize("opt", ["-o", "--report", "--plot"])
def test_sweep_output_directories_are_checked_before_the_sweep(tmp_path, opt):
    path = {"-o": "/nonexistent/g.json", "--report": "/nonexistent/r.html", "--plot": "/nonexistent/p.png"}[opt]
    args = ["sweep", "pendubot", "--over", "q1=0:1:2000"]
    args += [opt, path] if opt == "-o" else ["-o", "g.json", opt, path]
    t = time.monotonic()
    r = run_cli(*args, "--scheduler", "tcp://127.0.0.1:1", cwd=str(tmp_path), timeout=60)
    assert r.returncode == 2 and r.stderr == f"armrank: error: {opt}: directory '/nonexistent' does not exist\n", r.stderr
    assert time.monotonic() - t < 8  # the 2000 points and the scheduler were never tried
    assert not (tmp_path / "g.json").exists()


# ----------------------------------------------------------------------------- part 4: honest numbers

def test_absurd_gravity_is_refused_at_the_door_and_json_stays_json():
    r = run_cli("analyze", "scara", "--set", "g=1e308", "--format", "json", timeout=120)
    assert r.returncode == 2 and r.stdout == "" and r.stderr.startswith("armrank: error: --set g: '1e308' is out of range")
    r = run_cli("analyze", "scara", "--set", "g=1e10", "--format", "json", timeout=120)
    assert r.returncode == 2 and r.stderr.startswith("armrank: error: --set g: 1e+10 is out of range")


def test_large_but_physical_gravity_gives_json_on_stdout():
    import json

    r = run_cli("analyze", "scara", "--set", "g=1e9", "--format", "json", timeout=120)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["arm"]["name"] == "scara"  # no LAPACK lines before it


def test_huge_coordinates_are_refused():
    from armrank.core.arms.targets import load_model
    from armrank.core.model.io import IO
    from armrank.core.operating.point import parse_at

    m = load_model("two-link")
    with pytest.raises(InputError, match="out of range") as e:
        parse_at("q=1e308,1e308", m, IO([0, 1], ["q1", "q2"]))
    assert e.value.field == "at"


def test_big_coordinates_that_are_accepted_are_answered_with_finite_numbers():
    """1e99 rad is a float like any other: the answer must be finite, never equilibrium with NaN u."""
    import math

    from armrank.core.analysis.pipeline import Request, analyze_request

    a = analyze_request(Request("two-link", at="q=1e99,1e99"))
    op = a.point
    assert all(math.isfinite(float(v)) for v in op.u)


@pytest.mark.parametrize("tol", ["nan", "inf", "-1", "-inf"])
def test_diff_refuses_tolerances_that_disable_it(tmp_path, tol):
    (tmp_path / "a.json").write_text('{"schema": "armrank.analysis/1"}')
    r = run_cli("diff", "a.json", "a.json", "--rtol", tol, cwd=str(tmp_path), timeout=60)
    assert r.returncode == 2 and "--rtol" in r.stderr and "not a tolerance" in r.stderr
    r = run_cli("diff", "a.json", "a.json", "--atol", tol, cwd=str(tmp_path), timeout=60)
    assert r.returncode == 2 and "--atol" in r.stderr


@pytest.mark.parametrize("new", [math.nan, math.inf, 10**400], ids=["nan", "inf", "huge-int"])
def test_diff_sees_a_number_turned_non_finite_or_huge(tmp_path, new):
    """A NaN compared as "no change" with any number, inf with -inf, and a 400-digit integer exited 3 (OverflowError);
    the property test found the last."""
    import json

    from armrank.reports.diff import diff_files

    golden = os.path.join(os.path.dirname(__file__), "golden", "paper.json")
    with open(golden, encoding="utf-8") as f:
        doc = json.load(f)
    (tmp_path / "old.json").write_text(json.dumps(doc))
    doc["analyses"][0]["techniques"]["reference"]["B0"][3][0] = new
    (tmp_path / "new.json").write_text(json.dumps(doc))
    d = diff_files(str(tmp_path / "old.json"), str(tmp_path / "new.json"))
    assert d.changed and d.matrices
    assert not diff_files(str(tmp_path / "new.json"), str(tmp_path / "new.json")).changed  # NaN against NaN: no change


@pytest.mark.parametrize("doc, field", [
    ({"analyses": 5}, "OLD analyses"),
    ({"analyses": [5]}, "OLD analyses[0]"),
    ({"analyses": [{"arm": 5}]}, "OLD analyses[0].arm"),
    ({"techniques": {"linear": 5}}, "OLD (analysis).techniques.linear"),
    ({"techniques": {"linear": {"A0": 5}}}, "OLD (analysis).techniques.linear.A0"),
    ({"techniques": {"linear": {"A0": [[0.0, 1.0], []]}}}, "OLD (analysis).techniques.linear.A0"),  # found by the property test
    ({"techniques": {"linear": {"controllability": [1]}}}, "OLD (analysis).techniques.linear.controllability"),
])
def test_diff_of_a_broken_report_names_the_field(tmp_path, doc, field):
    import json

    from armrank.reports.diff import load_report

    p = tmp_path / "a.json"
    p.write_text(json.dumps({"schema": "armrank.analysis/1", **doc}))
    with pytest.raises(InputError) as e:
        load_report(str(p), "OLD")
    assert e.value.field == field


@pytest.mark.parametrize("edit, field, words", [
    (lambda t: t.replace("mass = 0.3", "mass = " + "9" * 400, 1), "links.1.mass", "out of range"),
    (lambda t: t.replace("length = 0.3", "length = 1e308", 1), "links.1.length", "out of range"),
    (lambda t: t.replace("length = 0.3", "length = 1e10", 1), "links.1.length", "out of range"),
    (lambda t: t.replace('zero = "down"', 'zero = "down"\nsensed = ' + "[" * 100_000 + "]" * 100_000),
     "p.toml", "nested too deeply"),
])
def test_absurd_spec_numbers_name_the_field(tmp_path, edit, field, words):
    from armrank.core.arms.presets import get_preset
    from armrank.core.arms.spec import load_spec, spec_to_toml

    text = spec_to_toml(get_preset("pendubot").spec())
    assert "mass = 0.3" in text and "length = 0.3" in text and 'zero = "down"' in text
    p = tmp_path / "p.toml"
    p.write_text(edit(text))
    with pytest.raises(InputError) as e:
        load_spec(str(p))
    assert e.value.field.startswith("p.toml") and e.value.field.endswith(field) and words in e.value.message, e.value


# ----------------------------------------------------------------------------- part 5: the equation cache

LATEX = r"A_{0} = \begin{bmatrix} 0 & 1 \\ - \frac{g}{l_{2}} & 0 \end{bmatrix}"
SCRIPT = '<svg xmlns="http://www.w3.org/2000/svg"><script>alert(1)</script></svg>'


def _fresh_and_entry(tmp_path, monkeypatch):
    from armrank.reports import mathsvg

    monkeypatch.setenv("ARMRANK_CACHE_DIR", "")
    mathsvg.latex_svg.cache_clear()
    fresh = mathsvg.latex_svg(LATEX)
    monkeypatch.setenv("ARMRANK_CACHE_DIR", str(tmp_path))
    mathsvg.latex_svg.cache_clear()
    assert mathsvg.latex_svg(LATEX) == fresh
    (entry,) = tmp_path.rglob("*.svg")
    return mathsvg, fresh, entry


def _checksummed(text: str) -> bytes:
    import hashlib

    return (hashlib.sha256(text.encode()).hexdigest() + "\n" + text).encode()


@pytest.mark.parametrize("content", [
    b"garbage",
    b"\xff\xfe\x00binary\x80",
    SCRIPT.encode(),
    _checksummed(SCRIPT),  # the right checksum does not make markup safe
    _checksummed('<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0" onload="alert(1)" /></svg>'),
    _checksummed('<svg xmlns="http://www.w3.org/2000/svg"><rect fill="url(javascript:alert(1))" /></svg>'),
    _checksummed('<svg xmlns="http://www.w3.org/2000/svg"><foreignObject /></svg>'),
    _checksummed('<!DOCTYPE svg [<!ENTITY a "b">]><svg xmlns="http://www.w3.org/2000/svg">&a;</svg>'),
    _checksummed("</span><img src=x onerror=alert(1)>"),
    "TRUNCATE",
])
def test_a_bad_cache_entry_is_discarded_and_recomputed(tmp_path, monkeypatch, content):
    mathsvg, fresh, entry = _fresh_and_entry(tmp_path, monkeypatch)
    good = entry.read_bytes()
    entry.write_bytes(good[: len(good) // 2] if content == "TRUNCATE" else content)
    mathsvg.latex_svg.cache_clear()
    html = mathsvg.math_html(LATEX)
    assert fresh in html and "script" not in html and "onerror" not in html
    assert entry.read_bytes() == good  # typeset again and stored again


def test_every_equation_of_a_report_passes_the_cache_check():
    """The validator accepts what ziamath draws for the report's equations (else the cache would never hit)."""
    from armrank.reports import mathsvg

    for latex in (LATEX, r"\dot{z}_{1} = z_{2}", r"\sqrt{x^{2}} + \sin{\left(z_{11} \right)} \alpha \text{ rank } 4",
                  r"\left( x \right) \hat{x} \overline{y} \cdots"):
        for inline in (False, True):
            assert mathsvg.safe_svg(mathsvg.latex_svg.__wrapped__(latex, inline)), latex


# ----------------------------------------------------------------------------- part 6: names

def test_a_preset_wins_over_a_same_named_directory(tmp_path):
    (tmp_path / "pendubot").mkdir()
    r = run_cli("analyze", "pendubot", "--format", "json", cwd=str(tmp_path), timeout=120)
    assert r.returncode == 0, r.stderr
    import json

    assert json.loads(r.stdout)["arm"]["name"] == "pendubot"
    r = run_cli("analyze", "./pendubot", cwd=str(tmp_path), timeout=60)
    assert r.returncode == 2 and r.stderr == "armrank: error: TARGET: './pendubot' is a directory, not a spec file\n"


def test_is_path():
    from armrank.core.arms.targets import is_path

    assert not is_path("pendubot") and is_path("./pendubot") and is_path("arms/pendubot") and is_path("pendubot.toml")


def test_the_audit_goes_by_identity_not_by_name(tmp_path):
    """A user's 2-link spec saved as scara.toml is not the paper's SCARA: no audit rows; the preset keeps its audit."""
    from armrank.core.analysis.pipeline import Request, analyze_request
    from armrank.core.arms.presets import get_preset
    from armrank.core.arms.spec import spec_to_toml

    (tmp_path / "scara.toml").write_text(spec_to_toml(get_preset("pendubot").spec()).replace('name = "pendubot"', 'name = "scara"'))
    mine = analyze_request(Request(str(tmp_path / "scara.toml")))
    assert mine.model.name == "scara" and mine.model.paper_preset is None and mine.audit == []
    paper = analyze_request(Request("scara"))
    assert paper.model.paper_preset == "scara" and len(paper.audit) > 0


def test_empty_actuated_is_refused():
    from armrank.core.model.io import parse_actuated

    for text in ("", "  "):
        with pytest.raises(InputError, match="no joints given") as e:
            parse_actuated(text, 3)
        assert e.value.field == "actuated"
    assert parse_actuated(None, 3) == [0, 1, 2] and parse_actuated("none", 3) == []


def test_cli_and_tui_agree_on_the_papers_parameters():
    """scara --set J1=0: the CLI refuses it, so the TUI's check and a Request's params do too (one rule)."""
    from armrank.core.analysis.pipeline import Request, analyze_request
    from armrank.core.arms.targets import load_model
    from armrank.tui.session import check_param

    with pytest.raises(InputError) as cli:
        load_model("scara", sets={"J1": "0"})
    assert cli.value.field == "set J1"
    with pytest.raises(InputError) as tui:
        check_param("J1", "0", {}, strict=load_model("scara").kind == "verbatim")
    assert tui.value.message == cli.value.message
    with pytest.raises(InputError):
        analyze_request(Request("scara", params={"J1": 0.0}))
    # a derived model takes a zero inertia, in both
    assert check_param("I1", "0", {}, strict=load_model("pendubot").kind == "verbatim") == 0.0


# ----------------------------------------------------------------------------- part 7: signals and file modes

def _wait_for_cpu(pid: int, seconds: float, wall: float = 180.0) -> None:
    """Until process ``pid`` has used ``seconds`` of CPU (user + system, /proc/PID/stat), at most ``wall`` seconds."""
    tick = os.sysconf("SC_CLK_TCK")
    end = time.monotonic() + wall
    while time.monotonic() < end:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        if (int(fields[11]) + int(fields[12])) / tick >= seconds:
            return
        time.sleep(0.1)


@pytest.mark.slow  # 4-10 s: make test stays well under 10 minutes on CI; make test-slow (CI) runs it
def test_sigterm_keeps_what_the_sweep_did_and_exits_143(tmp_path):
    import json
    import signal
    import subprocess
    import sys

    env = dict(os.environ, PYTHONSAFEPATH="1")
    p = subprocess.Popen([sys.executable, "-c", "from armrank.cli.main import main; main()", "sweep", "pendubot",
                          "--over", "q1=0:1:200000", "--technique", "reference", "-o", "g.json"],
                         cwd=str(tmp_path), env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for_cpu(p.pid, 8.0)  # started and computing (a chunk at a time): CPU seconds, not wall, so load does not matter
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 143, err
    assert "terminated; kept" in err
    d = json.loads((tmp_path / "g.json").read_text())
    assert 0 < d["done"] < 200000 and d["complete"] is False
    assert sum(pt is not None for pt in d["points"]) == d["done"]


def test_outputs_keep_the_mode_they_replace_else_the_umask(tmp_path):
    from armrank.reports.files import write_atomic

    old = os.umask(0o027)
    try:
        new = tmp_path / "new.json"
        write_atomic(new, "{}")
        assert new.stat().st_mode & 0o777 == 0o640
        kept = tmp_path / "kept.json"
        kept.write_text("old")
        os.chmod(kept, 0o600)
        write_atomic(kept, "{}")
        assert kept.stat().st_mode & 0o777 == 0o600 and kept.read_text() == "{}"
    finally:
        os.umask(old)
    os.umask(0o002)
    try:
        write_atomic(tmp_path / "shared.json", "{}")
        assert (tmp_path / "shared.json").stat().st_mode & 0o777 == 0o664
    finally:
        os.umask(old)


@pytest.mark.slow  # 4-10 s: make test stays well under 10 minutes on CI; make test-slow (CI) runs it
def test_sigterm_stops_a_process_pool_within_seconds(tmp_path):
    import signal
    import subprocess
    import sys

    env = dict(os.environ, PYTHONSAFEPATH="1")
    p = subprocess.Popen([sys.executable, "-c", "from armrank.cli.main import main; main()", "sweep", "pendubot",
                          "--over", "q1=0:1:100000", "--technique", "reference", "--workers", "2", "-o", "g.json"],
                         cwd=str(tmp_path), env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(6)
    p.send_signal(signal.SIGTERM)
    t = time.monotonic()
    _, err = p.communicate(timeout=120)
    assert p.returncode == 143, err
    assert time.monotonic() - t < 6  # the workers are terminated, not waited for (their chunks take minutes)
    assert (tmp_path / "g.json").exists()


# ----------------------------------------------------------------------------- part 8: a full disk

def _disk_full(*args):
    import errno

    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def test_a_full_disk_names_the_output_and_keeps_the_old_file(tmp_path, monkeypatch):
    from click.testing import CliRunner

    from armrank.cli.main import cli
    from armrank.reports import files

    old = tmp_path / "x.json"
    old.write_text("the old report")
    monkeypatch.setattr(files.os, "fsync", _disk_full)  # the data is written, then the disk is full
    r = CliRunner().invoke(cli, ["report", "two-link", "-o", str(old)])
    assert r.exit_code == 2, r.output
    assert f"-o: cannot write {str(old)!r}: No space left on device; the old file is kept" in r.stderr
    assert len(r.stderr.splitlines()) == 1
    assert old.read_text() == "the old report"
    assert os.listdir(tmp_path) == ["x.json"]  # no temporary file left


def test_a_full_disk_under_the_sweeps_own_options(tmp_path, monkeypatch):
    from click.testing import CliRunner

    from armrank.cli.main import cli
    from armrank.reports import files

    real = files.os.fsync

    def full_for_html(fd):
        if os.path.basename(os.readlink(f"/proc/self/fd/{fd}")).startswith(".r.html."):  # the report's temporary file
            _disk_full()
        real(fd)

    if not os.path.isdir("/proc/self/fd"):
        pytest.skip("no /proc/self/fd")
    monkeypatch.setattr(files.os, "fsync", full_for_html)
    r = CliRunner().invoke(cli, ["sweep", "two-link", "--over", "q1=0:1:2", "--technique", "reference", "-o", str(tmp_path / "g.json"),
                                 "--report", str(tmp_path / "r.html")])
    assert r.exit_code == 2, r.output
    assert r.stderr.startswith("armrank: error: --report: cannot write") and "No space left on device" in r.stderr
    assert (tmp_path / "g.json").exists() and not (tmp_path / "r.html").exists()


def test_a_file_size_limit_in_a_real_process_exits_2(tmp_path):
    """The kernel refuses the write (RLIMIT_FSIZE: EFBIG, as a full disk gives ENOSPC): exit 2, one line, old file kept."""
    import resource
    import signal
    import subprocess
    import sys

    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))

    out = tmp_path / "x.json"
    out.write_text("old")
    p = subprocess.run([sys.executable, "-c", "from armrank.cli.main import main; main()", "report", "two-link", "-o", "x.json"],
                       cwd=str(tmp_path), env=dict(os.environ, PYTHONSAFEPATH="1"), capture_output=True, text=True, timeout=120,
                       preexec_fn=limit)
    assert p.returncode == 2, p.stderr
    assert p.stderr == "armrank: error: -o: cannot write 'x.json': File too large; the old file is kept\n"
    assert out.read_text() == "old" and os.listdir(tmp_path) == ["x.json"]


# ----------------------------------------------------------------------------- part 9: SIGTERM anywhere is "terminated", 143

def _wait_until_sigterm_is_caught(pid: int, timeout: float = 30) -> None:
    """Until the process has a handler for SIGTERM (``SigCgt`` in /proc; skip where there is none)."""
    status = f"/proc/{pid}/status"
    if not os.path.exists(status):
        pytest.skip("no /proc/PID/status")
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        with open(status, encoding="ascii") as f:
            caught = next((int(line.split()[1], 16) for line in f if line.startswith("SigCgt:")), 0)
        if caught & (1 << (15 - 1)):
            return
        time.sleep(0.01)
    pytest.fail("the handler for SIGTERM was never installed")


@pytest.mark.parametrize("args", [
    ["sweep", "planar-chain", "--n", "6", "--over", "q1=0:1:3", "-o", "g.json"],  # still deriving
    ["report", "planar-chain", "--n", "9", "--engine", "symbolic", "-o", "r.json"],
], ids=["sweep-before-it-starts", "report"])
def test_sigterm_before_the_work_exits_143_with_nothing_written(tmp_path, args):
    import signal
    import subprocess
    import sys

    p = subprocess.Popen([sys.executable, "-c", "from armrank.cli.main import main; main()", *args], cwd=str(tmp_path),
                         env=dict(os.environ, PYTHONSAFEPATH="1"), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_until_sigterm_is_caught(p.pid)  # main() has run: now importing sympy and deriving the chain (seconds)
    time.sleep(0.2)
    assert p.poll() is None
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=60)
    assert (p.returncode, err) == (143, "armrank: terminated\n")
    assert os.listdir(tmp_path) == []  # nothing half-written


def test_sigterm_and_sigint_are_told_apart():
    from armrank.cli.exitcodes import Exit
    from armrank.cli.signals import Terminated, stop_status

    assert stop_status(Terminated()) == (Exit.TERMINATED, "terminated")
    assert stop_status(KeyboardInterrupt()) == (Exit.INTERRUPTED, "interrupted")


# ----------------------------------------------------------------------------- part 10: a verdict that hangs on one small number

def _decisive_within(c) -> bool:
    """Whether a rank test's deciding number is within 1e3 of its tolerance (the staircase's, as the README says)."""
    from armrank.core.linear.rank import UNSURE

    st = c.details.staircase
    if st.full:
        return st.margin < UNSURE * st.tolerance
    return max(st.neglected, st.rounded_away) > st.tolerance / UNSURE


@functools.cache
def _light_link(m2: str):
    from armrank.core.analysis.pipeline import Request, analyze_request

    return analyze_request(Request("planar-chain", n=2, actuated="1", sets={"m2": m2}))


@pytest.mark.parametrize("m2", ["1e-9", "1e-15"])  # the verdicts flipped C/U/U/C for 1e-6/1e-9/1e-12/1e-15
def test_every_technique_says_when_a_light_link_decides_the_verdict(m2):
    """No technique decides at float64 with its deciding number within 1e3 of the tolerance: it is re-decided,
    with a warning that gives both numbers."""
    from armrank.core.linear.rank import FLOAT64

    a = _light_link(m2)
    for tid, t in a.techniques.items():
        for c in (t.controllability, t.observability):
            if _decisive_within(c):
                assert c.details.decision != FLOAT64, (m2, tid, c.kind)
                st = c.details.staircase
                assert any(f"{st.tolerance:.3e}" in w for w in c.warnings), (m2, tid, c.warnings)


def test_the_light_links_linearization_is_re_decided_not_rounded_away():
    c = _light_link("1e-15").techniques["linearization"].controllability
    assert c.details.staircase.rounded_away == pytest.approx(1e-15 * 9.81 * 0.15 / 0.00225, rel=1e-6)  # m2 g lc2 / W22
    assert c.details.decision == "decided at 50 digits" and c.full  # A0's coupling is there, 6.54e-13
    assert any("entries of A0/B0 up to 6.540e-13 were rounded to zero" in w and "tolerance 3.158e-13" in w for w in c.warnings)


def test_a_deficiency_after_rounding_is_undecided_without_extended_precision():
    import numpy as np

    from armrank.core.linear.common import clean, rounded_away
    from armrank.core.linear.rank import UNDECIDED, robust_test

    A21 = np.array([[-40.0, 0.0], [0.0, -6.5e-13]])  # the second link's stiffness, below clean's 1e-13 x 40
    assert rounded_away(A21) == 6.5e-13 and clean(A21)[1, 1] == 0.0 and rounded_away(np.eye(2)) == 0.0
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [clean(A21), np.zeros((2, 2))]])
    B = np.array([[0.0], [0.0], [89.0], [0.0]])
    t = robust_test(A, B, "controllability", np.hstack([B, A @ B]), cleaned=rounded_away(A21))
    assert t.rank == 2 and t.details.decision == UNDECIDED
    assert any("6.500e-13" in w for w in t.warnings)
    quiet = robust_test(A, B, "controllability", np.hstack([B, A @ B]))  # nothing rounded away: an exact zero, decided
    assert quiet.details.decision == "float64 staircase" and not quiet.warnings


# ----------------------------------------------------------------------------- part 11: Dask sweeps that hang or are stopped

@pytest.fixture(scope="module")
def _local_cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp", host="127.0.0.1",
                                  scheduler_port=0, dashboard_address=None) as cluster:
        yield cluster


@pytest.fixture
def dask_cluster(_local_cluster, monkeypatch):
    """An in-process Dask cluster whose worker runs every chunk but the ones ``hang`` names until ``release``
    is set; ``started`` counts the chunks begun."""
    import threading

    from armrank.core.sweep import executors

    real = executors.evaluate_chunk
    state = {"hang": lambda indices: False, "release": threading.Event(), "started": 0, "cluster": _local_cluster}

    def chunk(recipe, axes, opts, indices, *a, **k):
        state["started"] += 1
        if state["hang"](indices):
            state["release"].wait(120)
        return real(recipe, axes, opts, indices, *a, **k)

    monkeypatch.setattr(executors, "evaluate_chunk", chunk)  # the function the Dask workers call
    try:
        yield state
    finally:
        state["release"].set()


def test_a_hung_dask_chunk_ends_the_sweep_keeping_the_points_done(dask_cluster, tmp_path):
    from click.testing import CliRunner

    from armrank.cli.main import cli

    dask_cluster["hang"] = lambda indices: 19 in indices  # the last chunk never finishes
    out = tmp_path / "g.json"
    t = time.monotonic()
    r = CliRunner().invoke(cli, ["sweep", "two-link", "--over", "q1=0:1:20", "--technique", "reference", "--metric", "controllability",
                                 "--scheduler", dask_cluster["cluster"].scheduler_address, "--chunk-timeout", "1", "-o", str(out)])
    assert time.monotonic() - t < 30
    assert r.exit_code == 3, r.output
    assert r.stderr == (f"armrank: error: no chunk finished on the Dask cluster within 1 s: a worker hangs or is lost; "
                        f"2 points were not computed; kept 18 of 20 points in {out} (slow chunks need a larger --chunk-timeout)\n")
    import json

    d = json.loads(out.read_text())
    assert d["done"] == 18 and d["complete"] is False and d["points"][19] is None and d["points"][17] is not None
    assert any(n.startswith("stopped: no chunk finished") for n in d["notes"])


def test_a_signal_stops_a_dask_sweep_and_cancels_its_futures(dask_cluster):
    import signal

    from armrank.cli import signals
    from armrank.core.analysis.request import Request
    from armrank.core.sweep.grid import SweepOptions
    from armrank.core.sweep.run import run_sweep

    dask_cluster["hang"] = lambda indices: indices[0] >= 10  # the rest wait: the sweep is mid-way when the signal comes
    seen = []

    def progress(done, total):
        seen.append(done)
        if done == 10:
            os.kill(os.getpid(), signal.SIGTERM)  # recorded, then delivered once the futures are cancelled

    signals.install()
    try:
        t = time.monotonic()
        res = run_sweep(Request("two-link"), ["q1=0:1:40"], SweepOptions(techniques=("reference",), metrics=("controllability",)),
                        scheduler=dask_cluster["cluster"].scheduler_address, chunk=5, progress=progress)
        assert time.monotonic() - t < 30
        assert signals.stop_status() == (signals.Exit.TERMINATED, "terminated")
    finally:
        signals.restore_default()
        signals._received.clear()
    assert res.interrupted and not res.stopped and res.done == 10
    sched = dask_cluster["cluster"].scheduler
    deadline = time.monotonic() + 10
    while sched.tasks and time.monotonic() < deadline:  # cancelled: the scheduler forgets every chunk
        time.sleep(0.1)
    assert not sched.tasks


@pytest.mark.slow
def test_sigterm_to_a_dask_sweep_in_a_real_process_exits_143(dask_cluster, tmp_path):
    import json
    import signal
    import subprocess
    import sys

    dask_cluster["hang"] = lambda indices: indices[0] >= 9
    p = subprocess.Popen([sys.executable, "-c", "from armrank.cli.main import main; main()", "sweep", "two-link", "--over", "q1=0:1:20",
                          "--technique", "reference", "--metric", "controllability", "--scheduler",
                          dask_cluster["cluster"].scheduler_address, "-o", "g.json"],
                         cwd=str(tmp_path), env=dict(os.environ, PYTHONSAFEPATH="1"), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while dask_cluster["started"] < 5 and time.monotonic() < deadline and p.poll() is None:  # three chunks done, two threads hang
        time.sleep(0.1)
    time.sleep(0.5)
    p.send_signal(signal.SIGTERM)
    t = time.monotonic()
    _, err = p.communicate(timeout=60)
    assert time.monotonic() - t < 10
    assert p.returncode == 143, err
    assert err.endswith("armrank: terminated; kept 9 of 20 points\n")
    assert json.loads((tmp_path / "g.json").read_text())["done"] == 9
