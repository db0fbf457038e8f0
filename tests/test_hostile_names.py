"""Names are text (issue 24): each sink of reports/escape.py shows any string as written, never interpreted.

Property tests over random strings (hypothesis), one per sink, check that the sink's own parser (Rich's markup,
markdown-it (CommonMark, what Rich renders Markdown with), matplotlib's mathtext switch, an XML parser, a LaTeX
tokenizer) reads the escaped string back as the visible string; the reproductions of the issue then run through
the command line."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from armrank.reports import escape

# the characters that matter to some sink, and any other text
HOSTILE = st.text(alphabet=st.sampled_from(list("\\\\[[]/:@$#*_`<>&!|~{}%^-+=.()1 a\n\r\t\x1b\x07\x00\x7f\x9b\u202e\u2028\udcff")), max_size=40)
ANY = st.one_of(st.text(max_size=40), HOSTILE)
PROPS = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@PROPS
@given(ANY)
@example("x\x1b]52;c;SGk=\x1b\\ \x1b[2J")
def test_visible_has_no_control_character_and_encodes(s):
    v = escape.visible(s)
    assert not any(ord(c) < 0x20 or 0x7F <= ord(c) <= 0x9F for c in v)
    assert "\u202e" not in v and "\u2028" not in v
    v.encode("utf-8")  # a lone surrogate (a file name that is not UTF-8) is U+FFFD
    if all(c.isalnum() or c == " " for c in s):
        assert v == s  # plain text is untouched


def test_visible_shows_controls_as_escapes():
    assert escape.visible("x\x1b]52;c\x07\n\t") == "x\\x1b]52;c\\x07\\n\\t"
    assert escape.visible("a\u202eb\x9bc") == "a\\u202eb\\x9bc"
    assert escape.visible("f\udcffx") == "f\ufffdx"
    assert escape.visible("Ünïcødé ✓ 机械臂") == "Ünïcødé ✓ 机械臂"


@PROPS
@given(ANY)
@example("UR5 [v2] [link=https://x]docs[/link]")
@example("arm [/]")
@example("R [/bold]")
@example("a\\")
@example("\\[b]")
def test_rich_markup_shows_the_string(s):
    from rich.text import Text

    # as it is used: between the markup of a style (a trailing backslash is doubled so it never escapes the tag after it)
    assert Text.from_markup(f"[bold]{escape.rich_markup(s)}[/bold] end", emoji=False).plain == escape.visible(s) + " end"
    assert Text.from_markup(f"x {escape.rich_markup(s)}[i]y[/i]", emoji=False).plain == f"x {escape.visible(s)}y"
    assert escape.rich_text(s).plain == escape.visible(s)


def _inline_text(tokens) -> str:
    """The literal text of one rendered Markdown paragraph; fails on any markup token."""
    kinds = [t.type for t in tokens]
    assert kinds == ["paragraph_open", "inline", "paragraph_close"], kinds
    children = tokens[1].children
    bad = [c.type for c in children if c.type != "text"]
    assert not bad, bad
    return "".join(c.content for c in children)


@PROPS
@given(ANY)
@example("<img src=x onerror=alert(1)>")
@example("<script>x</script>")
@example("x\n## heading")
@example("@octocat ![i](https://x/y.png)")
@example("1. list")
@example("- item")
@example(" -")
@example("    code")
@example("===")
@example("a|b")
def test_markdown_is_one_paragraph_of_literal_text(s):
    from markdown_it import MarkdownIt

    md = MarkdownIt("commonmark").enable("table").enable("strikethrough")
    expected = re.sub(r"(?<![A-Za-z0-9])@", "@" + escape.WORD_JOINER, escape.visible(s))
    expected = escape.WORD_JOINER + expected if expected[:1].isspace() else expected  # leading spaces: never a list or code
    assert "\n" not in escape.markdown(s)
    assert _inline_text(md.parse(f"Name: {escape.markdown(s)} end")) == f"Name: {expected} end"
    assert _inline_text(md.parse(f"{escape.markdown(s)} end")) == f"{expected} end".lstrip(" ")  # at a line's start
    # in a table cell: the row keeps its two cells
    toks = md.parse(f"| a | b |\n|---|---|\n| {escape.markdown(s)} | z |\n")
    cells = [t for t in toks if t.type == "inline"]
    assert len(cells) == 4 and cells[3].content == "z"


@PROPS
@given(ANY)
@example("$\\frac{$")
@example("a\\$b")
def test_mathtext_is_never_math_and_shows_the_string(s):
    from matplotlib.text import Text

    t = Text(0, 0, "")
    shown, is_math = t._preprocess_math(escape.mathtext(s))
    assert is_math is False
    assert shown == escape.visible(s)


_TEX_BACK = {r"\textbackslash{}": "\\", r"\textasciitilde{}": "~", r"\textasciicircum{}": "^", r"\textless{}": "<",
             r"\textgreater{}": ">", r"\textbar{}": "|", r"\dots{}": "…", "---": "—", "--": "–"}


@PROPS
@given(ANY)
@example("name\n\nwith a blank line")
@example("\\input{/etc/passwd}")
def test_latex_has_no_active_character_and_reads_back(s):
    s = s.replace("-", "")  # '-' and '--' are TeX's own ligatures (the en dash): not a user's special character
    out = escape.latex(s)
    assert "\n" not in out and "\r" not in out
    # tokenize: every backslash starts one of the escapes, no special character is left bare
    pattern = "|".join(re.escape(k) for k in sorted(_TEX_BACK, key=len, reverse=True)) + r"|\\[&%$#_{}]|\$\\[a-z]+\$"
    rest = re.sub(pattern, "", out)
    assert not set(rest) & set("\\&%$#_{}~^<>|"), rest
    back = re.sub(pattern, lambda m: _TEX_BACK.get(m.group(0), m.group(0)[1:]), out)
    if not set(s) & set("—–−≠→σ×⚠…′“”’·±"):
        assert back == escape.visible(s)


@pytest.mark.filterwarnings("ignore:Glyph .* missing from font")  # random code points DejaVu has no glyph for
@pytest.mark.filterwarnings("ignore:No artists with labels")  # a label starting with _ is not in a legend (not a sink here)
@settings(max_examples=60, deadline=None)
@given(ANY)
def test_a_label_with_any_text_keeps_an_svg_figure_valid_xml(s):
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(2, 1))
    ax.set_title(escape.mathtext(s))
    ax.plot([0, 1], [0, 1], label=escape.mathtext(s))
    ax.legend()
    buf = io.StringIO()
    plt.rcParams["svg.fonttype"] = "none"
    fig.savefig(buf, format="svg")
    plt.close(fig)
    ET.fromstring(buf.getvalue().encode("utf-8"))


# ----------------------------------------------------------------------------- the reproductions, through the command line

from limits import limited_cli  # noqa: E402

LINK = '[[links]]\njoint = "R"\nmass = 1\nlength = 0.5\n'


def _spec(tmp_path, name: str, extra: str = "", link_extra: str = "", file: str = "t.toml") -> str:
    (tmp_path / file).write_text(f'name = "{name}"\nkind = "planar"\n{extra}{LINK}{link_extra}', encoding="utf-8")
    return file


def test_a_terminal_escape_in_the_name_reaches_no_terminal(tmp_path):
    f = _spec(tmp_path, r"x\u001b]52;c;SGk=\u001b\\ \u001b[2J")
    r = limited_cli("analyze", f, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert b"\x1b" not in r.stdout + r.stderr
    assert r.stdout.startswith(rb"x\x1b]52;c;SGk=\x1b\ \x1b[2J")
    j = limited_cli("analyze", f, "--format", "json", cwd=tmp_path)  # the JSON keeps the name as it is (JSON-escaped)
    assert b'"name": "x\\u001b]52;c;SGk=\\u001b\\\\ \\u001b[2J"' in j.stdout


@pytest.mark.parametrize("name", ["UR5 [v2] [link=https://x]docs[/link]", "arm [/]", "arm :cat: [bold]x"])
def test_rich_markup_in_the_name_is_shown_as_written(tmp_path, name):
    r = limited_cli("analyze", _spec(tmp_path, name), "--no-matrices", cwd=tmp_path, env={"COLUMNS": "200"})
    assert r.returncode == 0, r.stderr
    out = r.stdout.decode()
    assert out.startswith(name + " — ")
    assert f"{name}: comparison of results at origin" in out  # the table's title too


def test_unknown_keys_with_markup_or_escapes_are_one_line(tmp_path):
    f = _spec(tmp_path, "a", extra='"[/x]" = 1\n')
    r = limited_cli("analyze", f, cwd=tmp_path)
    assert r.returncode == 2 and r.stdout == b""
    assert r.stderr.decode().startswith("armrank: error: t.toml: [/x]: unknown key (allowed: name,")
    f = _spec(tmp_path, "a", extra='"k\\u001b[2J\\nline" = 1\n')
    r = limited_cli("analyze", f, cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.count(b"\n") == 1 and b"\x1b" not in r.stderr
    assert r.stderr.startswith(rb"armrank: error: t.toml: k\x1b[2J\nline: unknown key")


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
def test_a_urdf_robot_name_with_markup(tmp_path):
    (tmp_path / "r.urdf").write_text(
        '<robot name="R [/bold]"><link name="base"/><link name="l1"><inertial><mass value="1"/><origin xyz="0.25 0 0"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>'
        '<joint name="j$\\frac{$" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>'
        '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint></robot>')
    r = limited_cli("analyze", "r.urdf", "--no-matrices", cwd=tmp_path, env={"COLUMNS": "200"})
    assert r.returncode == 0, r.stderr
    assert b"R [/bold]: comparison of results at origin" in r.stdout
    r = limited_cli("report", "r.urdf", "-o", "r.html", "-q", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    _valid_svgs((tmp_path / "r.html").read_text())


def _valid_svgs(html: str) -> list[str]:
    import base64

    svgs = [base64.b64decode(u).decode() for u in re.findall(r"data:image/svg\+xml;base64,([A-Za-z0-9+/=]+)", html)]
    svgs += re.findall(r"<svg.*?</svg>", html, flags=re.S)
    for s in svgs:
        ET.fromstring(s)
    return svgs


@pytest.mark.slow  # moved to make test-slow (CI runs it) to keep make test well under 10 minutes
def test_mathtext_and_a_control_character_in_names_and_labels(tmp_path):
    """``$\\frac{$`` in the arm's name and a label, BEL and a newline in labels: every format is written, every SVG
    is XML, the label is drawn as written (controls visible), the LaTeX has no bare newline in a name."""
    f = _spec(tmp_path, r"$\\frac{$ arm", link_extra='label = "$\\\\frac{$ \\u0007 ctl"\n' + LINK + 'label = "a\\n\\nb"\n')
    r = limited_cli("report", f, "-q", "-o", "m.html", "-o", "m.md", "-o", "m.tex", "-o", "m.json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stderr == b""
    svgs = _valid_svgs((tmp_path / "m.html").read_text())
    assert any(r"z11: $\frac{$ \x07 ctl" in s for s in svgs)
    tex = (tmp_path / "m.tex").read_text()
    assert r"\section*{III. \$\textbackslash{}frac\{\$ arm robotic arm}" in tex
    assert "\n\n" not in "".join(line for line in tex.splitlines(keepends=True) if "frac" in line)
    md = (tmp_path / "m.md").read_text()
    assert r"## III. \$\\frac{\$ arm robotic arm" in md


def test_a_tex_name_with_a_blank_line_stays_in_its_section(tmp_path):
    f = _spec(tmp_path, r"two\n\nparagraphs")
    r = limited_cli("report", f, "-q", "-o", "x.tex", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    tex = (tmp_path / "x.tex").read_text()
    assert r"\section*{III. two\textbackslash{}n\textbackslash{}nparagraphs robotic arm}" in tex


def test_markdown_in_a_name_is_text_in_md_reports_and_diff(tmp_path):
    from markdown_it import MarkdownIt

    name = r"<img src=x onerror=alert(1)> @octocat\n## owned ![i](https://x/i.png) <script>x</script>"
    f = _spec(tmp_path, name)
    r = limited_cli("report", f, "-q", "-o", "x.md", "-o", "old.json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    md = (tmp_path / "x.md").read_text()
    tokens = MarkdownIt("commonmark").enable("table").parse(md)
    assert not [t for t in tokens if t.type in ("html_block", "image")]
    assert not [c for t in tokens if t.children for c in t.children if c.type in ("html_inline", "image")]
    assert [t.markup for t in tokens if t.type == "heading_open"].count("#") == 1  # the title only
    assert "@\u2060octocat" in md
    # diff --format markdown: the same discipline, for a name given in the JSON
    import json

    doc = json.loads((tmp_path / "old.json").read_text())
    doc["arm"]["name"] = "x\n## <img src=y> @team"
    (tmp_path / "new.json").write_text(json.dumps(doc))
    d = limited_cli("diff", "old.json", "new.json", "--format", "markdown", cwd=tmp_path)
    assert d.returncode in (0, 1), d.stderr
    text = d.stdout.decode()
    tokens = MarkdownIt("commonmark").enable("table").parse(text)
    assert not [c for t in tokens if t.children for c in t.children if c.type in ("html_inline", "image")]
    assert "<img" not in text.replace("\\<img", "") and "@team" not in text
    t = limited_cli("diff", "old.json", "new.json", cwd=tmp_path)
    assert b"\x1b" not in t.stdout and b"\n## " not in t.stdout
