"""Random bytes and random or tampered JSON/TOML given to ``analyze``, ``diff`` and ``report GRID.json``
(issue 16): each run ends in exit 0 or 2 (``diff`` also 1, "changed") with exactly one stderr line on
error and none on success, within bounded time and memory, and writes no half a file.

Every example runs ``armrank`` in a subprocess under ``resource`` limits (address space 1 GiB, 10 s of
CPU) and a wall-clock timeout.  A few examples run in ``make test``; ``-m slow`` runs hundreds."""

from __future__ import annotations

import json
import math
import os
import resource
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

EXAMPLES = Path(__file__).resolve().parent.parent / "core" / "examples"
GOLDEN = Path(__file__).resolve().parent / "golden"
AS_LIMIT = 1 << 30  # bytes of address space
CPU_LIMIT = 10  # seconds of CPU
WALL_LIMIT = 40  # seconds on the clock (the machine may be shared)

FAST = settings(max_examples=2, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
SLOW = settings(max_examples=25, deadline=None, database=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


def _limits() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (AS_LIMIT, AS_LIMIT))
    resource.setrlimit(resource.RLIMIT_CPU, (CPU_LIMIT, CPU_LIMIT))


def run_limited(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONSAFEPATH="1", ARMRANK_CACHE_DIR="", OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    t = time.monotonic()
    p = subprocess.run([sys.executable, "-c", "from armrank.cli.main import main; main()", *args], cwd=str(cwd), env=env,
                       capture_output=True, text=True, errors="replace", timeout=WALL_LIMIT, preexec_fn=_limits)
    if p.returncode < 0:
        pytest.fail(f"armrank {' '.join(args)} killed by {signal.Signals(-p.returncode).name} after {time.monotonic() - t:.1f} s")
    return p


def check_outcome(p: subprocess.CompletedProcess, ok: set[int]) -> None:
    """Exit ``ok`` with a silent stderr, or exit 2 with one line ``armrank: error: ...``."""
    lines = p.stderr.splitlines()
    if p.returncode == 2:
        assert len(lines) == 1 and lines[0].startswith("armrank: error: "), p.stderr
    else:
        assert p.returncode in ok, f"exit {p.returncode}: {p.stderr[-2000:]}"
        assert p.stderr == "", p.stderr[-2000:]


# ----------------------------------------------------------------------------- the documents

SPECIAL_NUMBERS = [0, -1, 1, 2, 31, 10**400, -(10**30), 1e308, -1e-320, 1e-15, math.nan, math.inf, -math.inf, 0.5, 1e9, 1e10]
scalars = st.one_of(st.none(), st.booleans(), st.sampled_from(SPECIAL_NUMBERS), st.integers(), st.floats(allow_nan=True),
                    st.text(max_size=30), st.sampled_from(["R", "P", "q1", "ee", "reference", "pbh", "<script>", "armrank.sweep/1",
                                                            "armrank.analysis/1", "controllable", ""]))
json_values = st.recursive(scalars, lambda kids: st.lists(kids, max_size=6) | st.dictionaries(st.text(max_size=12), kids, max_size=6),
                           max_leaves=40)


def _paths(doc, prefix=()):
    """Every path (a tuple of keys and indices) into a JSON tree, the root first."""
    yield prefix
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from _paths(v, (*prefix, i))


@st.composite
def tampered(draw, doc):
    """``doc`` with one to three of its values replaced by random ones, deleted, or (lists) emptied or repeated."""
    doc = json.loads(json.dumps(doc))
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p in _paths(doc) if p]
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = doc
        for k in path[:-1]:
            parent = parent[k]
        key = path[-1]
        how = draw(st.sampled_from(["replace", "replace", "replace", "delete", "scale", "grow"]))
        if how == "delete":
            del parent[key]
        elif how == "scale" and isinstance(parent[key], int | float) and not isinstance(parent[key], bool):
            parent[key] = parent[key] * draw(st.sampled_from([-1, 0, 1e-300, 1e300, 1e9, math.nan]))
        elif how == "grow" and isinstance(parent[key], list):
            parent[key] = parent[key] * draw(st.sampled_from([0, 2, 3]))
        else:
            parent[key] = draw(json_values)
    return doc


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v if x is not None) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(x)}" for k, x in v.items() if x is not None) + "}"
    return '""'  # TOML has no null


def to_toml(doc: dict) -> str:
    """A spec dict as TOML: scalars first, then ``[[links]]`` tables (enough for a spec file; nulls are dropped)."""
    out = [f"{json.dumps(k)} = {_toml_value(v)}" for k, v in doc.items() if k != "links" and v is not None]
    links = doc.get("links")
    if isinstance(links, list) and all(isinstance(x, dict) for x in links):
        for link in links:
            out.append("[[links]]")
            out += [f"{json.dumps(k)} = {_toml_value(v)}" for k, v in link.items() if v is not None]
    elif links is not None:
        out.insert(0, f"links = {_toml_value(links)}")
    return "\n".join(out) + "\n"


@pytest.fixture(scope="module")
def valid(tmp_path_factory):
    """A valid analysis JSON (the golden report's SCARA), sweep grid and spec (the R-R-P example's first two links,
    quick to derive), the documents the tampered examples start from."""
    from armrank.core.analysis.request import Request
    from armrank.core.sweep.grid import SweepOptions
    from armrank.core.sweep.run import run_sweep
    from armrank.reports.sweep import sweep_json

    analysis = json.loads((GOLDEN / "paper.json").read_text())["analyses"][0]
    grid = json.loads(sweep_json(run_sweep(Request("two-link"), ["q1=0:1:2", "m2=1,2"], SweepOptions(techniques=("reference", "linear")))))
    spec = tomllib.loads((EXAMPLES / "planar_rrp.toml").read_text())
    spec["links"] = spec["links"][:2]
    spec["sensed"] = ["q1", "q2"]
    d = tmp_path_factory.mktemp("valid")
    (d / "a.json").write_text(json.dumps(analysis))
    return {"analysis": analysis, "grid": grid, "spec": spec, "a.json": d / "a.json"}


def _analyze(tmp_path: Path, name: str, data: bytes) -> None:
    (tmp_path / name).write_bytes(data)
    check_outcome(run_limited(["analyze", name, "--format", "json"], tmp_path), {0})


def _diff(tmp_path: Path, old: Path, data: bytes) -> None:
    (tmp_path / "new.json").write_bytes(data)
    check_outcome(run_limited(["diff", str(old), "new.json"], tmp_path), {0, 1})


def _report(tmp_path: Path, data: bytes) -> None:
    (tmp_path / "grid.json").write_bytes(data)
    out = tmp_path / "x.html"
    out.unlink(missing_ok=True)
    p = run_limited(["report", "grid.json", "-o", "x.html"], tmp_path)
    check_outcome(p, {0})
    assert out.exists() == (p.returncode == 0)
    assert not [f for f in os.listdir(tmp_path) if f.endswith(".tmp")]  # no half-written file left behind


def _dumps(doc) -> bytes:
    return json.dumps(doc).encode()


def _cases(scale: settings):
    """The three commands, each given random bytes, random JSON and a tampered valid document."""

    @scale
    @given(data=st.binary(max_size=3000), suffix=st.sampled_from([".toml", ".urdf", ".json"]))
    def analyze_bytes(tmp_path, valid, data, suffix):
        _analyze(tmp_path, "arm" + suffix, data)

    @(settings(scale, max_examples=1) if scale is FAST else scale)  # a spec that validates is derived and analysed: seconds
    @given(data=st.data())
    def analyze_spec(tmp_path, valid, data):
        doc = data.draw(tampered(valid["spec"]))
        _analyze(tmp_path, "arm.toml", to_toml(doc).encode())

    @scale
    @given(data=st.one_of(st.binary(max_size=3000), json_values.map(_dumps)))
    def diff_random(tmp_path, valid, data):
        _diff(tmp_path, valid["a.json"], data)

    @scale
    @given(data=st.data())
    def diff_tampered(tmp_path, valid, data):
        _diff(tmp_path, valid["a.json"], _dumps(data.draw(tampered(valid["analysis"]))))

    @scale
    @given(data=st.one_of(st.binary(max_size=3000), json_values.map(_dumps)))
    def report_random(tmp_path, valid, data):
        _report(tmp_path, data)

    @scale
    @given(data=st.data())
    def report_tampered(tmp_path, valid, data):
        _report(tmp_path, _dumps(data.draw(tampered(valid["grid"]))))

    return analyze_bytes, analyze_spec, diff_random, diff_tampered, report_random, report_tampered


(test_analyze_random_bytes, test_analyze_tampered_spec, test_diff_random, test_diff_tampered, test_report_random,
 test_report_tampered) = _cases(FAST)

(test_slow_analyze_random_bytes, test_slow_analyze_tampered_spec, test_slow_diff_random, test_slow_diff_tampered,
 test_slow_report_random, test_slow_report_tampered) = (pytest.mark.slow(t) for t in _cases(SLOW))


def test_limits_are_enforced(tmp_path):
    """The harness itself: a child that allocates past the limit fails, it does not take the machine."""
    p = subprocess.run([sys.executable, "-c", "b = bytearray(2 << 30)"], capture_output=True, preexec_fn=_limits, timeout=WALL_LIMIT)
    assert p.returncode != 0 and b"MemoryError" in p.stderr
