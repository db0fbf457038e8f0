"""`armrank placement`: the minimal motor and sensor sets against one `analyze` run per set (the oracle)."""

from __future__ import annotations

import io
import itertools
import json
import re
from pathlib import Path

import pytest

from armrank.core.analysis import placement as pl
from armrank.core.analysis.pipeline import Request, analyze_request


def _oracle(target: str, kind: str, candidates: list[str], points: list[str], actuated=None):
    """Per set, whether the reference is full at every point, and its smallest distance, by separate analyses."""
    full, tau, techs = {}, {}, {}
    for k in range(1, len(candidates) + 1):
        for s in itertools.combinations(candidates, k):
            oks, ds = [], []
            for p in points:
                if kind == "motors":
                    a = analyze_request(Request(target, actuated=",".join(s), at=p))
                    rt = a.techniques["reference"].controllability
                else:
                    a = analyze_request(Request(target, sensed=",".join(s), actuated=actuated, at=p))
                    rt = a.techniques["reference"].observability
                oks.append(rt.full)
                ds.append(rt.details.distance.upper)
                techs[(s, p)] = {t: ((r.controllability if kind == "motors" else r.observability).full if r.applicable else None)
                                 for t, r in a.techniques.items() if t != "reference"}
            full[s], tau[s] = all(oks), min(ds)
    good = [s for s, ok in full.items() if ok]
    minimal = [s for s in good if not any(set(t) < set(s) for t in good)]
    return sorted(minimal, key=lambda s: (len(s), -tau[s])), techs


def _check(search, oracle_minimal, oracle_techs):
    assert search.minimal == oracle_minimal
    for r in search.rows:
        if r.evaluated:
            assert r.techniques == oracle_techs[(r.members, r.point)], (r.members, r.point)


def _printed(p) -> str:
    """What `armrank placement` prints (its table view), on a wide console so no line wraps."""
    from rich.console import Console

    from armrank.reports.placement import render_placement

    buf = io.StringIO()
    render_placement(p, Console(file=buf, width=400, color_system=None))
    return buf.getvalue()


def test_pendubot_minimal_sets_agree_with_separate_analyses(pendubot_placement):
    p = pendubot_placement
    # the answer first, with the distances as upper bounds rounded up (reports/precision.py): "{joint 1} tau 0.377; {joint 2} tau 0.0555"
    out = _printed(p)
    line = out.splitlines()[1]
    from armrank.reports.precision import upper_bound

    d1, d2 = (upper_bound(next(r.distance for r in p.motors.rows if r.members == m)) for m in (("1",), ("2",)))
    bound = r"tau (<= )?{}( \(not certified\))?"
    assert re.fullmatch(r"minimal motor sets \(exact reference controllable\): \{joint 1\} " + bound.format(re.escape(f"{d1:.3g}"))
                        + r"; \{joint 2\} " + bound.format(re.escape(f"{d2:.3g}")), line), line
    assert out.index(line) < out.index("motor sets: controllability")
    assert p.points == ("origin",) and p.actuated_for_sensors == (1,)
    _check(p.motors, *_oracle("pendubot", "motors", ["1", "2"], ["origin"]))
    _check(p.sensors, *_oracle("pendubot", "sensors", ["q1", "q2"], ["origin"], actuated="1"))
    # the answer is not trivial: each joint alone suffices, the larger distance (joint 1) first
    assert p.motors.minimal == [("1",), ("2",)]
    d = {r.members: r.distance for r in p.motors.rows}
    assert d[("1",)] > d[("2",)] > 0


def test_superset_skipping_is_sound_for_sensors(monkeypatch):
    # skip on the reference alone, so that it happens here, then check the skipped set by its own analysis
    monkeypatch.setattr(pl, "_all_full", lambda v: v.reference)
    p = pl.placement("pendubot")
    skipped = [r for r in p.sensors.rows if not r.evaluated]
    assert [r.members for r in skipped] == [("q1", "q2")]
    a = analyze_request(Request("pendubot", sensed="q1,q2", actuated="1"))
    assert a.techniques["reference"].observability.full
    assert "rows to D0" in p.sensors.note


def test_not_a_free_equilibrium_says_every_set_was_evaluated():
    p = pl.placement("two-link")  # its origin is held only with all motors (u0 = X(q0) != 0)
    assert all(r.evaluated for r in p.motors.rows)
    assert "equilibria change with the actuation" in p.motors.note
    assert p.motors.minimal == [("1", "2")]


@pytest.mark.slow
def test_lee_3link_at_equilibria_agrees_with_separate_analyses():
    p = pl.placement("lee-3link", "equilibria")
    assert len(p.points) == 8
    _check(p.motors, *_oracle("lee-3link", "motors", ["1", "2", "3"], list(p.points)))
    # the manual's Lee table (docs/presets.md): vertical, joint 1 only, with friction: the reference is controllable
    # at every equilibrium
    assert ("1",) in p.motors.minimal
    docs = Path(__file__).parents[1] / "docs"
    presets = (docs / "presets.md").read_text(encoding="utf-8")
    row = next(line for line in presets.splitlines() if line.startswith("| vertical, joint 1 only, friction |"))
    assert row.split("|")[3].strip() == "6/6"  # the reference column
    joint1 = [r for r in p.motors.rows if r.members == ("1",)]
    assert len(joint1) == 8 and all(r.evaluated and r.reference for r in joint1)
    # and the manual's placement paragraph (docs/placement.md): each single joint suffices at all eight equilibria
    assert "each single joint suffices at all eight" in (docs / "placement.md").read_text(encoding="utf-8").replace("\n", " ")
    assert sorted(p.motors.minimal) == [("1",), ("2",), ("3",)]
    # what `armrank placement lee-3link --at equilibria` prints first: the minimal motor sets with their distances
    from armrank.reports.precision import upper_bound

    out = _printed(p)
    line = next(x for x in out.splitlines() if x.startswith("minimal motor sets"))
    for m in p.motors.minimal:
        worst = min(r.distance for r in p.motors.rows if r.members == m)  # an upper bound: printed rounded up
        assert re.search(rf"\{{joint {m[0]}\}} tau (<= )?{re.escape(f'{upper_bound(worst):.3g}')}", line), (m, line)


def test_cli_placement_json_and_errors(tmp_path):
    from click.testing import CliRunner

    from armrank.cli.main import cli

    r = CliRunner().invoke(cli, ["placement", "pendubot", "--format", "json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["schema"] == "armrank.placement/1" and d["motors"]["minimal"] == [["1"], ["2"]]
    r = CliRunner().invoke(cli, ["placement", "pendubot"])
    assert r.exit_code == 0 and r.output.index("minimal motor sets") < r.output.index("motor sets: controllability")
    r = CliRunner().invoke(cli, ["placement", "pendubot", "--sensors", "velocity"])
    assert r.exit_code == 2 and "--sensors" in r.output and "q | dq | ee | all" in r.output
    r = CliRunner().invoke(cli, ["placement", "pendubot", "--at", "nowhere"])
    assert r.exit_code == 2 and "--at" in r.output


def test_report_placement_option_errors_name_the_option(tmp_path):
    from click.testing import CliRunner

    from armrank.cli.main import cli

    out = tmp_path / "r.md"
    r = CliRunner().invoke(cli, ["report", "pendubot", "--sensors", "q", "-o", str(out)])
    assert r.exit_code == 2 and "--sensors" in r.output and "--placement" in r.output and not out.exists()
    r = CliRunner().invoke(cli, ["report", "pendubot", "--placement", "nowhere", "-o", str(out), "--quiet"])
    assert r.exit_code == 2 and r.output.count("\n") == 1 and "--placement" in r.output and not out.exists()
    r = CliRunner().invoke(cli, ["report", "pendubot", "--placement", "--sensors", "velocity", "-o", str(out), "--quiet"])
    assert r.exit_code == 2 and "--sensors" in r.output and "q | dq | ee | all" in r.output and not out.exists()


def test_greedy_search_past_the_cap_says_so(monkeypatch):
    monkeypatch.setattr(pl, "EXHAUSTIVE", 1)
    p = pl.placement("planar-chain", n=2)
    assert not p.motors.exhaustive and "greedy search" in p.motors.note
    for s in p.motors.minimal:  # whatever it found suffices, by its own analysis
        assert analyze_request(Request("planar-chain", n=2, actuated=",".join(s))).techniques["reference"].controllability.full


def test_progress_counts_every_set_and_cancel_stops_between_sets():
    from armrank.core.analysis.pipeline import Cancelled

    seen = []
    p = pl.placement_of(Request("planar-chain", n=1), progress=lambda d, t, text: seen.append((d, t, text)))
    assert seen == [(0, 2, "motors 1 at origin"), (1, 2, "sensors q1 at origin"), (2, 2, "done")]
    assert p.motors.minimal == [("1",)] and p.sensors.minimal == [("q1",)]
    calls = []
    with pytest.raises(Cancelled):
        pl.placement_of(Request("planar-chain", n=1), progress=lambda *a: calls.append(a), cancelled=lambda: len(calls) >= 1)
    assert len(calls) == 1  # stopped before the second set
