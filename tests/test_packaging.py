"""The installed namespace and the one-way imports."""

import subprocess
import sys

from conftest import REPO


def _run_clean(code: str) -> subprocess.CompletedProcess:
    """``code`` in a fresh interpreter from the checkout, with nothing of this test process's path or modules."""
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO,
                          env={"PYTHONSAFEPATH": "1", "PATH": ""})


def test_import_from_outside_checkout(tmp_path):
    r = subprocess.run([sys.executable, "-c", "import armrank.core, armrank.reports, armrank.tui; print(armrank.core.__name__)"],
                       cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "armrank.core" in r.stdout


def test_core_is_headless():
    """Importing and running the core never loads textual, rich, jinja2 or weasyprint."""
    code = (
        "import sys; from armrank.core.analysis.pipeline import Request, analyze_request;"
        "analyze_request(Request('scara')); analyze_request(Request('core/examples/planar_rrp.toml'));"
        "bad=[m for m in ('textual','rich','jinja2','weasyprint','armrank.tui','armrank.reports') if m in sys.modules];"
        "print(bad)"
    )
    r = _run_clean(code)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"


def test_import_contracts(tmp_path):
    import os
    import re

    lint = os.path.join(os.path.dirname(sys.executable), "lint-imports")
    tree = tmp_path / "src"
    subprocess.run(["sh", os.path.join(REPO, "tests", "layout.sh"), str(tree)], check=True)  # the tree as installed
    r = subprocess.run([lint, "--no-cache"], capture_output=True, text=True, cwd=REPO, env={**os.environ, "PYTHONPATH": str(tree)})
    assert r.returncode == 0, r.stdout + r.stderr
    kept = re.search(r"Contracts: (\d+) kept, 0 broken", r.stdout)
    assert kept and int(kept.group(1)) >= 6, r.stdout  # headless core, CLI without Textual, two layer stacks, TUI widgets without screens, no cycles


def test_help_and_presets_do_not_import_heavy_libraries():
    code = (
        "import sys\n"
        "from armrank.cli.main import cli\n"
        "for args in (['--help'], ['presets']):\n"
        "    try:\n"
        "        cli(args, prog_name='armrank', standalone_mode=False)\n"
        "    except SystemExit:\n"
        "        pass\n"
        "print(sorted(m for m in ('sympy','textual','weasyprint','numpy') if m in sys.modules))\n"
    )
    r = _run_clean(code)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines()[-1] == "[]"


def test_analyze_table_view_imports_only_what_it_needs():
    """``armrank analyze scara`` (the table view): no figures, no templates, no integrator, no optimizer
    (the distance to uncontrollability has its own Nelder-Mead), no Textual, and no scipy.linalg: the short
    branch and bound certifies the SCARA's distances, so Gu's test (its QZ and pivoted QR) does not run;
    scipy.linalg's import would bring numpy.testing, numpy.ma and numpy.f2py (scipy's array-API shim)."""
    code = (
        "import sys\n"
        "from armrank.cli.main import cli\n"
        "try:\n"
        "    cli(['analyze', 'scara'], prog_name='armrank', standalone_mode=False)\n"
        "except SystemExit:\n"
        "    pass\n"
        "heavy = ('scipy.integrate', 'scipy.optimize', 'scipy.linalg', 'matplotlib', 'jinja2', 'weasyprint', 'textual')\n"
        "print(sorted(m for m in heavy if m in sys.modules))\n"
    )
    r = _run_clean(code)
    assert r.returncode == 0, r.stderr
    assert "controllable" in r.stdout.lower() and r.stdout.strip().splitlines()[-1] == "[]"


def test_urdf_commands_never_import_sympy(tmp_path):
    """A URDF arm runs on the numeric engine: ``analyze`` and ``sweep`` of it load neither sympy nor mpmath
    (0.25 s of every start-up); the verdicts are float64's, decided by the staircase."""
    from armrank.core.arms.urdf import planar_chain_urdf

    urdf = tmp_path / "arm.urdf"
    urdf.write_text(planar_chain_urdf(2))
    code = (
        "import sys\n"
        "from armrank.cli.main import cli\n"
        f"for args in (['analyze', {str(urdf)!r}], ['sweep', {str(urdf)!r}, '--over', 'q1=-pi:pi:5', '--over', 'q2=-pi:pi:5',\n"
        f"             '--sensed', 'ee', '--workers', '1', '-o', {str(tmp_path / 's.json')!r}]):\n"
        "    try:\n"
        "        cli(args, prog_name='armrank', standalone_mode=False)\n"
        "    except SystemExit as e:\n"
        "        assert not e.code, e.code\n"
        "print(sorted(m for m in ('sympy', 'mpmath') if m in sys.modules))\n"
    )
    r = _run_clean(code)
    assert r.returncode == 0, r.stderr
    assert "controllable" in r.stdout.lower() and r.stdout.strip().splitlines()[-1] == "[]"
    assert (tmp_path / "s.json").stat().st_size > 0


def test_compiled_kernels_do_not_import_numpy_extras():
    """Compiling and evaluating a model's kernels does not run ``from numpy import *`` (which
    ``sympy.lambdify(modules="numpy")`` does, importing numpy.f2py, numpy.testing and numpy.ma)."""
    code = (
        "import sys\n"
        "from armrank.core.arms.presets import build_preset\n"
        "m = build_preset('scara')\n"
        "m.kernels.compile_analysis()\n"
        "e = m.eval([0.1, 0.2, 0.3])\n"
        "print(float(e.W[0, 0]) > 0)\n"
        "print(sorted(k for k in ('numpy.f2py', 'numpy.testing', 'numpy.ma') if k in sys.modules))\n"
    )
    r = _run_clean(code)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["True", "[]"], r.stdout
