"""Determinism across processes: `armrank report scara two-link -o FILE` run in two
separate processes with different PYTHONHASHSEED gives the same bytes (HTML, JSON, Markdown, LaTeX)
and, for the PDF, the same extracted text and metadata.

(tests/test_reports.py renders twice in one process and against golden files; here the hash
seed, which orders sets and dicts of symbols in sympy, differs between the two runs.)  One
process per seed writes every format of the test, each by the `report` command itself.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys

import pytest
from conftest import REPO

SCRIPT = """
import sys
from armrank.cli.main import cli
out = sys.argv[1]
for fmt in sys.argv[2:]:
    try:
        cli.main(["report", "scara", "two-link", "-o", f"{out}/paper.{fmt}"], prog_name="armrank", standalone_mode=False)
    except SystemExit as e:
        if e.code:
            raise
"""


def _render(tmp_path, seed: str, fmts: list[str]) -> dict[str, bytes]:
    out = tmp_path / f"seed{seed}"
    out.mkdir()
    env = dict(os.environ, PYTHONSAFEPATH="1", PYTHONHASHSEED=seed)
    env.pop("SOURCE_DATE_EPOCH", None)
    r = subprocess.run([sys.executable, "-c", SCRIPT, str(out), *fmts], capture_output=True, text=True, cwd=REPO,
                       env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    return {f: (out / f"paper.{f}").read_bytes() for f in fmts}


def _pdf_view(data: bytes) -> tuple[str, int, dict]:
    from pypdf import PdfReader

    rd = PdfReader(io.BytesIO(data))
    return "\n".join(p.extract_text() for p in rd.pages), len(rd.pages), dict(rd.metadata or {})


def _compare(a: dict[str, bytes], b: dict[str, bytes]) -> None:
    for fmt in a:
        if fmt == "pdf":
            ta, tb = _pdf_view(a[fmt]), _pdf_view(b[fmt])
            assert ta[1] == tb[1], "page count"
            assert ta[2] == tb[2], ("metadata", ta[2], tb[2])
            assert ta[0] == tb[0], "extracted text differs"
            assert "/CreationDate" not in ta[2]
        else:
            assert a[fmt] == b[fmt], f"paper.{fmt} differs between PYTHONHASHSEED runs"
            assert len(a[fmt]) > 1000


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
def test_json_and_markdown_identical_across_hash_seeds(tmp_path):
    fmts = ["json", "md"]
    _compare(_render(tmp_path, "1", fmts), _render(tmp_path, "4242", fmts))


@pytest.mark.slow
def test_every_format_identical_across_hash_seeds(tmp_path):
    fmts = ["json", "md", "tex", "html", "pdf"]
    a, b = _render(tmp_path, "0", fmts), _render(tmp_path, "98765", fmts)
    _compare(a, b)
    assert a["pdf"] == b["pdf"]  # with the fixed font-subsetting epoch the PDF bytes agree too


def test_sweep_figure_bytes_do_not_depend_on_what_the_process_drew_before():
    """Figure 1 of an analysis report sets matplotlib's rcParams (font size, grid); a sweep figure drawn
    after it in the same process (the TUI exports both) must be the bytes `armrank sweep --report` draws."""
    from armrank.core.analysis.request import Request
    from armrank.core.sweep.grid import SweepOptions
    from armrank.core.sweep.run import run_sweep
    from armrank.reports.figures import _setup
    from armrank.reports.sweep import figure_bytes

    r = run_sweep(Request("pendubot"), ["q1=-pi:pi:9"], SweepOptions(techniques=("reference",)))
    fresh = figure_bytes(r, "ctrb_pbh", "reference")
    _setup()
    assert figure_bytes(r, "ctrb_pbh", "reference") == fresh
