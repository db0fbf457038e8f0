"""Faults: interrupts, atomic writes."""

import os
import signal
import subprocess
import sys
import time

import pytest
from conftest import REPO

from armrank.reports.files import write_atomic


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
def test_ctrl_c_during_long_derivation_exits_130():
    env = dict(os.environ, PYTHONSAFEPATH="1")
    p = subprocess.Popen([sys.executable, "-c", "from armrank.cli.main import main; main()", "analyze", "hao", "--n", "30"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO, env=env,
                         # a job started in the background of a non-interactive shell (CI runners do this)
                         # inherits SIGINT ignored, and Python keeps it ignored: give the child the default
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(2.5)  # imports done, symbolic work under way
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 130, (p.returncode, err)
    assert err.strip().splitlines() == ["armrank: interrupted"]
    assert "Traceback" not in err


def test_write_atomic_keeps_old_file_when_interrupted(tmp_path, monkeypatch):
    target = tmp_path / "r.json"
    target.write_text("old")

    def boom(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(KeyboardInterrupt):
        write_atomic(target, "new content")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]  # no temporary left behind


def test_write_atomic_replaces_whole_file(tmp_path):
    target = tmp_path / "r.json"
    target.write_text("old")
    write_atomic(target, "new")
    assert target.read_text() == "new"
