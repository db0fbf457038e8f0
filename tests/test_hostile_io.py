"""Shared files are untrusted, a cancelled job keeps its work, and every run is bounded (issue 24): outputs, signals
to the whole process group, bounds on the inputs, honest errors.  Each reproduction runs in a process under
resource limits (tests/limits.py) in an empty directory, with the equation cache off."""

from __future__ import annotations

import os
import stat
import time

import pytest
from limits import limited_cli

from armrank.core.errors import InputError

# ----------------------------------------------------------------------------- outputs


def test_a_read_only_output_is_refused_naming_o(tmp_path):
    out = tmp_path / "ro.json"
    out.write_text("old")
    out.chmod(0o444)
    r = limited_cli("report", "two-link", "-q", "-o", "ro.json", cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.decode() == ("armrank: error: -o: 'ro.json' is read-only (mode 444); it is not replaced "
                                 "(allowed: a writable file or a new name (chmod u+w to replace it))\n")
    assert out.read_text() == "old" and sorted(os.listdir(tmp_path)) == ["ro.json"]


def test_set_uid_and_set_gid_bits_are_never_carried_over(tmp_path):
    out = tmp_path / "su.json"
    out.write_text("old")
    out.chmod(0o6755)
    r = limited_cli("report", "two-link", "-q", "-o", "su.json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert stat.S_IMODE(out.stat().st_mode) == 0o755


@pytest.mark.parametrize("cmd", [("report", "two-link"), ("sweep", "two-link", "--over", "q1=0:1:3")])
def test_an_output_name_too_long_for_the_temporary_file_is_refused_before_the_work(tmp_path, cmd):
    name = "a" * 248 + ".json"  # legal (253 bytes), but '.NAME.XXXXXXXX.tmp' beside it would not be
    t = time.monotonic()
    r = limited_cli(*cmd, "-o", name, cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.decode() == (f"armrank: error: -o: the file name '{'a' * 40}'... is 253 bytes long "
                                 "(allowed: at most 241 bytes: the temporary file written beside it adds 14)\n")
    assert time.monotonic() - t < 5 and os.listdir(tmp_path) == []


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
def test_a_spec_file_name_that_is_not_utf8_is_shown_with_replacement_characters(tmp_path):
    spec = b'kind = "planar"\n[[links]]\njoint = "R"\nmass = 1\nlength = 0.5\n'
    name = os.fsdecode(b"ar\xffm.toml")
    (tmp_path / name).write_bytes(spec)
    r = limited_cli("report", name, "-q", "-o", "x.html", "-o", "x.md", "-o", "x.tex", "-o", "x.json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "ar\ufffdm" in (tmp_path / "x.md").read_text(encoding="utf-8")
    s = limited_cli("sweep", name, "--over", "q1=0:1:3", "-o", "g.json", cwd=tmp_path)
    assert s.returncode == 0, s.stderr
    assert '"target":"ar\ufffdm.toml"' in (tmp_path / "g.json").read_text(encoding="utf-8")
    a = limited_cli("analyze", name, "--no-matrices", cwd=tmp_path)
    assert a.returncode == 0 and a.stdout.decode("utf-8").startswith("ar\ufffdm — ")


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
def test_the_pdf_fallback_never_replaces_an_existing_file(tmp_path, monkeypatch, paper):
    from armrank.reports import render
    from armrank.reports.pdf import PdfUnavailable

    def no_pango(html, cancel=None):
        raise PdfUnavailable("WeasyPrint cannot load its system libraries (no Pango); install Pango >= 1.44")

    monkeypatch.setattr(render, "html_to_pdf", no_pango)
    mine = tmp_path / "x.html"
    mine.write_text("mine")
    with pytest.raises(PdfUnavailable, match="the HTML report was not written either: .*x.html exists and is kept"):
        render.render_report([paper["two-link"]], str(tmp_path / "x.pdf"))
    assert mine.read_text() == "mine" and sorted(os.listdir(tmp_path)) == ["x.html"]
    mine.unlink()
    with pytest.raises(PdfUnavailable, match="wrote the HTML report .*x.html instead"):  # no file there: it is written
        render.render_report([paper["two-link"]], str(tmp_path / "x.pdf"))
    assert mine.read_text().startswith("<!DOCTYPE html>")


def test_check_writable_refuses_a_name_that_cannot_be_encoded(tmp_path, monkeypatch):
    from armrank.reports import files

    monkeypatch.setattr(files.os, "fsencode", lambda p: str(p).encode("ascii"))
    with pytest.raises(InputError, match="cannot be encoded as a file name here") as e:
        files.check_writable(str(tmp_path / "é.json"), "-o")
    assert e.value.field == "-o"


# ----------------------------------------------------------------------------- cancelled work is kept

def _children_cpu(pid: int) -> tuple[int, float]:
    """How many children ``pid`` has, and the CPU seconds they used (from /proc)."""
    tick = os.sysconf("SC_CLK_TCK")
    count, cpu = 0, 0.0
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            count += 1
            cpu += (int(fields[11]) + int(fields[12])) / tick
    return count, cpu


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="no /proc")
def test_sigterm_to_the_whole_group_keeps_the_points_done_and_exits_143(tmp_path):
    """``timeout``, systemd, Slurm and CI cancel a job by signalling its process group: the workers ignore it, the
    parent stops them and writes the points done (it used to die of BrokenProcessPool with no grid)."""
    import json
    import signal
    import subprocess
    import sys

    from limits import _limit

    p = subprocess.Popen([sys.executable, "-c", "from armrank.cli.main import main; main()", "sweep", "pendubot",
                          "--over", "q1=-pi:pi:2000", "--workers", "2", "-o", "g.json"], cwd=str(tmp_path),
                         env=dict(os.environ, PYTHONSAFEPATH="1", ARMRANK_CACHE_DIR=""), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, start_new_session=True, preexec_fn=_limit)
    try:
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:  # both workers computing, a few chunks (125 points, about 2 s each) done
            count, cpu = _children_cpu(p.pid)
            if count >= 2 and cpu >= 12:  # the model built in each (a few s), then chunks
                break
            time.sleep(0.2)
        os.killpg(p.pid, signal.SIGTERM)
        t = time.monotonic()
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    assert p.returncode == 143, err
    assert time.monotonic() - t < 10
    assert b"BrokenProcessPool" not in err
    d = json.loads((tmp_path / "g.json").read_text())
    assert 0 < d["done"] < 2000 and d["complete"] is False, (d["done"], cpu)
    assert err.decode().endswith(f"armrank: terminated; kept {d['done']} of 2000 points\n")
    assert os.listdir(tmp_path) == ["g.json"]  # no temporary file left


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
def test_workers_are_capped_at_the_cores_with_a_note(tmp_path):
    r = limited_cli("sweep", "two-link", "--over", "q1=0:1:4", "--workers", "64", "-o", "g.json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    cores = len(os.sched_getaffinity(0))
    assert f"note: --workers 64 is more than the {cores} cores here: using {cores}\n".encode() in r.stderr


# ----------------------------------------------------------------------------- bounds

@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
def test_a_stiff_arm_gets_figure_1_in_seconds(tmp_path):
    """b2 = 1000 on a 1 g link: max |eig A0| = 5.5e5, explicit DOP853 ran past 60 s; Radau takes about 1 s."""
    t = time.monotonic()
    r = limited_cli("report", "planar-chain", "--n", "2", "--set", "b2=1000", "--set", "m2=1e-3", "-q", "-o", "s.html", cwd=tmp_path)
    assert r.returncode == 0 and r.stderr == b"", r.stderr
    assert time.monotonic() - t < 20  # about 7 s whole process on a shared 2-core machine
    html = (tmp_path / "s.html").read_text()
    assert 'alt="response of the nonlinear and linear models"' in html and "left out" not in html


def test_when_the_budget_is_spent_figure_1_is_left_out_with_a_note(monkeypatch, paper):
    import functools

    from armrank.core.nonlinear import simulation
    from armrank.reports import figures
    from armrank.reports.context import report_view

    sim = simulation.simulate(paper["two-link"], budget_s=0.0, max_evals=10)
    assert sim.nonlinear is None and "was stopped after 0 s or 10 evaluations (a stiff arm)" in sim.note
    assert sim.linear  # the linear models are still drawn from expm
    monkeypatch.setattr(figures, "simulate", functools.partial(simulation.simulate, budget_s=0.0, max_evals=10))
    svg, caption, note = figures.response_svg(paper["two-link"], "f")
    assert svg == "" and caption and note.startswith("Figure left out: the nonlinear model's integration (DOP853) was stopped")
    view = report_view([paper["two-link"]], figures=True)
    arm = view["arms"][0]
    assert arm.figures["response"] == "" and any(w.startswith("Figure left out") for w in arm.warnings)
    from armrank.reports.html import render_html

    html = render_html([paper["two-link"]], view=view)
    assert "(the response of the nonlinear and linear models) is left out: see the warnings." in html
    assert "Figure left out: the nonlinear model" in html


@pytest.mark.parametrize("text", ["x" + ".x" * 29999 + " = 1\n", '"a"' + '."a"' * 20000 + " = 1\n", "v = {x" + ".x" * 20000 + " = 1}\n"])
def test_a_dotted_key_too_deep_is_refused_before_parsing(tmp_path, text):
    (tmp_path / "deep.toml").write_text(text)
    t = time.monotonic()
    r = limited_cli("analyze", "deep.toml", cwd=tmp_path)  # tomllib took 1.8 GB here
    assert r.returncode == 2 and time.monotonic() - t < 10
    parts, offset = (30000, 0) if text.startswith("x") else (20001, 5 if text.startswith("v") else 0)
    assert r.stderr.decode() == (f"armrank: error: deep.toml: a dotted key of {parts} parts (at offset {offset}) is too deep to read "
                                 "(allowed: TOML keys of at most 64 parts)\n")


def test_dotted_keys_and_dotted_strings_of_a_real_spec_are_read():
    from armrank.core.readcap import check_toml_keys

    check_toml_keys('description = "' + "a." * 500 + '"\nlinks.1.mass = 1.5\n' + "x = 1.5\n" * 100, "f")  # no refusal


@pytest.mark.parametrize("cmd", [("analyze", "t.toml"), ("analyze", "r.urdf"), ("diff", "d.json", "d.json"), ("report", "t.toml", "-o", "x.html")])
def test_a_fifo_is_refused_as_an_input_without_blocking(tmp_path, cmd):
    for f in ("t.toml", "r.urdf", "d.json"):
        os.mkfifo(tmp_path / f)
    t = time.monotonic()
    r = limited_cli(*cmd, cwd=tmp_path, timeout=60)
    assert r.returncode == 2 and time.monotonic() - t < 10
    line = r.stderr.decode()
    assert line.count("\n") == 1 and f"'{cmd[1]}' is a FIFO, not a" in line


def test_a_long_allowed_list_is_cut_with_a_count():
    from armrank.core.errors import InputError, shorten_list

    e = InputError("tip", "no link 'x'", ", ".join(f"l{i}" for i in range(10000)))
    assert str(e) == "tip: no link 'x' (allowed: l0, l1, l2, l3, l4, l5, l6, l7, l8, l9, l10, l11, ... and 9988 more)"
    assert shorten_list("a, b, c") == "a, b, c"
    assert shorten_list("x" * 1000).endswith("... (600 more characters)")


# ----------------------------------------------------------------------------- honest errors

SINGULAR = 'name = "sing"\nkind = "planar"\n[[links]]\njoint = "R"\nmass = 1\nlength = 0.5\ncom = 0\ninertia = 0\n'


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
@pytest.mark.parametrize("fmt", ["html", "md", "tex", "json"])
def test_a_singular_w_is_reported_in_every_format_as_analyze_says_it(tmp_path, fmt):
    (tmp_path / "s.toml").write_text(SINGULAR)
    r = limited_cli("report", "s.toml", "-q", "-o", f"x.{fmt}", cwd=tmp_path)  # html: exit 3 LinAlgError before
    assert r.returncode == 0 and r.stderr == b"", r.stderr  # no legend warning either
    text = (tmp_path / f"x.{fmt}").read_text()
    assert "singular" in text
    if fmt == "html":
        assert "Figure left out: the nonlinear model cannot be integrated: W(q) is singular, W^-1 does not exist." in text


def test_an_off_chain_branch_of_3000_links_is_merged(tmp_path):
    n = 3000
    inert = '<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
    links = f'<link name="base"/><link name="l1">{inert}</link>' + "".join(f'<link name="b{i}">{inert}</link>' for i in range(n))
    joints = ('<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>'
              '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
              '<joint name="f0" type="fixed"><parent link="l1"/><child link="b0"/></joint>'
              + "".join(f'<joint name="f{i}" type="fixed"><parent link="b{i - 1}"/><child link="b{i}"/></joint>' for i in range(1, n)))
    (tmp_path / "b.urdf").write_text(f'<robot name="br">{links}{joints}</robot>')
    r = limited_cli("analyze", "b.urdf", "--tip", "l1", "--format", "json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr  # RecursionError before
    import json

    assert json.loads(r.stdout)["arm"]["n"] == 1


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
def test_a_closed_pipe_on_stdout_is_a_quiet_exit(tmp_path):
    import subprocess

    from limits import _limit

    cmd = " ".join(["exec", sys_executable(), "-c", "'from armrank.cli.main import main; main()'"])
    for args in ("analyze two-link --format json", "analyze two-link", "presets", "--help"):
        p = subprocess.run(["bash", "-c", f"set -o pipefail; {cmd} {args} | true"], cwd=str(tmp_path), capture_output=True,
                           env=dict(os.environ, PYTHONSAFEPATH="1", ARMRANK_CACHE_DIR=""), preexec_fn=_limit, timeout=120)
        assert p.returncode == 141 and p.stderr == b"", (args, p.returncode, p.stderr)


def sys_executable() -> str:
    import sys

    return sys.executable


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
@pytest.mark.parametrize("args", [("analyze", "two-link", "--format", "json"), ("analyze", "two-link"), ("presets",)])
def test_a_full_stdout_is_exit_2_naming_stdout(tmp_path, args):
    with open("/dev/full", "w") as full:
        r = limited_cli(*args, cwd=tmp_path, stdout=full, stderr=-1)
    assert r.returncode == 2
    assert r.stderr == b"armrank: error: stdout: cannot write the output: No space left on device (allowed: a writable stdout, a file with -o)\n"


def test_a_closed_stdout_is_refused_before_the_work(tmp_path):
    import subprocess

    p = subprocess.run(["bash", "-c", f"exec {sys_executable()} -c 'from armrank.cli.main import main; main()' analyze two-link >&-"],
                       cwd=str(tmp_path), capture_output=False, stderr=subprocess.PIPE, timeout=120,
                       env=dict(os.environ, PYTHONSAFEPATH="1", ARMRANK_CACHE_DIR=""))
    assert p.returncode == 2
    assert p.stderr == b"armrank: error: stdout: it is closed (allowed: an open stdout, e.g. > /dev/null)\n"


def test_a_latin1_stdout_gets_escapes_not_a_crash(tmp_path):
    r = limited_cli("analyze", "two-link", "--no-matrices", cwd=tmp_path, env={"PYTHONIOENCODING": "latin-1"})
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(b"two-link \\u2014 Rubio et al. 2022")
    j = limited_cli("analyze", "two-link", "--format", "json", cwd=tmp_path, env={"PYTHONIOENCODING": "latin-1"})
    import json

    assert j.returncode == 0 and json.loads(j.stdout.decode("latin-1"))["arm"]["name"] == "two-link"


@pytest.mark.parametrize("over, message", [
    ("m2=0:1:3", "--over m2: the value 0: 0 must be positive (allowed: > 0 (the paper's printed model divides by it))"),
])
def test_sweep_axes_are_validated_as_set_is(tmp_path, over, message):
    r = limited_cli("sweep", "two-link", "--over", over, "-o", "g.json", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.decode() == f"armrank: error: {message}\n"
    s = limited_cli("analyze", "two-link", "--set", "m2=0", cwd=tmp_path)
    assert s.returncode == 2 and b"--set m2: 0 must be positive" in s.stderr
    assert not (tmp_path / "g.json").exists()


def test_a_centre_of_mass_axis_stays_on_its_link(tmp_path):
    r = limited_cli("sweep", "planar-chain", "--n", "2", "--over", "lc1=0:10:3", "-o", "g.json", cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.decode() == ("armrank: error: --over lc1: the value 5: centre of mass at 5 m is beyond the link (length 0.3 m) "
                                 "(allowed: 0 <= lc1 <= 0.3)\n")
    ok = limited_cli("sweep", "planar-chain", "--n", "2", "--over", "lc1=0:0.2:2", "--over", "l1=0.25:1:2", "-o", "g.json", cwd=tmp_path)
    assert ok.returncode == 0, ok.stderr


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
def test_no_stray_warning_with_an_unwritable_matplotlib_config_dir(tmp_path):
    (tmp_path / "file").write_text("")
    env = {"XDG_CACHE_HOME": str(tmp_path / "file"), "XDG_CONFIG_HOME": str(tmp_path / "file"), "MPLCONFIGDIR": ""}
    r = limited_cli("report", "two-link", "-q", "-o", "x.html", cwd=tmp_path, env=env)
    assert r.returncode == 0 and r.stderr == b"", r.stderr


@pytest.mark.parametrize("args, line", [
    (("analyze",), "armrank: error: Missing argument 'TARGET'. (see 'armrank analyze --help')"),
    (("diff", "--rtol", "nan", "a", "b"), "armrank: error: Invalid value for '--rtol': 'nan' is not a tolerance (a finite number >= 0) "
                                          "(see 'armrank diff --help')"),
    (("nosuch",), "armrank: error: No such command 'nosuch'. (see 'armrank --help')"),
])
def test_usage_errors_are_one_line(tmp_path, args, line):
    r = limited_cli(*args, cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.decode() == line + "\n"
