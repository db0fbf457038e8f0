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
