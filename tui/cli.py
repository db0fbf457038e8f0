"""The ``armrank`` command line.  Heavy libraries are imported inside the commands."""

from __future__ import annotations

import functools
import os
import sys

import click

from .exitcodes import Exit


def _fail(code: Exit, msg: str) -> None:
    click.echo(f"armrank: error: {msg}", err=True)
    sys.exit(int(code))


def guarded(f):
    """Map errors to exit codes with a one-line message; never a traceback."""

    @functools.wraps(f)
    def wrapper(*args, **kwargs):
        from armrank.core.errors import ComputationError, InputError

        try:
            return f(*args, **kwargs)
        except InputError as e:
            _fail(Exit.BAD_INPUT, str(e))
        except ComputationError as e:
            _fail(Exit.COMPUTATION, f"computation failed: {e}")
        except KeyboardInterrupt:
            click.echo("armrank: interrupted", err=True)
            sys.exit(int(Exit.INTERRUPTED))
        except (click.exceptions.Exit, click.ClickException, SystemExit):
            raise
        except Exception as e:  # pragma: no cover - last resort, still one line
            if os.environ.get("ARMRANK_DEBUG"):
                raise
            _fail(Exit.COMPUTATION, f"computation failed: {type(e).__name__}: {e}")

    return wrapper


def arm_options(f):
    f = click.option("--n", "n", type=click.IntRange(min=None), default=None, help="number of links, for presets that take it")(f)
    f = click.option("--actuated", default=None, help="joints with a motor, 1-based, e.g. 1,3 (default all)")(f)
    f = click.option("--sensed", default=None, help="measured outputs: q1,dq2,... or ee (default all joint positions)")(f)
    f = click.option("--at", "at", default="origin", show_default=True, help="operating point: origin | equilibrium:K | q=v1,v2,...")(f)
    f = click.option("--set", "sets", multiple=True, help="override one spec field or parameter, path=value (repeatable)")(f)
    return f


@click.group(invoke_without_command=True, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="armrank")
@click.pass_context
def cli(ctx: click.Context) -> None:
    """Controllability and observability of robotic arms: the three techniques of Rubio et al.
    (IEEE Access 2022) side by side with an exact reference.  Without a command, opens the
    terminal UI."""
    if ctx.invoked_subcommand is None:
        try:
            from .app import run_app
        except ImportError as e:
            _fail(Exit.BAD_INPUT, f"the terminal UI is not available ({e}); install armrank[tui]")
        sys.exit(run_app())


@cli.command()
@click.option("--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True)
def presets(fmt: str) -> None:
    """List the built-in arms."""
    from armrank.core.presets import all_presets

    ps = all_presets()
    if fmt == "json":
        import json

        click.echo(json.dumps([{"name": p.name, "kind": p.kind, "takes_n": p.takes_n, "description": p.description} for p in ps],
                              indent=2, sort_keys=True))
        return
    w = max(len(p.name) for p in ps)
    for p in ps:
        click.echo(f"{p.name.ljust(w)}  {p.description}")


def _check_n(n):
    if n is not None and n < 1:
        from armrank.core.errors import InputError
        from armrank.core.presets import MAX_N

        raise InputError("--n", f"{n} links is out of range", f"1..{MAX_N}")


@cli.command()
@click.argument("target")
@arm_options
@click.option("--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True)
@click.option("--no-matrices", is_flag=True, help="table view: only the comparison, no A0/B0")
@guarded
def analyze(target, n, actuated, sensed, at, sets, fmt, no_matrices) -> None:
    """Analyse TARGET (a preset name or a TOML spec) with every technique."""
    _check_n(n)
    from armrank.core.targets import build_analysis, parse_sets

    a = build_analysis(target, n=n, actuated=actuated, sensed=sensed, at=at, sets=parse_sets(sets))
    if fmt == "json":
        from armrank.reports.canonical import analysis_json

        click.echo(analysis_json(a), nl=False)
        return
    from rich.console import Console

    from .table import render

    render(a, Console(), matrices=not no_matrices)


@cli.command()
@click.argument("targets", nargs=-1, required=True)
@arm_options
@click.option("-o", "--output", "output", required=True, help="output file; the format comes from the suffix: .html .pdf .json .tex .md")
@click.option("--timestamp", is_flag=True, help="PDF: record the creation time (default none; SOURCE_DATE_EPOCH is honoured)")
@guarded
def report(targets, n, actuated, sensed, at, sets, output, timestamp) -> None:
    """Write a report of one or more TARGETS to a file (.html, .pdf, .json, .tex, .md).

    Several targets make one report, in order: `armrank report scara two-link -o paper.pdf`
    mirrors sections III and IV of the paper."""
    _check_n(n)
    from armrank.core.errors import InputError
    from armrank.core.targets import build_analysis, parse_sets

    from armrank.reports.render import FORMATS, render_report

    suffix = os.path.splitext(output)[1].lower()
    if suffix not in FORMATS:
        raise InputError("-o", f"unknown report format {suffix or '(no suffix)'!r}", ", ".join(FORMATS))
    sets_d = parse_sets(sets)
    analyses = [build_analysis(t, n=n, actuated=actuated, sensed=sensed, at=at, sets=sets_d) for t in targets]
    from armrank.reports.pdf import PdfUnavailable

    try:
        path = render_report(analyses, output, timestamp=timestamp)
    except PdfUnavailable as e:
        _fail(Exit.BAD_INPUT, f"cannot write a PDF: {e}")
    click.echo(f"wrote {path}")


@cli.command()
@click.argument("old", type=click.Path(dir_okay=False))
@click.argument("new", type=click.Path(dir_okay=False))
@click.option("--rtol", type=click.FloatRange(min=0), default=1e-9, show_default=True, help="relative tolerance for numbers")
@click.option("--atol", type=click.FloatRange(min=0), default=1e-12, show_default=True, help="absolute tolerance for numbers")
@click.option("--format", "fmt", type=click.Choice(["text", "json", "markdown"]), default="text", show_default=True)
@guarded
def diff(old, new, rtol, atol, fmt) -> None:
    """Compare two JSON reports: exit 0 no change, 1 changed, 2 bad input.

    Verdict flips come first, then changed matrices with the entries that moved, applicability
    changes, and new or gone warnings."""
    from armrank.reports.diff import diff_files, format_diff

    d = diff_files(old, new, rtol=rtol, atol=atol)
    click.echo(format_diff(d, fmt), nl=False)
    sys.exit(int(Exit.CHANGED) if d.changed else 0)


def main() -> None:
    try:
        cli(prog_name="armrank")
    except KeyboardInterrupt:
        click.echo("armrank: interrupted", err=True)
        sys.exit(int(Exit.INTERRUPTED))


if __name__ == "__main__":
    main()
