"""The command line as a user runs it: exit codes, messages, JSON contract."""

import json

import pytest
from conftest import run_cli


def test_presets_lists_paper_arms():
    r = run_cli("presets")
    assert r.returncode == 0
    names = [line.split()[0] for line in r.stdout.splitlines()]
    assert names[:3] == ["scara", "two-link", "hao"]


@pytest.mark.parametrize(
    "args, needle",
    [
        (["analyze", "no-such-arm"], "no preset or spec file named 'no-such-arm'"),
        (["analyze", "hao", "--n", "0"], "--n"),
        (["analyze", "hao", "--n", "abc"], "'abc' is not a valid integer"),
        (["analyze", "hao", "--n", "31"], "1..30"),
        (["analyze", "scara", "--n", "3"], "fixed number of links"),
        (["analyze", "scara", "--actuated", "4"], "--actuated: joint 4 does not exist (allowed: 1..3)"),
        (["analyze", "scara", "--sensed", "q9"], "--sensed"),
        (["analyze", "scara", "--sensed", "ee"], "end-effector"),
        (["analyze", "scara", "--at", "q=1,2"], "--at"),
        (["analyze", "scara", "--set", "m9=1"], "unknown parameter"),
        (["analyze", "scara", "--set", "m1=-1"], "must be positive"),
        (["report", "scara", "-o", "x.docx"], "unknown report format"),
    ],
)
def test_bad_input_exits_2_with_one_line(args, needle):
    r = run_cli(*args)
    assert r.returncode == 2, r.stderr
    assert needle in r.stderr
    assert "Traceback" not in r.stderr + r.stdout
    if "allowed" in needle or args[:2] == ["analyze", "no-such-arm"]:
        assert len(r.stderr.strip().splitlines()) == 1


def test_no_such_arm_names_allowed_values():
    r = run_cli("analyze", "no-such-arm")
    assert "allowed: scara, two-link, hao" in r.stderr


def test_analyze_json_contract():
    r = run_cli("analyze", "scara", "--format", "json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["schema"] == "armrank.analysis/1"
    assert list(d) == sorted(d)
    assert set(d["techniques"]) == {"linearization", "linear", "modified_linear", "reference"}
    for tid, t in d["techniques"].items():
        for key in ("applicable", "reason", "A0", "B0", "D0", "controllability", "observability", "warnings"):
            assert key in t, (tid, key)
    lin = d["techniques"]["linear"]
    assert lin["applicable"] is False and lin["A0"] is None
    c = d["techniques"]["modified_linear"]["controllability"]
    assert {"rank", "required", "full", "singular_values", "tolerance", "method", "warnings"} <= set(c)
    assert c["rank"] == 6 and c["required"] == 6 and c["full"] is True
    assert d["techniques"]["reference"]["B0"][3][0] == pytest.approx(8.11281, rel=1e-5)
    assert {row["equation"] for row in d["audit"]} >= {"(31)", "(37)", "(38)"}
    assert d["operating_point"]["u"] == [0.0, 0.0, pytest.approx(-2.943)]


def test_analyze_json_is_deterministic():
    a = run_cli("analyze", "two-link", "--format", "json", env={"PYTHONHASHSEED": "1"})
    b = run_cli("analyze", "two-link", "--format", "json", env={"PYTHONHASHSEED": "2"})
    assert a.stdout == b.stdout and a.returncode == 0


def test_table_view_shows_side_by_side():
    r = run_cli("analyze", "scara", env={"COLUMNS": "160"})
    assert r.returncode == 0, r.stderr
    for s in ("linearization", "modified linear", "reference (exact)", "controllable", "observable", "reproduction audit"):
        assert s in r.stdout, s


def test_report_json_and_html(tmp_path):
    out = tmp_path / "paper.json"
    r = run_cli("report", "scara", "two-link", "-o", str(out))
    assert r.returncode == 0, r.stderr
    d = json.loads(out.read_text())
    assert [x["arm"]["name"] for x in d["analyses"]] == ["scara", "two-link"]
    h = tmp_path / "paper.html"
    assert run_cli("report", "scara", "-o", str(h)).returncode == 0
    assert "Reproduction audit" in h.read_text()


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
def test_report_writes_several_outputs_from_one_analysis(tmp_path):
    """``-o`` repeated: the same bytes as one process per format, and a bad suffix fails before any file is written."""
    outs = [tmp_path / f"one.{ext}" for ext in ("json", "md", "tex")]
    r = run_cli("report", "scara", "two-link", *[a for o in outs for a in ("-o", str(o))])
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("wrote ") == 3
    for o in outs:
        single = tmp_path / f"single{o.suffix}"
        assert run_cli("report", "scara", "two-link", "-o", str(single)).returncode == 0
        assert o.read_bytes() == single.read_bytes(), o.suffix
    bad = run_cli("report", "scara", "-o", str(tmp_path / "a.json"), "-o", str(tmp_path / "b.docx"))
    assert bad.returncode == 2 and "unknown report format" in bad.stderr and "b.docx" in bad.stderr
    assert not (tmp_path / "a.json").exists()


def test_unwritable_output_is_clear(tmp_path):
    r = run_cli("report", "scara", "-o", str(tmp_path / "missing" / "x.json"))
    assert r.returncode == 2 and "does not exist" in r.stderr


def test_table_view_shows_the_nonlinear_tests():
    """Accessibility and theorem LEL sit beside the linear techniques in the table view."""
    r = run_cli("analyze", "planar-chain", "--n", "2", "--actuated", "1", "--sensed", "ee", "--at", "q=0.3,pi/2",
                "--set", "plane=horizontal", "--no-matrices")
    assert r.returncode == 0, r.stderr
    text = " ".join(r.stdout.split())
    assert "accessibility (Lie) │ accessible: rank 4 / 4 at depth 4" in text
    assert "LEL (end effector) │ does not hold: theorem LEL is for tau in R^n" in text


@pytest.mark.parametrize("columns", ["80", "100", "160"])
def test_matrix_rows_are_never_broken(columns):
    """Every printed matrix row keeps its closing bracket on its own line, at any terminal width;
    the header writes u0 with the one formatter (no numpy spacing)."""
    r = run_cli("analyze", "scara", env={"COLUMNS": columns})
    assert r.returncode == 0, r.stderr
    opens = closes = 0
    for line in r.stdout.splitlines():
        opens += line.count("┌") + line.count("└")
        closes += line.count("┐") + line.count("┘")
        assert line.count("┌") == line.count("┐") and line.count("└") == line.count("┘"), line
    assert opens == closes > 0
    assert "u0 = [0, 0, -2.943]" in " ".join(r.stdout.split())


def test_tui_opens_a_preset_by_name_and_names_what_it_takes(monkeypatch):
    """``armrank tui pendubot`` opens the preset (it was refused as a missing file); a name that is neither a preset
    nor a file lists the presets and the file kinds, exit 2."""
    pytest.importorskip("textual")
    from click.testing import CliRunner

    import armrank.tui.app as tui_app
    from armrank.cli.main import cli

    seen = {}

    def fake_run_app(target=None, base=None, tip=None, *, preset=None):
        seen.update(target=target, preset=preset)
        return 0

    monkeypatch.setattr(tui_app, "run_app", fake_run_app)
    r = CliRunner().invoke(cli, ["tui", "pendubot"])
    assert r.exit_code == 0 and seen == {"target": None, "preset": "pendubot"}, r.output
    r = CliRunner().invoke(cli, ["tui", "pendubott"])
    assert r.exit_code == 2 and "'pendubott' is neither a preset nor a file" in r.output
    assert "pendubot" in r.output.split("allowed:")[1] and ".toml" in r.output
    r = CliRunner().invoke(cli, ["tui", "pendubot", "--tip", "link2"])
    assert r.exit_code == 2 and "--tip" in r.output
