"""The wheel users get: what it contains, and (slow) that an install of it works from outside the checkout.

An editable install reads the source tree, so it hides a module or data file missing from the wheel;
these tests build the wheel from a copy of the sources and look only at what it holds.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import shutil
import subprocess
import sys
import textwrap
import time
import zipfile
from pathlib import Path

import pytest
from conftest import REPO, run_cli

ROOTS = {"core": "armrank/core", "cli": "armrank/cli", "tui": "armrank/tui", "reports": "armrank/reports",
         "templates": "armrank/templates"}
TOPLEVEL = "armrank"  # the armrank package's own folder (its links to the folders above are not shipped twice)
SOURCES = [*ROOTS, TOPLEVEL, "setup.py", "pyproject.toml", "README.md"]
SHIPPED = {".py", ".j2", ".css", ".tcss", ".toml"}  # modules, templates, stylesheets, example specs


def source_files() -> dict[str, Path]:
    """Every file of the source tree a user needs, by its path in the wheel."""
    out: dict[str, Path] = {}
    for folder, target in ROOTS.items():
        for path in sorted(Path(REPO, folder).rglob("*")):
            rel = path.relative_to(REPO).as_posix()
            if path.suffix not in SHIPPED or "__pycache__" in path.parts:
                continue
            out[target + rel[len(folder):]] = path
    for name in ("__init__.py", "__main__.py"):  # the armrank package's own files: the public API, python -m armrank
        out[f"armrank/{name}"] = Path(REPO, TOPLEVEL, name)
    return out


def build_wheel(workdir: Path, *pip_args: str) -> tuple[Path, str]:
    """Build the wheel from a clean copy of the sources (no stale build/ dir); the wheel and pip's log."""
    src = workdir / "src"
    for name in SOURCES:
        p = Path(REPO, name)
        if p.is_dir():
            shutil.copytree(p, src / name, symlinks=True, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            src.mkdir(parents=True, exist_ok=True)
            shutil.copy(p, src / name)
    dist = workdir / "dist"
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "-v", "--no-deps", *pip_args, "-w", str(dist), str(src)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    (wheel,) = dist.glob("armrank-*.whl")
    return wheel, r.stdout + r.stderr


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> tuple[Path, str]:
    return build_wheel(tmp_path_factory.mktemp("wheel"), "--no-build-isolation")


def wheel_names(wheel: Path) -> set[str]:
    with zipfile.ZipFile(wheel) as z:
        return {n for n in z.namelist() if ".dist-info/" not in n}


def test_wheel_holds_exactly_the_source_tree(wheel):
    """Every module, template, stylesheet and example spec, and nothing else (no stale or test files)."""
    names = wheel_names(wheel[0])
    expected = set(source_files())
    assert sorted(expected - names) == []
    assert sorted(names - expected) == []


def test_every_source_package_is_a_package_of_the_wheel(wheel):
    """Each folder of modules under the roots (with or without __init__.py) is an armrank.* package in the wheel."""
    names = wheel_names(wheel[0])
    packages = {n.rsplit("/", 1)[0].replace("/", ".") for n in names if n.endswith(".py")}
    for folder, target in ROOTS.items():
        for init in Path(REPO, folder).rglob("*.py"):
            rel = init.parent.relative_to(REPO).as_posix()
            if rel.startswith(TOPLEVEL) or "__pycache__" in rel:
                continue
            assert target.replace("/", ".") + rel[len(folder):].replace("/", ".") in packages, rel
    assert {"armrank.core.arms", "armrank.core.linear", "armrank.tui.screens"} <= packages


def test_wheel_data_files(wheel):
    names = wheel_names(wheel[0])
    templates = {p.name for p in Path(REPO, "templates").iterdir() if p.suffix in {".j2", ".css"}}
    assert templates and {f"armrank/templates/{t}" for t in templates} <= names
    assert "armrank/tui/app.tcss" in names
    examples = sorted(p.name for p in Path(REPO, "core", "examples").glob("*.toml"))
    assert len(examples) >= 3 and {f"armrank/core/examples/{e}" for e in examples} <= names
    with zipfile.ZipFile(wheel[0]) as z:
        for name in ("__init__.py", "__main__.py"):  # armrank is a package: the public API and python -m armrank
            assert z.read(f"armrank/{name}") == Path(REPO, TOPLEVEL, name).read_bytes()


def test_wheel_metadata(wheel):
    with zipfile.ZipFile(wheel[0]) as z:
        info = next(n for n in z.namelist() if n.endswith(".dist-info/METADATA"))
        meta = z.read(info).decode()
        entry = z.read(info.replace("METADATA", "entry_points.txt")).decode()
    assert re.search(r"^armrank = armrank\.cli\.main:main$", entry, re.M)
    extras = set(re.findall(r"^Provides-Extra: (\S+)$", meta, re.M))
    assert {"tui", "pdf", "test"} <= extras


def test_setuptools_warns_about_nothing(wheel):
    """No package is undeclared, no data folder is ambiguous (setuptools' BuildBackendWarning and kin)."""
    warnings = sorted({m.group(0) for m in re.finditer(r"\b\w+Warning\b.*", wheel[1])})
    assert warnings == []
    assert "absent from the `packages` configuration" not in wheel[1]


# ---- slow: install the wheel in a fresh venv and use it as a user would -------------------------

PILOT = textwrap.dedent("""
    import asyncio
    from armrank.tui.app import ArmrankApp
    from armrank.tui.screens.presets import PresetScreen
    from armrank.tui.screens.results import ResultsScreen

    async def main():
        app = ArmrankApp(show_timings=False)
        async with app.run_test(size=(80, 24)) as pilot:
            await pilot.pause(0.5)
            assert isinstance(app.screen, PresetScreen), app.screen
            await pilot.press("enter")
            for _ in range(1200):
                await pilot.pause(0.05)
                if isinstance(app.screen, ResultsScreen) and not app.screen.running:
                    break
            await app.workers.wait_for_complete()
            print("ARM", app.screen.analysis.model.name)
            await pilot.press("ctrl+q")
        print("RETURN", app.return_code)

    asyncio.run(main())
""")


def user_env(home: Path) -> dict[str, str]:
    """A user's environment: no PYTHONPATH, no colours forced off, no theme, caches in the tmp home."""
    env = {k: v for k, v in os.environ.items() if k not in {"PYTHONPATH", "NO_COLOR", "TEXTUAL_THEME", "VIRTUAL_ENV"}}
    env.update(HOME=str(home), ARMRANK_CACHE_DIR="", COLUMNS="120")
    return env


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, Path, dict[str, str]]:
    """A fresh venv with the wheel and its [tui,pdf] extras; its bin dir, a cwd outside the checkout, the env."""
    work = tmp_path_factory.mktemp("user")
    whl, _ = build_wheel(work)  # with build isolation, as `pip wheel` runs for a user
    venv = work / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=120)
    bin_ = venv / "bin"
    r = subprocess.run([str(bin_ / "python"), "-m", "pip", "install", "-q", f"{whl}[tui,pdf]"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    home = work / "home"
    home.mkdir()
    return bin_, home, user_env(home)


def run_user(installed, *cmd: str, timeout: float = 300) -> subprocess.CompletedProcess:
    bin_, home, env = installed
    exe = str(bin_ / cmd[0]) if (bin_ / cmd[0]).exists() else cmd[0]
    return subprocess.run([exe, *cmd[1:]], cwd=home, env=env, capture_output=True, text=True, timeout=timeout)


@pytest.mark.slow
def test_installed_wheel_is_not_the_checkout(installed):
    code = "import armrank.core, armrank.cli.main as m; print(armrank.core.__path__[0]); print(m.__file__)"
    r = run_user(installed, "python", "-c", code)
    assert r.returncode == 0, r.stderr
    for path in r.stdout.split():
        assert "site-packages" in path and not path.startswith(REPO), path


@pytest.mark.slow
def test_installed_analyze_scara(installed):
    table = run_user(installed, "armrank", "analyze", "scara")
    assert table.returncode == 0, table.stderr
    assert "reference" in table.stdout and "Traceback" not in table.stdout + table.stderr
    installed_json = run_user(installed, "armrank", "analyze", "scara", "--format", "json")
    assert installed_json.returncode == 0, installed_json.stderr
    checkout_json = run_cli("analyze", "scara", "--format", "json")
    assert checkout_json.returncode == 0, checkout_json.stderr
    assert installed_json.stdout == checkout_json.stdout  # the wheel computes what the source tree computes
    doc = json.loads(installed_json.stdout)
    assert doc["schema"] == "armrank.analysis/1" and doc["arm"]["name"] == "scara"


@pytest.mark.slow
def test_installed_report_pdf(installed):
    from pypdf import PdfReader

    out = installed[1] / "x.pdf"
    r = run_user(installed, "armrank", "report", "scara", "-o", "x.pdf")
    assert r.returncode == 0, r.stdout + r.stderr
    data = out.read_bytes()
    assert data.startswith(b"%PDF-")
    reader = PdfReader(out)
    assert len(reader.pages) >= 2
    assert "scara" in reader.pages[0].extract_text().lower()


@pytest.mark.slow
def test_installed_public_api_runs_its_examples(installed):
    """``import armrank; armrank.analyze(...)`` from the wheel: every example of the API's docstrings."""
    code = ("import doctest, armrank; r = doctest.testmod(armrank); print(r.attempted, r.failed, armrank.__version__, "
            "armrank.__file__)")
    r = run_user(installed, "python", "-c", code)
    assert r.returncode == 0, r.stderr
    attempted, failed, version, path = r.stdout.split()
    assert int(attempted) >= 20 and failed == "0" and version == "0.1.0" and "site-packages" in path, r.stdout


@pytest.mark.slow
def test_installed_python_m_armrank_presets(installed):
    from armrank.core.arms.presets import all_presets

    r = run_user(installed, "python", "-m", "armrank", "presets")
    assert r.returncode == 0, r.stderr
    listed = {line.split()[0] for line in r.stdout.splitlines() if line.split()}
    assert {p.name for p in all_presets()} <= listed


@pytest.mark.slow
def test_installed_tui_starts_analyses_and_quits_under_a_pilot(installed):
    r = run_user(installed, "python", "-c", PILOT, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "ARM scara" in r.stdout and "RETURN 0" in r.stdout, r.stdout


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("tmux") is None, reason="tmux is not installed (apt-get install tmux)")
def test_installed_armrank_command_opens_the_tui_in_tmux(installed):
    """The console script itself, in a real terminal: the arm list appears, ctrl+q exits with status 0."""
    bin_, home, _ = installed
    tmux = shutil.which("tmux")
    name = f"armrank-wheel-{os.getpid()}"
    cmd = (f"cd {home} && env -u NO_COLOR -u TEXTUAL_THEME -u PYTHONPATH HOME={home} TERM=xterm-256color "
           f"{bin_ / 'armrank'}; echo ARMRANK-EXIT=$?; sleep 60")
    subprocess.run([tmux, "-L", name, "new-session", "-d", "-s", name, "-x", "80", "-y", "24", cmd], check=True)

    def wait_for(text: str, timeout: float) -> str:
        end = time.monotonic() + timeout
        screen = ""
        while time.monotonic() < end:
            screen = subprocess.run([tmux, "-L", name, "capture-pane", "-p", "-t", name], capture_output=True, text=True).stdout
            if text in screen:
                return screen
            time.sleep(0.2)
        raise AssertionError(f"{text!r} not on the screen after {timeout} s:\n{screen}")

    try:
        screen = wait_for("Pick an arm", 60)
        assert "scara" in screen and "Traceback" not in screen
        subprocess.run([tmux, "-L", name, "send-keys", "-t", name, "C-q"], check=True)
        wait_for("ARMRANK-EXIT=0", 20)
    finally:
        socket = subprocess.run([tmux, "-L", name, "display-message", "-p", "#{socket_path}"],
                                capture_output=True, text=True).stdout.strip()
        subprocess.run([tmux, "-L", name, "kill-server"], capture_output=True)
        if socket.endswith(name):  # the server leaves its socket file behind
            with contextlib.suppress(OSError):
                os.unlink(socket)
