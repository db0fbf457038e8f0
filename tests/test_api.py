"""The public API (``import armrank``): its docstring examples run, and importing it stays cheap."""

from __future__ import annotations

import doctest
import subprocess
import sys

import armrank


def test_the_api_examples_run():
    r = doctest.testmod(armrank)
    assert r.failed == 0 and r.attempted >= 20


def test_the_api_lists_what_it_offers():
    assert set(armrank.__all__) == {"Request", "analyze", "load", "placement", "report", "sweep", "__version__"}
    for name in armrank.__all__:
        assert getattr(armrank, name) is not None and (name == "__version__" or getattr(armrank, name).__doc__)


def test_importing_armrank_loads_nothing_heavy():
    code = "import sys, armrank; print(' '.join(m for m in ('numpy', 'sympy', 'scipy', 'rich', 'click') if m in sys.modules))"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.strip() == "", r.stdout + r.stderr


def test_bad_input_names_its_field(tmp_path):
    import pytest

    from armrank.core.errors import InputError

    with pytest.raises(InputError) as e:
        armrank.analyze("pendubot", at="q=1,2,3")
    assert e.value.field == "at"
    with pytest.raises(InputError) as e:
        armrank.report(armrank.analyze("two-link"), str(tmp_path / "x.docx"))
    assert e.value.field == "path" and ".pdf" in str(e.value)
