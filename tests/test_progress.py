"""Progress on stderr: shown in a terminal (a pseudo-terminal here), silent in a pipe and with --quiet."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest
from conftest import REPO, run_cli


def _in_pty(*args: str, timeout: float = 240) -> tuple[str, float | None, int]:
    """Run ``armrank`` with stderr on a pseudo-terminal (stdout a pipe); return what the terminal
    received, the seconds until its first byte, and the exit code."""
    import pty
    import select

    master, slave = pty.openpty()
    env = dict(os.environ, PYTHONSAFEPATH="1", COLUMNS="100", TERM="xterm")
    t0 = time.perf_counter()
    p = subprocess.Popen([sys.executable, "-c", "from armrank.cli.main import main; main()", *args], cwd=REPO, env=env,
                         stdout=subprocess.PIPE, stderr=slave, stdin=subprocess.DEVNULL)
    os.close(slave)
    out, first = b"", None
    end = t0 + timeout
    while time.perf_counter() < end:
        r, _, _ = select.select([master], [], [], 0.05)
        if r:
            try:
                chunk = os.read(master, 65536)
            except OSError:
                break
            if not chunk:
                break
            first = first if first is not None else time.perf_counter() - t0
            out += chunk
        elif p.poll() is not None:
            break
    p.wait(timeout=10)
    os.close(master)
    return out.decode("utf-8", "replace"), first, p.returncode


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
@pytest.mark.skipif(sys.platform == "win32", reason="pty")
def test_report_in_a_terminal_says_what_it_is_doing(tmp_path):
    text, first, rc = _in_pty("report", "scara", "two-link", "-o", str(tmp_path / "p.html"))
    assert rc == 0, text
    for stage in ("loading the libraries", "[1/2] scara:", "[2/2] two-link:", "running", "Modified linear technique",
                  "nonlinear tests", "p.html: rendering HTML"):
        assert stage in text, stage
    assert first is not None and first < 5.0  # the line comes before the libraries (about 0.3 s when idle)
    assert (tmp_path / "p.html").stat().st_size > 10_000


def test_quiet_and_pipes_get_no_progress(tmp_path):
    text, _, rc = _in_pty("report", "scara", "-o", str(tmp_path / "q.md"), "--quiet")
    assert rc == 0 and "loading the libraries" not in text and "rendering" not in text
    r = run_cli("report", "scara", "-o", str(tmp_path / "r.md"))
    assert r.returncode == 0 and r.stderr == "" and r.stdout.startswith("wrote ")
    r = run_cli("analyze", "scara", "--format", "json")
    assert r.returncode == 0 and r.stderr == ""


def test_stages_record_in_order():
    from armrank.cli.progress import Stages, shown

    s = Stages()
    s.target(1, 2, "scara")
    s.pipeline(0, 4, "deriving")
    s.target(2, 2, "two-link")
    s.stage("running")
    assert s.seen == ["[1/2] scara: deriving", "[2/2] two-link: running"]
    with open(os.devnull, "w") as devnull:
        assert not shown(False, stream=devnull)
    assert not shown(True)
