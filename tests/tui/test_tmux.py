"""The real app in a real terminal: start ``armrank`` in tmux, send keys, read the pane.

Skips (with the reason) where tmux is not installed.  Also usable as a script that prints the
captures: ``python tests/tui/test_tmux.py [WIDTHxHEIGHT ...]``.
"""

from __future__ import annotations

import contextlib
import itertools
import os
import shutil
import subprocess
import sys
import time

import pytest

TMUX = shutil.which("tmux")
ARMRANK = os.path.join(os.path.dirname(sys.executable), "armrank")
_PANES = itertools.count()


class Pane:
    """One tmux server per pane (its own socket), ended with ``kill-server``: a shared server exits when its
    last session is killed, and a ``new-session`` that reaches it meanwhile fails with "server exited
    unexpectedly" (seen in CI, the test after one that closed its pane)."""

    def __init__(self, width: int, height: int, cmd: str | None = None):
        self.name = f"armrank-test-{os.getpid()}-{next(_PANES)}-{width}x{height}"
        self.socket = self.name  # never the user's tmux, nor another run's or pane's
        env = f"cd {os.getcwd()} && env -u NO_COLOR -u TEXTUAL_THEME TERM=xterm-256color PYTHONSAFEPATH=1"
        cmd = cmd or f"{env} {ARMRANK}; echo ARMRANK-EXIT=$?; sleep 60"
        subprocess.run([TMUX, "-L", self.socket, "new-session", "-d", "-s", self.name, "-x", str(width), "-y", str(height), cmd], check=True)
        self.socket_path = subprocess.run([TMUX, "-L", self.socket, "display-message", "-p", "#{socket_path}"],
                                          capture_output=True, text=True).stdout.strip()

    def capture(self) -> str:
        return subprocess.run([TMUX, "-L", self.socket, "capture-pane", "-p", "-t", self.name], capture_output=True, text=True).stdout

    def keys(self, *keys: str) -> None:
        subprocess.run([TMUX, "-L", self.socket, "send-keys", "-t", self.name, *keys], check=True)

    def wait_for(self, *texts: str, timeout: float = 60.0) -> str:
        end = time.monotonic() + timeout
        out = ""
        while time.monotonic() < end:
            out = self.capture()
            if all(t in out for t in texts):
                return out
            time.sleep(0.2)
        raise AssertionError(f"{texts} not on the screen after {timeout} s:\n{out}")

    def literal(self, text: str) -> None:
        subprocess.run([TMUX, "-L", self.socket, "send-keys", "-t", self.name, "-l", "--", text], check=True)

    def close(self) -> None:
        subprocess.run([TMUX, "-L", self.socket, "kill-server"], capture_output=True)
        if self.socket_path.endswith(self.socket):  # the server leaves its socket file behind
            with contextlib.suppress(OSError):
                os.unlink(self.socket_path)


def scara_results(width: int, height: int) -> tuple[str, float, float]:
    """Open the SCARA; returns the capture, the start-up time and the time to the results."""
    p = Pane(width, height)
    try:
        t0 = time.monotonic()
        p.wait_for("Pick an arm", "scara")
        t1 = time.monotonic()
        p.keys("Enter")
        out = p.wait_for("reference (exact)", "max|B0-ref|", "warnings")
        t2 = time.monotonic()
        time.sleep(0.3)
        out = p.capture()
        p.keys("C-q")
        p.wait_for("ARMRANK-EXIT=0", timeout=20)
        return out, t1 - t0, t2 - t1
    finally:
        p.close()


@pytest.mark.skipif(TMUX is None, reason="tmux is not installed (apt-get install tmux)")
@pytest.mark.skipif(not os.path.exists(ARMRANK), reason=f"no armrank script beside {sys.executable}")
def test_scara_in_tmux_80x24():
    out, startup, latency = scara_results(80, 24)
    lines = out.splitlines()
    assert "scara [verbatim] R-R-P   actuated 1, 2, 3   sensed q1, q2, q3" in out
    header = next(line for line in lines if "linearization" in line and "reference (exact)" in line)
    assert header.split() == ["reference", "(exact)", "linearization", "linear", "modified", "linear"]  # the reference first
    assert "reference (exact): controllable, observable" in out  # the headline
    applicable = next(line for line in lines if line.strip().startswith("applicable"))
    assert applicable.split() == ["applicable", "yes", "yes", "no", "yes"]
    rank = next(line for line in lines if line.strip().startswith("rank C0"))
    assert rank.split() == ["rank", "C0", "6", "/", "6", "6", "/", "6", "—", "6", "/", "6"]
    assert "Traceback" not in out
    assert all(len(line) <= 80 for line in lines)


@pytest.mark.skipif(TMUX is None, reason="tmux is not installed (apt-get install tmux)")
@pytest.mark.skipif(not os.path.exists(ARMRANK), reason=f"no armrank script beside {sys.executable}")
def test_editor_bad_value_in_tmux():
    p = Pane(80, 24)
    try:
        p.wait_for("Pick an arm")
        p.keys("n")
        p.wait_for("links", "sensed")
        p.keys("a", "a", "t")
        out = p.wait_for("R-R-P")
        assert "3 link(s) R-R-P; motors on 1, 2, 3" in out
        p.keys("Tab", "Tab", "C-a", "C-k")  # links table -> sensed list -> mass of link 3
        p.wait_for("links.3.mass: '' is not a number")
        p.literal("-2")
        out = p.wait_for("links.3.mass: -2 is negative (allowed: > 0 kg)")
        assert "Traceback" not in out
        p.keys("C-q")  # the arm has unsaved changes: the app asks first
        p.wait_for("Quit armrank?", "not saved")
        p.keys("y")
        p.wait_for("ARMRANK-EXIT=0", timeout=20)
    finally:
        p.close()


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
@pytest.mark.skipif(TMUX is None, reason="tmux is not installed (apt-get install tmux)")
@pytest.mark.skipif(not os.path.exists(ARMRANK), reason=f"no armrank script beside {sys.executable}")
def test_a_burst_of_keys_in_tmux_saves_what_was_typed(tmp_path):
    """Issue 27: ``send-keys BSpace 4 5`` (one burst) on link 1's mass saved mass 4 with a 45 kg rod's inertia."""
    import tomllib

    p = Pane(80, 24)
    try:
        p.wait_for("Pick an arm")
        p.keys("n")
        p.wait_for("links", "sensed")
        for _ in range(2):  # links table -> sensed list -> link 1's mass, one key at a time
            p.keys("Tab")
            time.sleep(0.7)
        p.keys("BSpace", "4", "5")  # one send-keys: the terminal delivers the three keys in one read
        time.sleep(1.0)
        p.keys("BSpace", "7")
        time.sleep(1.0)
        p.keys("C-s")
        p.wait_for("Save the arm as TOML")
        p.keys("C-a", "C-k")
        p.literal(str(tmp_path / "burst.toml"))
        p.keys("Enter")
        p.wait_for("saved")
        link = tomllib.loads((tmp_path / "burst.toml").read_text())["links"][0]
        assert (link["mass"], link["inertia"]) == (47.0, 47 * 0.5**2 / 12)
    finally:
        p.close()


@pytest.mark.skipif(TMUX is None, reason="tmux is not installed (apt-get install tmux)")
@pytest.mark.skipif(not os.path.exists(ARMRANK), reason=f"no armrank script beside {sys.executable}")
@pytest.mark.parametrize("width,height", [(80, 24), pytest.param(120, 40, marks=pytest.mark.slow),
                                          pytest.param(200, 50, marks=pytest.mark.slow)], ids=["80x24", "120x40", "200x50"])
def test_a_burst_across_tabs_in_tmux_saves_what_was_typed(tmp_path, width, height):
    """Issue 27: ``send-keys Tab Tab BSpace 4 5 Tab ...`` in one burst: Textual resolves Tab once the key has
    bubbled up to the app, so the keys after it went to the field being left (mass '' and length '' at 120x40,
    the arm unchanged).  One send-keys from the links table: Tab Tab to link 1's mass, 45 there, Tab to the
    length, 0.8 there; the inertia and centre of mass follow both."""
    import tomllib

    p = Pane(width, height)
    try:
        p.wait_for("Pick an arm")
        p.keys("n")
        p.wait_for("links", "sensed")
        time.sleep(0.5)
        p.keys("Tab", "Tab", "BSpace", "4", "5", "Tab", "C-a", "C-k", "0", ".", "8")  # one burst
        out = p.wait_for("45 ", "0.8 ", "2.4 ")  # the links table's row: mass, length, inertia 45 * 0.8**2 / 12
        assert "1  R      45    0.8     0.4   2.4" in out, out
        p.keys("C-s")
        p.wait_for("Save the arm as TOML")
        p.keys("C-a", "C-k")
        p.literal(str(tmp_path / "burst.toml"))
        p.keys("Enter")
        p.wait_for("saved")
        link = tomllib.loads((tmp_path / "burst.toml").read_text())["links"][0]
        assert (link["mass"], link["length"], link["com"]) == (45.0, 0.8, 0.4)
        assert link["inertia"] == 45 * 0.8**2 / 12
    finally:
        p.close()


if __name__ == "__main__":
    if TMUX is None:
        sys.exit("tmux is not installed")
    for size in sys.argv[1:] or ["80x24", "132x40"]:
        w, h = map(int, size.split("x"))
        out, startup, latency = scara_results(w, h)
        print(f"--- SCARA results at {w}x{h} (start-up {startup:.2f} s, open+analyse {latency:.2f} s) ---")
        print(out.rstrip("\n"))
