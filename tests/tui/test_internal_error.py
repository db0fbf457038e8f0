"""An exception no screen caught: ``run_app`` exits with status 3 and one line on stderr (no traceback),
or the traceback with ``ARMRANK_DEBUG=1``; the real ``run_app`` in a subprocess on Textual's headless driver."""

import os
import subprocess
import sys

import pytest

pytest.importorskip("textual")

# a bug on the first screen: a chained error with a two-line message
CRASH = """
import sys
from armrank.tui.screens import presets

def boom(self):
    try:
        {}["k"]
    except KeyError as e:
        raise ValueError("first line\\nsecond line") from e

presets.PresetScreen.on_mount = boom
from armrank.tui.app import run_app
sys.exit(run_app())
"""


def _run(debug: bool) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "ARMRANK_DEBUG"}
    env.update(TEXTUAL_DRIVER="textual.drivers.headless_driver:HeadlessDriver", PYTHONSAFEPATH="1", **({"ARMRANK_DEBUG": "1"} if debug else {}))
    return subprocess.run([sys.executable, "-c", CRASH], env=env, capture_output=True, text=True, timeout=120)


def test_an_uncaught_error_is_one_line_and_status_3():
    r = _run(debug=False)
    assert r.returncode == 3, r.stderr
    assert r.stderr == "armrank: internal error: ValueError: first line second line (run with ARMRANK_DEBUG=1 for the traceback)\n"
    assert "Traceback" not in r.stdout


def test_armrank_debug_shows_the_traceback_still_status_3():
    r = _run(debug=True)
    assert r.returncode == 3, r.stderr
    assert "Traceback" in r.stderr and "KeyError" in r.stderr and "ValueError: first line" in r.stderr
    assert "armrank: internal error" not in r.stderr


def test_the_one_line_is_the_last_exception_of_the_report():
    from armrank.tui.app import internal_error

    report = "╭── Traceback ──╮\n│ frame │\n╰───────────────╯\nKeyError: 'k'\n\nThe above exception ...\n" \
             "╭── Traceback ──╮\n│ ╰── locals ──╯ │\n╰───────────────╯\nZeroDivisionError: division by zero\n"
    assert internal_error(report).startswith("armrank: internal error: ZeroDivisionError: division by zero (run with")
