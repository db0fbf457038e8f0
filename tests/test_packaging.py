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
    # the tree as installed: armrank/ links to the top-level folders, so the repository root is all a tool needs
    r = subprocess.run([lint, "--no-cache"], capture_output=True, text=True, cwd=REPO, env={**os.environ, "PYTHONPATH": str(REPO)})
    assert r.returncode == 0, r.stdout + r.stderr
    kept = re.search(r"Contracts: (\d+) kept, 0 broken", r.stdout)
    assert kept and int(kept.group(1)) >= 7, r.stdout  # core, CLI, reports, widgets, two layer stacks, no cycles


def test_no_module_imports_another_modules_private_names():
    """A leading underscore means "this module's own": no module imports one from another module (``from
    armrank.x import _y``) or reads one off an imported module (``x._y``)."""
    import ast
    import os

    roots = {"core": "armrank.core", "cli": "armrank.cli", "tui": "armrank.tui", "reports": "armrank.reports"}
    files = {f: ".".join([pkg, *[p for p in os.path.relpath(f[:-3], os.path.join(REPO, d)).split(os.sep) if p != "__init__"]])
             for d, pkg in roots.items() for f in _py_files(os.path.join(REPO, d))}
    modules = set(files.values())
    bad = []
    for f, mod in files.items():
        with open(f, encoding="utf-8") as fh:
            tree = ast.parse(fh.read())
        bound = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0 and node.module.startswith("armrank"):
                for a in node.names:
                    if a.name.startswith("_") and not a.name.startswith("__") and node.module != mod:
                        bad.append(f"{f}:{node.lineno}: from {node.module} import {a.name}")
                    if f"{node.module}.{a.name}" in modules:
                        bound[a.asname or a.name] = f"{node.module}.{a.name}"
            elif isinstance(node, ast.Import):
                bound.update({a.asname: a.name for a in node.names if a.asname and a.name in modules})
        bad += [f"{f}:{n.lineno}: {bound[n.value.id]}.{n.attr}" for n in ast.walk(tree)
                if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name) and n.value.id in bound
                and n.attr.startswith("_") and not n.attr.startswith("__")]
    assert not bad, "\n".join(bad)
    assert len(files) > 100  # the walk saw the tree


def _py_files(folder: str) -> list[str]:
    import os

    return [os.path.join(d, f) for d, _, fs in os.walk(folder) for f in fs if f.endswith(".py")]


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
