"""The documentation a reader follows: every relative link resolves, every command shown parses.

Cheap checks, no analysis is run: the links of README.md, docs/*.md and bench/results/README.md point at files
that exist (and at headings that exist, for an anchor); every ``armrank ...`` line of a ```sh block of the README
names a subcommand whose ``--help`` exits 0, and its options parse; the README's CI section shows the recipe
tests/test_pipeline.py runs.
"""

import re
import shlex
from pathlib import Path

import click
import pytest
from click.testing import CliRunner
from conftest import REPO

ROOT = Path(REPO)
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), ROOT / "bench" / "results" / "README.md"]
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
FENCE = re.compile(r"^```(\w*)\s*$")


def prose(text: str) -> str:
    """The text outside fenced code blocks and inline code spans (links there are not links)."""
    out, fenced = [], False
    for line in text.splitlines():
        if FENCE.match(line):
            fenced = not fenced
            continue
        if not fenced:
            out.append(re.sub(r"`[^`]*`", "", line))
    return "\n".join(out)


def blocks(text: str, lang: str) -> list[str]:
    """The bodies of the fenced blocks of one language."""
    found, body, current = [], [], None
    for line in text.splitlines():
        m = FENCE.match(line)
        if m and current is None:
            current, body = m.group(1), []
        elif m:
            if current == lang:
                found.append("\n".join(body))
            current = None
        elif current is not None:
            body.append(line)
    return found


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(page: Path) -> set[str]:
    return {slug(m.group(1)) for m in re.finditer(r"^#{1,6} (.+)$", prose(page.read_text(encoding="utf-8")), re.M)}


def links(page: Path) -> list[str]:
    return [t for t in LINK.findall(prose(page.read_text(encoding="utf-8"))) if not re.match(r"[a-z][a-z0-9+.-]*:", t)]


def test_the_parser_finds_the_links():
    assert sum(len(links(p)) for p in PAGES) >= 30
    assert "figures/sweep-2r-lel.png" in links(ROOT / "docs" / "sweeps.md")  # images count as links


def test_the_manual_has_its_pages():
    names = {p.name for p in (ROOT / "docs").glob("*.md")}
    assert {"index.md", "spec.md", "techniques.md", "reports.md", "sweeps.md", "placement.md", "urdf.md", "json.md",
            "errors.md", "layout.md"} <= names
    index = set(links(ROOT / "docs" / "index.md"))
    assert {n for n in names if n != "index.md"} <= index  # the index links every page


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_resolves(page):
    broken = []
    for target in links(page):
        path, _, anchor = target.partition("#")
        dest = (page.parent / path).resolve() if path else page
        if not dest.exists():
            broken.append(f"{target}: no file {dest}")
        elif anchor and (dest.suffix != ".md" or anchor not in anchors(dest)):
            broken.append(f"{target}: no heading #{anchor} in {dest.name}")
    assert not broken, f"{page.relative_to(ROOT)}: " + "; ".join(broken)


def readme_commands() -> list[list[str]]:
    """Every ``armrank ...`` command of the README's sh blocks, as argv after ``armrank`` (continuations joined)."""
    commands = []
    for body in blocks((ROOT / "README.md").read_text(encoding="utf-8"), "sh"):
        for line in body.replace("\\\n", " ").splitlines():
            words = shlex.split(line, comments=True)
            if words and words[0] == "armrank":
                commands.append(words[1:])
    return commands


def test_readme_shows_commands():
    assert len(readme_commands()) >= 5


def test_every_readme_command_parses():
    from armrank.cli.main import cli

    runner = CliRunner()
    subcommands = sorted({argv[0] for argv in readme_commands() if argv and not argv[0].startswith("-")})
    assert {"analyze", "report", "diff"} <= set(subcommands)
    for name in subcommands:
        r = runner.invoke(cli, [name, "--help"])
        assert r.exit_code == 0, f"armrank {name} --help: exit {r.exit_code}: {r.output}"
    assert runner.invoke(cli, ["--help"]).exit_code == 0
    for argv in readme_commands():  # the options and arguments parse (click's parser alone: no conversion, nothing run)
        if not argv:
            continue
        cmd = cli.commands[argv[0]]
        _, extra, _ = cmd.make_parser(click.Context(cmd, info_name=argv[0])).parse_args(list(argv[1:]))
        assert not extra or cmd.allow_extra_args, f"armrank {shlex.join(argv)}: unexpected arguments {extra}"


def test_readme_ci_section_is_the_recipe_the_pipeline_test_runs():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    ci = text[text.index("### In CI"):]
    ci = ci[: ci.index("\n### ", 1)]
    recipe = "\n".join(blocks(ci, "sh"))
    assert "armrank report scara two-link -o new.json" in recipe
    assert "armrank diff tests/golden/paper.json new.json" in recipe
    assert "tests/test_pipeline.py" in ci


# --- every code block runs, so that a stale example fails -----------------------------------------------------
# ```python blocks run top to bottom, one namespace per page, in an empty directory holding the files the examples
# name (``my_arm.toml``: the packaged under-actuated three-link example).  ```sh blocks: every ``armrank ...`` line runs (slow)
# in such a directory, in order, through the command line's own entry point; a line naming a file the reader
# brings (a robot of their own) or starting the interactive TUI is parsed but not run, and says so in READER_FILES.

CODE_PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
READER_FILES = {"robot.urdf", "robot.xml", "planar2r.urdf", "grid.json"}  # grid.json comes from a planar2r.urdf sweep
# too long for CI (every sensor set at each of Lee's eight equilibria: over 10 minutes on a shared 2-core runner):
# parsed, not run
HEAVY = [["report", "lee-3link", "--placement", "equilibria", "--sensors", "all"]]


def workspace(tmp_path: Path) -> Path:
    import shutil

    shutil.copy(ROOT / "core" / "examples" / "underactuated_3link.toml", tmp_path / "my_arm.toml")
    golden = ROOT / "tests" / "golden" / "paper.json"
    (tmp_path / "tests" / "golden").mkdir(parents=True)
    shutil.copy(golden, tmp_path / "tests" / "golden" / "paper.json")
    shutil.copy(golden, tmp_path / "old.json")
    shutil.copy(golden, tmp_path / "new.json")
    return tmp_path


def python_pages() -> list[Path]:
    return [p for p in CODE_PAGES if blocks(p.read_text(encoding="utf-8"), "python")]


def test_the_pages_have_python_examples():
    assert {p.name for p in python_pages()} >= {"README.md", "notebooks.md"}


SLOW_PAGES = {"README.md"}  # its block writes a PDF and sweeps 61 points: ~30 s, so make test-slow runs it


@pytest.mark.parametrize("page", [pytest.param(p, marks=pytest.mark.slow) if p.name in SLOW_PAGES and p.parent == ROOT else p
                                  for p in python_pages()], ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_python_block_runs(page, tmp_path, monkeypatch):
    pytest.importorskip("control")
    monkeypatch.chdir(workspace(tmp_path))
    namespace: dict = {"__name__": "__docs__"}
    for k, body in enumerate(blocks(page.read_text(encoding="utf-8"), "python")):
        try:
            exec(compile(body, f"{page.name}, python block {k + 1}", "exec"), namespace)
        except Exception as e:
            raise AssertionError(f"{page.relative_to(ROOT)}, python block {k + 1} fails: {type(e).__name__}: {e}") from e


def sh_commands(page: Path) -> list[list[str]]:
    out = []
    for body in blocks(page.read_text(encoding="utf-8"), "sh"):
        for line in body.replace("\\\n", " ").splitlines():
            words = shlex.split(line, comments=True)
            if words and words[0] == "armrank":
                out.append(words[1:])
    return out


def runnable(argv: list[str]) -> bool:
    return bool(argv) and argv[0] != "tui" and not READER_FILES & set(argv) and not any(argv[:len(h)] == h for h in HEAVY)


@pytest.mark.parametrize("page", [p for p in CODE_PAGES if sh_commands(p)], ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_sh_command_of_the_docs_parses(page):
    """Those run below and those that are not: the subcommand exists and its options parse (click's parser alone)."""
    from armrank.cli.main import cli

    for argv in sh_commands(page):
        if not argv:
            continue
        assert argv[0] in cli.commands, f"{page.name}: armrank {shlex.join(argv)}: no subcommand {argv[0]!r}"
        cmd = cli.commands[argv[0]]
        _, extra, _ = cmd.make_parser(click.Context(cmd, info_name=argv[0])).parse_args(list(argv[1:]))
        assert not extra or cmd.allow_extra_args, f"{page.name}: armrank {shlex.join(argv)}: unexpected arguments {extra}"


def test_the_commands_left_unrun_are_the_readers_own():
    skipped = [a for p in CODE_PAGES for a in sh_commands(p) if not runnable(a)]
    assert all(not a or a[0] == "tui" or READER_FILES & set(a) or any(a[:len(h)] == h for h in HEAVY) for a in skipped)
    assert sum(runnable(a) for p in CODE_PAGES for a in sh_commands(p)) >= 25


@pytest.mark.slow
@pytest.mark.parametrize("page", [p for p in CODE_PAGES if any(runnable(a) for a in sh_commands(p))],
                         ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_sh_command_runs(page, tmp_path, monkeypatch):
    from armrank.cli.main import cli

    monkeypatch.chdir(workspace(tmp_path))
    runner = CliRunner()
    for argv in filter(runnable, sh_commands(page)):
        r = runner.invoke(cli, argv, catch_exceptions=False)
        ok = (0, 1) if argv[0] == "diff" else (0,)  # diff: 1 says "changed"
        assert r.exit_code in ok, f"{page.relative_to(ROOT)}: armrank {shlex.join(argv)}: exit {r.exit_code}: {r.output[-2000:]}"
