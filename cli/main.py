"""The ``armrank`` command line.  Heavy libraries are imported inside the commands.

(Over 500 lines: the eight commands share their click options and error handling here; each command is a thin
door that builds a :class:`~armrank.core.analysis.request.Request` and hands it on, so splitting them would only
scatter the shared decorators.)
"""

from __future__ import annotations

import contextlib
import errno
import functools
import gc
import io
import os
import sys
from typing import NoReturn

import click

from armrank.cli import collector, signals, threads
from armrank.cli.exitcodes import Exit
from armrank.core.linear.info import IDS as TECHNIQUE_IDS
from armrank.core.linear.info import REFERENCE_ID
from armrank.reports.escape import terminal


def _fail(code: Exit, msg: str) -> NoReturn:
    click.echo(f"armrank: error: {terminal(msg)}", err=True)  # one line, whatever the names in it hold
    sys.exit(int(code))


class StdoutError(OSError):
    """A write to stdout failed (``> /dev/full``): told apart from the computation's own errors."""


class StdoutClosed(BrokenPipeError):
    """stdout's reader went away (``| head``, ``| true``)."""


class _Stdout(io.FileIO):
    """File descriptor 1, whose failed writes say that they are stdout's."""

    def write(self, b):
        try:
            return super().write(b)
        except BrokenPipeError as e:
            raise StdoutClosed(e.errno, e.strerror) from None
        except OSError as e:
            raise StdoutError(e.errno, e.strerror) from None


def _stdout_failed(e: OSError) -> bool:
    """Whether ``e`` came from writing stdout."""
    return isinstance(e, (StdoutError, BrokenPipeError))


def console():
    """A Rich console on stdout whose closed pipe is told as one (Rich's own exits 1, which is ``diff``'s 'changed')."""
    from rich.console import Console

    class _Console(Console):
        def on_broken_pipe(self) -> None:
            raise StdoutClosed(errno.EPIPE, "Broken pipe")

    return _Console()


def _stdout_error(e: OSError) -> NoReturn:
    """stdout failed: its reader went away (``| head``, ``| true``): exit 141 quietly; else (``> /dev/full``) exit 2
    naming stdout.  stdout is pointed at /dev/null first, so the interpreter's last flush has nothing to fail on."""
    with contextlib.suppress(OSError, ValueError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    if isinstance(e, BrokenPipeError) or getattr(e, "errno", None) == errno.EPIPE:
        os._exit(int(Exit.PIPE_CLOSED))  # nothing more to say, and no one to say it to on stdout
    click.echo(f"armrank: error: stdout: cannot write the output: {e.strerror or e} (allowed: a writable stdout, "
               "a file with -o)", err=True)
    sys.stderr.flush()
    os._exit(int(Exit.BAD_INPUT))


def _check_stdio() -> None:
    """A closed stdout (``>&-``) is refused before any work: the output would be lost, and the next file opened
    (a report's temporary file) would take its descriptor and receive what is printed.  Characters that stdout's or
    stderr's encoding cannot show (``PYTHONIOENCODING=latin-1``) are written as backslash escapes."""
    for fd in (1, 2):
        try:
            os.fstat(fd)
        except OSError:
            if fd == 2:
                os._exit(int(Exit.BAD_INPUT))  # nowhere to say it
            click.echo("armrank: error: stdout: it is closed (allowed: an open stdout, e.g. > /dev/null)", err=True)
            sys.exit(int(Exit.BAD_INPUT))
    out = sys.stdout
    with contextlib.suppress(AttributeError, ValueError, OSError):
        if out.fileno() == 1:
            sys.stdout = io.TextIOWrapper(io.BufferedWriter(_Stdout(1, "w", closefd=False)), encoding=out.encoding,
                                          errors="backslashreplace", line_buffering=bool(out.line_buffering))
    with contextlib.suppress(AttributeError, ValueError):
        sys.stderr.reconfigure(errors="backslashreplace")  # type: ignore[union-attr]


def _stopped(e: KeyboardInterrupt) -> None:
    """Ctrl-C: ``interrupted``, exit 130; SIGTERM: ``terminated``, exit 143."""
    code, word = signals.stop_status(e)
    click.echo(f"armrank: {word}", err=True)
    sys.exit(int(code))


# The core names the field a bad input was given for; the command line says which option that is.
OPTION_OF_FIELD = {
    "target": "TARGET", "actuated": "--actuated", "sensed": "--sensed", "at": "--at", "n": "--n", "engine": "--engine",
    "set": "--set", "over": "--over", "base": "--base", "tip": "--tip", "output": "-o", "technique": "--technique",
    "metric": "--metric", "hold": "--hold", "sensors": "--sensors", "scheduler": "--scheduler", "plot": "--plot", "report": "--report",
    "chunk-timeout": "--chunk-timeout",
}


def option_for(field: str) -> str:
    """The option of a core field: ``actuated`` -> ``--actuated``, ``set m2`` -> ``--set m2``; other
    fields (a spec file's ``scara.toml: links.2.mass``) unchanged."""
    head, sep, rest = field.partition(" ")
    return OPTION_OF_FIELD[head] + sep + rest if head in OPTION_OF_FIELD else field


def input_message(e) -> str:
    """An ``InputError`` in the command line's words."""
    return str(e.renamed(option_for(e.field)))


class _FormatsHelp(click.Option):
    """An option whose help names the report formats (``{formats}``), read from reports/render.py only when the help
    is shown: importing it loads the PDF writer's modules, which ``armrank analyze`` never uses."""

    def get_help_record(self, ctx: click.Context) -> tuple[str, str] | None:
        from armrank.reports.render import FORMATS

        if self.help is not None and "{formats}" in self.help:
            self.help = self.help.format(formats=" ".join(FORMATS))
        return super().get_help_record(ctx)


def guarded(f):
    """Map errors to exit codes with a one-line message; never a traceback."""

    @functools.wraps(f)
    def wrapper(*args, **kwargs):
        from armrank.core.errors import ComputationError, InputError

        try:
            return f(*args, **kwargs)
        except InputError as e:
            _fail(Exit.BAD_INPUT, input_message(e))
        except ComputationError as e:
            _fail(Exit.COMPUTATION, f"computation failed: {e}")
        except KeyboardInterrupt as e:
            _stopped(e)
        except (click.exceptions.Exit, click.ClickException, SystemExit):
            raise
        except OSError as e:
            if _stdout_failed(e):  # the output could not be written: not a computation that failed
                _stdout_error(e)
            if os.environ.get("ARMRANK_DEBUG"):
                raise
            _fail(Exit.COMPUTATION, f"computation failed: {type(e).__name__}: {e}")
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
    f = click.option("--engine", "engine", type=click.Choice(["auto", "symbolic", "numeric"]), default="auto", show_default=True,
                     help="who builds the model: symbolic (Lagrange, sympy), numeric (CRBA/RNEA, planar chains), "
                          "auto: numeric for planar chains of more than 6 links")(f)
    return f


def quiet_option(f):
    """``--quiet``: no progress line on stderr (it is shown only when stderr is a terminal)."""
    return click.option("-q", "--quiet", is_flag=True, help="no progress on stderr (shown only when stderr is a terminal)")(f)


def chain_options(f):
    """``--base LINK --tip LINK``: which serial chain of a URDF (or MJCF) target to analyse."""
    f = click.option("--tip", "tip", default=None, metavar="LINK",
                     help="URDF/MJCF target: the link (MJCF: body) that ends the chain (default: the only leaf)")(f)
    f = click.option("--base", "base", default=None, metavar="LINK",
                     help="URDF/MJCF target: the link (MJCF: body) the chain starts from (default: the root, MJCF: world)")(f)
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
            from armrank.tui.app import run_app
        except ImportError as e:
            _fail(Exit.BAD_INPUT, f"the terminal UI is not available ({e}); install armrank[tui]")
        signals.restore_default()
        sys.exit(run_app())


@cli.command()
@click.argument("target", required=False)
@chain_options
@guarded
def tui(target, base, tip) -> None:
    """Open the terminal UI, on TARGET (a preset name, or a URDF, MJCF or TOML file) when given."""
    from armrank.core.arms.targets import is_robot_file
    from armrank.core.errors import InputError

    preset = None
    if target is not None and not os.path.isfile(target):
        from armrank.core.arms.presets import all_presets

        names = [p.name for p in all_presets()]
        if target not in names:
            raise InputError("TARGET", f"{target!r} is neither a preset nor a file here",
                             f"a preset ({', '.join(names)}) or a .urdf, .xml (MJCF), .toml file")
        if base or tip:
            raise InputError("--base" if base else "--tip", "only a robot file (URDF, MJCF) has links to choose", ".urdf, .xml")
        preset, target = target, None
    if target is not None:
        allowed = ".urdf, .xml (MJCF), .toml"
        robot = is_robot_file(target)
        if not robot and not target.lower().endswith(".toml"):
            raise InputError("TARGET", f"{target!r} is neither a robot file nor a TOML spec", allowed)
        if (base or tip) and not robot:
            raise InputError("--base" if base else "--tip", "only a robot file (URDF, MJCF) has links to choose", ".urdf, .xml")
        if robot:
            from armrank.core.analysis.pipeline import build
            from armrank.core.analysis.request import Request

            build(Request.parse(target, base=base, tip=tip))  # bad files and links fail here, with exit 2
    try:
        from armrank.tui.app import run_app
    except ImportError as e:
        _fail(Exit.BAD_INPUT, f"the terminal UI is not available ({e}); install armrank[tui]")
    signals.restore_default()
    sys.exit(run_app(target, base, tip, preset=preset))


@cli.command()
@click.option("--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True)
def presets(fmt: str) -> None:
    """List the built-in arms."""
    from armrank.core.arms.presets import all_presets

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
        from armrank.core.arms.presets import MAX_N
        from armrank.core.errors import InputError

        raise InputError("--n", f"{n} links is out of range", f"1..{MAX_N}")


@cli.command()
@click.argument("target")
@arm_options
@click.option("--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True)
@click.option("--no-matrices", is_flag=True, help="table view: only the comparison, no A0/B0")
@chain_options
@quiet_option
@guarded
def analyze(target, n, actuated, sensed, at, sets, engine, fmt, no_matrices, base, tip, quiet) -> None:
    """Analyse TARGET (a preset name, a TOML spec, a URDF file or a MuJoCo MJCF .xml) with every technique."""
    _check_n(n)
    from armrank.cli.progress import stages

    collector.starting()  # no garbage collection while the libraries load and the model is built (cli/collector.py)
    try:
        with stages(quiet) as st:
            from armrank.core.analysis.pipeline import TECHNIQUES_STEP, analyze_request
            from armrank.core.analysis.request import Request

            request = Request.parse(target, n=n, actuated=actuated, sensed=sensed, at=at, sets=sets, base=base, tip=tip,
                                    engine=engine)
            st.target(1, 1, target)
            a = analyze_request(request, progress=collector.settling(st.pipeline, TECHNIQUES_STEP))
    finally:
        collector.settle()  # also when the pipeline stopped early or the input was refused (an in-process caller goes on)
    if fmt == "json":
        from armrank.reports.canonical import analysis_json

        click.echo(analysis_json(a), nl=False)
        return
    from armrank.reports.terminal import render

    render(a, console(), matrices=not no_matrices)


@cli.command()
@click.argument("targets", nargs=-1, required=True)
@arm_options
@click.option("-o", "--output", "outputs", required=True, multiple=True, cls=_FormatsHelp,
              help="output file; the format comes from the suffix: {formats} (repeat -o for several formats)")
@click.option("--timestamp", is_flag=True, help="PDF: record the creation time (default none; SOURCE_DATE_EPOCH is honoured)")
@click.option("--placement", "placement_at", is_flag=False, flag_value="", default=None, metavar="[POINT|equilibria]",
              help="add 'which motors and sensors suffice' (armrank placement) to each arm: at the report's --at, "
                   "at POINT, or at every isolated equilibrium")
@click.option("--sensors", "sensors", default=None, help="with --placement: candidate sensors q | dq | ee | all  [default: q]")
@chain_options
@quiet_option
@guarded
def report(targets, n, actuated, sensed, at, sets, engine, outputs, base, tip, timestamp, placement_at, sensors, quiet) -> None:
    """Write a report of one or more TARGETS to one or more files (.html, .pdf, .json, .tex, .md, .mat).

    Several targets make one report, in order: `armrank report scara two-link -o paper.pdf`
    mirrors sections III and IV of the paper.  Several `-o` files are rendered from one analysis
    (`-o paper.pdf -o paper.json`).  `--placement` adds to each arm which motor and sensor sets
    suffice (the answer of `armrank placement`, then its tables).  A `.mat` file holds every technique's
    A0, B0, D0, ranks and verdicts for MATLAB (docs/reports.md).  A sweep grid
    (`armrank sweep ... -o grid.json`) as the only target gives the sweep's report (.html or .pdf) with its maps."""
    _check_n(n)
    from armrank.core.errors import InputError
    from armrank.reports.render import FORMATS, render_report

    if sensors is not None and placement_at is None:
        raise InputError("sensors", "--sensors chooses the candidates of --placement", "add --placement, or drop --sensors")
    from armrank.reports.files import check_writable

    sweep_file = _sweep_file(targets[0]) if len(targets) == 1 else None
    if sweep_file is not None:
        if placement_at is not None:
            raise InputError("--placement", "a sweep grid has no placement", "an arm: a preset name, a .toml or .urdf path")
        for output in outputs:
            check_writable(output, "-o")
        for output in outputs:
            click.echo(f"wrote {terminal(_sweep_report(sweep_file, output, None, 'pbh', timestamp))}")
        return
    for output in outputs:  # every format and file is checked before anything is computed
        suffix = os.path.splitext(output)[1].lower()
        if suffix not in FORMATS:
            raise InputError("-o", f"unknown report format {suffix or '(no suffix)'!r} in {output!r}", ", ".join(FORMATS))
        check_writable(output, "-o")
    place_at = None
    if placement_at not in (None, "") and placement_at.strip() != "equilibria":  # read at the door, named as typed
        from armrank.core.operating.point import parse_point

        try:
            place_at = parse_point(placement_at)
        except InputError as e:
            raise e.renamed("--placement") from None
    from armrank.cli.progress import stages

    with stages(quiet) as st:
        from dataclasses import replace

        from armrank.core.analysis.pipeline import analyze_request
        from armrank.core.analysis.request import Request
        from armrank.reports.pdf import PdfUnavailable

        requests = [Request.parse(t, n=n, actuated=actuated, sensed=sensed, at=at, sets=sets, base=base, tip=tip, engine=engine)
                    for t in targets]
        analyses = []
        for k, (t, request) in enumerate(zip(targets, requests, strict=True), 1):
            st.target(k, len(targets), t)
            analyses.append(analyze_request(request, progress=st.pipeline))
        placements = None
        if placement_at is not None:
            every = placement_at.strip() == "equilibria"
            placements = [_placement_for_report(request if place_at is None else replace(request, at=place_at),
                                                sensors or "q", every, placement_at != "", st) for request in requests]
        written = []
        for output in outputs:
            st.prefix = f"{os.path.basename(output)}: "
            try:
                written.append(render_report(analyses, output, timestamp=timestamp, progress=st.stage, placements=placements))
            except PdfUnavailable as e:
                _fail(Exit.BAD_INPUT, f"cannot write a PDF: {e}")
    for path in written:
        click.echo(f"wrote {terminal(path)}")


def _placement_for_report(request, sensors, every_equilibrium: bool, own_point: bool, st):
    """``armrank placement`` of one report target; a bad point is named as ``--placement`` when it was typed there."""
    from armrank.core.analysis.placement import placement_of
    from armrank.core.errors import InputError

    st.prefix = f"{request.target}: "
    st.stage("which motors and sensors suffice (every set)")
    try:
        return placement_of(request, sensors, every_equilibrium=every_equilibrium)
    except InputError as e:
        raise (e.renamed("--placement") if own_point and e.field == "at" else e) from None


def _sweep_file(target: str):
    """A sweep result when TARGET is a sweep grid file (``.json``, ``.npz``; ``armrank.sweep/2`` or ``/1``), else None."""
    if not target.lower().endswith((".json", ".npz")) or not os.path.isfile(target):
        return None
    import json

    from armrank.core.errors import InputError
    from armrank.core.readcap import read_capped, read_capped_json_text
    from armrank.core.sweep.gridfile import result_from_dict

    if target.lower().endswith(".npz"):
        from armrank.core.sweep.gridarrays import NPZ_MAX_BYTES, from_arrays, load_npz

        return from_arrays(load_npz(read_capped(target, "TARGET", NPZ_MAX_BYTES, "sweep grid")))

    text = read_capped_json_text(target, "TARGET", "sweep grid")
    try:
        d = json.loads(text)
    except (ValueError, RecursionError) as e:
        raise InputError("TARGET", f"{target!r} is not JSON: {e}") from None
    return result_from_dict(d)


def _sweep_report(res, path: str, technique: str | None, margin: str, timestamp: bool = False, field: str = "output") -> str:
    from armrank.reports.pdf import PdfUnavailable
    from armrank.reports.sweep import write_sweep_report

    techs = res.options.techniques
    tech = technique if technique is not None and technique in techs else ("reference" if "reference" in techs else techs[0])
    try:
        return write_sweep_report(res, path, tech, margin, timestamp=timestamp, field=field)
    except PdfUnavailable as e:
        _fail(Exit.BAD_INPUT, f"cannot write a PDF: {e}")


@cli.command()
@click.argument("target")
@click.option("--over", "overs", multiple=True, required=True, metavar="NAME=START:STOP:COUNT",
              help="a grid axis: a joint coordinate (q2=-pi:pi:181) or a parameter (m3=0.1:1:10, or v1,v2,...); repeatable")
@click.option("--n", "n", type=int, default=None, help="number of links, for presets that take it")
@click.option("--actuated", default=None, help="joints with a motor, 1-based, e.g. 1,3 (default all)")
@click.option("--sensed", default=None, help="measured outputs: q1,dq2,... or ee (default all joint positions)")
@click.option("--at", "at", default="origin", show_default=True,
              help="values of the coordinates not on an axis (and the start of the equilibrium solve)")
@click.option("--set", "sets", multiple=True, help="override one parameter, name=value (repeatable)")
@chain_options
@click.option("--metric", "metrics", multiple=True, type=click.Choice(["controllability", "observability", "lel", "distance", "all"]),
              default=("all",), show_default=True,
              help="what to record at each point (repeatable); all = controllability, observability, lel; distance (opt-in, "
                   "a Gu test per rank test and point) adds tau to the rank tests, both of them when given alone")
@click.option("--technique", "techniques", multiple=True,
              type=click.Choice([*TECHNIQUE_IDS, "all"]), default=("all",),
              show_default=True, help="techniques to run at each point (repeatable)")
@click.option("--hold", type=click.Choice(["equilibria", "any"]), default="equilibria", show_default=True,
              help="under-actuated arms: evaluate only equilibria (solving the passive joints not on an axis), or any point")
@click.option("--workers", type=click.IntRange(min=1), default=1, show_default=True, help="local worker processes")
@click.option("--scheduler", default=None, metavar="tcp://HOST:PORT", help="run on a Dask distributed cluster")
@click.option("--chunk-timeout", "chunk_timeout", type=click.FloatRange(min=0, min_open=True, max=1e9), default=900, show_default=True,
              metavar="SECONDS", help="Dask: stop when no chunk finishes for SECONDS (a hung worker); the points done are kept")
@click.option("-o", "--output", "output", required=True, help="grid output: .json (canonical), .npz (typed arrays, large grids) or .parquet")
@click.option("--plot", "plot", default=None, metavar="PREFIX.png|.svg", help="figures: PREFIX-lel.png, PREFIX-obsv-TECH.png, ...")
@click.option("--plot-technique", default=REFERENCE_ID, show_default=True,
              type=click.Choice(list(TECHNIQUE_IDS)), help="technique whose margins are drawn")
@click.option("--margin", type=click.Choice(["pbh", "staircase", "sigma_min", "tau"]), default="pbh", show_default=True,
              help="margin drawn: PBH (min over eigenvalues), the staircase's smallest block singular value, sigma_min of C0/O0, "
                   "or tau, the distance to uncontrollability / unobservability (needs --metric distance)")
@click.option("--report", "report_path", default=None, metavar="FILE.html|.pdf", help="also write a report with the maps / line plots")
@click.option("--staircase", type=click.Choice(["unclear", "every"]), default=None,
              help="where SLICOT's staircase runs: only where the batch leaves a verdict unclear (default), or at every point, "
                   "its margin recorded everywhere (--margin staircase implies it)")
@guarded
def sweep(target, overs, n, actuated, sensed, at, sets, base, tip, metrics, techniques, hold, workers, scheduler, chunk_timeout,
          output, plot, plot_technique, margin, report_path, staircase) -> None:
    """Evaluate verdicts and margins of TARGET over a grid of configurations and parameters."""
    _check_n(n)
    from armrank.core.analysis.request import Request
    from armrank.core.errors import InputError
    from armrank.core.sweep.grid import DEFAULT_METRICS, TECHNIQUE_IDS, SweepOptions
    from armrank.core.sweep.run import run_sweep

    out_suffix = os.path.splitext(output)[1].lower()
    if out_suffix not in (".json", ".npz", ".parquet"):
        raise InputError("-o", f"unknown sweep output format {out_suffix or '(no suffix)'!r}", ".json, .npz, .parquet")
    if plot is not None and os.path.splitext(plot)[1].lower() not in (".png", ".svg"):
        raise InputError("--plot", f"unknown figure format {os.path.splitext(plot)[1] or '(no suffix)'!r}", ".png, .svg")
    if report_path is not None and os.path.splitext(report_path)[1].lower() not in (".html", ".pdf"):
        raise InputError("--report", f"unknown sweep report format {os.path.splitext(report_path)[1] or '(no suffix)'!r}", ".html, .pdf")
    from armrank.reports.files import check_writable

    for path, field in ((output, "-o"), (plot, "--plot"), (report_path, "--report")):
        if path is not None:
            check_writable(path, field)  # before the sweep, not after it
    if scheduler is not None:
        from armrank.core.sweep.executors import check_scheduler

        check_scheduler(scheduler)
    mets = tuple(dict.fromkeys(m for x in metrics for m in (DEFAULT_METRICS if x == "all" else (x,))))
    if mets == ("distance",):
        mets = ("controllability", "observability", "distance")
    if margin == "tau" and "distance" not in mets:
        raise InputError("--margin", "tau is drawn only when the sweep records it", "--metric distance, or another --margin")
    techs = TECHNIQUE_IDS if "all" in techniques else tuple(t for t in TECHNIQUE_IDS if t in techniques)
    if plot is not None and plot_technique not in techs:
        raise InputError("--plot-technique", f"{plot_technique!r} is not among the techniques run", ", ".join(techs))
    request = Request.parse(target, n=n, sets=sets, base=base, tip=tip, actuated=actuated, sensed=sensed, at=at)
    # decide in batch, the staircase only where full rank is not clear (core/sweep/escalate.py); at every point when
    # its margin is what the figures and the report draw
    opts = SweepOptions(techniques=techs, metrics=mets, hold=hold, staircase="every" if margin == "staircase" else (staircase or "unclear"))
    cores = _cores()
    if scheduler is None and workers > cores:  # more interpreters than cores only add memory (16 x 75 MB on 2 cores)
        click.echo(f"note: --workers {workers} is more than the {cores} cores here: using {cores}", err=True)
        workers = cores
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    with Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                  transient=True, disable=not sys.stderr.isatty(), console=None) as bar:
        task = bar.add_task("points", total=None)

        def progress(done, total):
            bar.update(task, completed=done, total=total)

        res = run_sweep(request, list(overs), opts, workers=workers, scheduler=scheduler, progress=progress, chunk_timeout=chunk_timeout)
    from armrank.reports.sweep import write_figures, write_sweep

    path = write_sweep(res, output)
    total = len(res.points)
    click.echo(f"wrote {terminal(path)} ({res.done}/{total} points)")
    for note in res.notes:
        click.echo(f"note: {terminal(note)}")
    if plot is not None and res.done:
        for f in write_figures(res, plot, plot_technique, margin):
            click.echo(f"wrote {terminal(f)}")
    if report_path is not None and res.done:
        click.echo(f"wrote {terminal(_sweep_report(res, report_path, plot_technique, margin, field='report'))}")
    if res.stopped:
        _fail(Exit.COMPUTATION, f"{res.stopped}; kept {res.done} of {total} points in {path} (slow chunks need a larger --chunk-timeout)")
    if res.interrupted:
        code, word = signals.stop_status()
        click.echo(f"armrank: {word}; kept {res.done} of {total} points", err=True)
        sys.exit(int(code))


def _cores() -> int:
    """The cores this process may run on (its affinity, else the machine's)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


class _Tolerance(click.ParamType):
    """A finite tolerance >= 0: NaN would make every comparison false (\"no change\") and inf hide every change."""

    name = "tolerance"

    def convert(self, value, param, ctx):
        import math

        try:
            x = float(value)
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number (a finite number >= 0)", param, ctx)
        if not math.isfinite(x) or x < 0:
            self.fail(f"{value!r} is not a tolerance (a finite number >= 0)", param, ctx)
        return x


TOLERANCE = _Tolerance()


@cli.command()
@click.argument("target")
@click.option("--n", "n", type=click.IntRange(min=None), default=None, help="number of links, for presets that take it")
@click.option("--actuated", default=None, help="joints with a motor, 1-based (default: the arm's own, else all)")
@click.option("--set", "sets", multiple=True, help="override one spec field or parameter, path=value (repeatable)")
@click.option("--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True)
@guarded
def equilibria(target, n, actuated, sets, fmt) -> None:
    """List the equilibria of TARGET: index K (for --at equilibrium:K), q, label."""
    _check_n(n)
    from armrank.core.analysis.pipeline import build, choose_io
    from armrank.core.analysis.request import Request

    # the equilibria are found on the symbolic model where there is one (closed forms, exact coordinates)
    from armrank.core.arms.targets import is_robot_file
    from armrank.core.model.io import IO
    from armrank.core.operating.equilibria import find_equilibria

    request = Request.parse(target, n=n, sets=sets, actuated=actuated, engine="auto" if is_robot_file(target) else "symbolic")
    arm = build(request)
    model, act = arm.model, choose_io(request, arm).actuated
    eq = find_equilibria(model, IO(act, []))
    if fmt == "json":
        from armrank.reports.canonical import dumps

        click.echo(dumps({
            "schema": "armrank.equilibria/1", "arm": model.name, "n": model.n, "actuated": [j + 1 for j in act],
            "count": eq.count, "isolated": eq.isolated, "listed": len(eq.points), "message": eq.message,
            "held": eq.held, "family_dim": eq.family_dim,
            "points": [{"index": k, "q": [float(x) for x in p.q], "label": p.label,
                        "exact": None if p.exact is None else [x.text for x in p.exact]} for k, p in enumerate(eq.points)],
        }), nl=False)
        return
    click.echo(terminal(f"{model.name}: {eq.message}"))
    if eq.points:
        click.echo("")
        click.echo(f"{'K':>3}  {'label':<24}  q")
        for k, p in enumerate(eq.points):
            coords = [x.text for x in p.exact] if p.exact is not None else [f"{x:.6g}" for x in p.q]
            click.echo(f"{k:>3}  {terminal(p.label):<24}  [" + ", ".join(coords) + "]")


@cli.command()
@click.argument("target")
@click.option("--n", "n", type=click.IntRange(min=None), default=None, help="number of links, for presets that take it")
@click.option("--at", "at", default="origin", show_default=True,
              help="operating point: origin | equilibrium:K | q=v1,... | equilibria (every isolated equilibrium)")
@click.option("--sensors", "sensors", default="q", show_default=True, help="candidate sensors: q | dq | ee | all")
@click.option("--actuated", default=None, help="motors for the sensor search, 1-based (default: the arm's own, else all)")
@click.option("--set", "sets", multiple=True, help="override one spec field or parameter, path=value (repeatable)")
@click.option("--format", "fmt", type=click.Choice(["table", "json"]), default="table", show_default=True)
@guarded
def placement(target, n, at, sensors, actuated, sets, fmt) -> None:
    """Which motors and which sensors suffice for TARGET: every motor set and sensor set, each technique's
    verdict, the reference's distance to uncontrollability / unobservability; the minimal sets first."""
    _check_n(n)
    from armrank.core.analysis.placement import placement as find

    p = find(target, at, sensors, n=n, sets=sets, actuated=actuated)
    if fmt == "json":
        from armrank.reports.canonical import dumps
        from armrank.reports.placement import placement_dict

        click.echo(dumps(placement_dict(p)), nl=False)
        return
    from armrank.reports.placement import render_placement

    render_placement(p, console())


@cli.command()
@click.argument("old", type=click.Path(dir_okay=False))
@click.argument("new", type=click.Path(dir_okay=False))
@click.option("--rtol", type=TOLERANCE, default=1e-9, show_default=True, help="relative tolerance for numbers")
@click.option("--atol", type=TOLERANCE, default=1e-12, show_default=True, help="absolute tolerance for numbers")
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


def _flush_stdout() -> None:
    """stdout flushed before the exit, so a full disk or a closed pipe is told as such (not 'Exception ignored')."""
    try:
        if sys.stdout is not None:
            sys.stdout.flush()
    except OSError as e:
        _stdout_error(e)


def _writable_dir(path: str) -> bool:
    """Whether ``path`` is (or can be made) a directory this process writes in."""
    try:
        os.makedirs(path, exist_ok=True)
    except OSError:
        return False
    return os.path.isdir(path) and os.access(path, os.W_OK | os.X_OK)


def matplotlib_config_dir() -> None:
    """Give matplotlib a private configuration and cache directory when its own (``$XDG_CONFIG_HOME``,
    ``$XDG_CACHE_HOME``, ``~/.config``, ``~/.cache``) cannot be written (a read-only HOME, an XDG variable naming a
    file): matplotlib would otherwise print two warnings on stderr at every report of an exit-0 run.  The directory
    is removed at exit; ``MPLCONFIGDIR`` set by the user is left alone."""
    if os.environ.get("MPLCONFIGDIR"):
        return
    home = os.path.expanduser("~")
    wanted = [os.path.join(os.environ.get("XDG_CONFIG_HOME") or os.path.join(home, ".config"), "matplotlib"),
              os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.join(home, ".cache"), "matplotlib")]
    if all(_writable_dir(d) for d in wanted):
        return
    import atexit
    import shutil
    import tempfile

    private = tempfile.mkdtemp(prefix="armrank-matplotlib-")
    os.environ["MPLCONFIGDIR"] = private  # the sweep's workers inherit it
    atexit.register(shutil.rmtree, private, True)


def main() -> None:
    threads.one_blas_thread()  # before numpy loads: small dense problems run on one BLAS thread (cli/threads.py)
    signals.install()
    _check_stdio()
    matplotlib_config_dir()
    try:
        rv = cli.main(prog_name="armrank", standalone_mode=False)
        _flush_stdout()
        sys.exit(rv if isinstance(rv, int) else 0)
    except click.ClickException as e:  # a usage error: one line, as every refusal (click's own takes three)
        hint = f" (see '{e.ctx.command_path} --help')" if isinstance(e, click.UsageError) and e.ctx is not None else ""
        click.echo(f"armrank: error: {terminal(e.format_message())}{hint}", err=True)
        sys.exit(e.exit_code)
    except click.exceptions.Abort as e:
        if isinstance(e.__cause__, KeyboardInterrupt):
            _stopped(e.__cause__)
        click.echo("armrank: aborted", err=True)
        sys.exit(1)
    except KeyboardInterrupt as e:
        _stopped(e)
    except SystemExit as e:
        if type(sys.stdout).__name__.endswith("PacifyFlushWrapper") and e.code == 1:  # click's own answer to EPIPE
            os._exit(int(Exit.PIPE_CLOSED))
        _flush_stdout()
        raise
    except OSError as e:  # a command without @guarded (presets, --help) writing to a failed stdout
        if _stdout_failed(e):
            _stdout_error(e)
        raise
    finally:
        # The command is done and its files are closed.  At exit the interpreter's last garbage collections
        # would walk every object still alive (sympy's caches and expressions: 0.1 s of a 0.7 s analyze);
        # frozen, they are freed by reference counting as modules are torn down, and cycles among them go
        # with the process.  atexit handlers still run.
        gc.freeze()


if __name__ == "__main__":
    main()
