"""The Textual app: ``armrank`` with no command (and ``make tui``) opens it.

Screens: the preset list (first), the results of one arm, the arm editor; modal help, path
prompt, operating point and inputs/outputs.  Keyboard first: every action has a key in the
footer and an entry in the command palette (ctrl+p); ctrl+q quits from anywhere with status 0.
The screens post :mod:`armrank.tui.messages` (open, analyse, export) and the App acts on them.
"""

from __future__ import annotations

import io
import os
import sys
from collections.abc import Callable, Iterable
from typing import Any

from rich.console import Console
from textual.app import SystemCommand
from textual.binding import Binding
from textual.message_pump import MessagePump
from textual.notifications import SeverityLevel
from textual.screen import Screen

from armrank.core.analysis.pipeline import Request
from armrank.tui import messages
from armrank.tui.editor_arm import EditorArm
from armrank.tui.key_order import OrderedKeysApp
from armrank.tui.messages import Writer

INTERNAL_ERROR = 3  # the exit status of an internal error, as the command line's
UNHANDLED = 1  # Textual's return code after an exception no handler caught (the App itself exits with 0 or 3)


class ArmrankApp(OrderedKeysApp[int]):
    CSS_PATH = "app.tcss"
    TITLE = "armrank"
    SUB_TITLE = "controllability and observability of robotic arms"
    ENABLE_COMMAND_PALETTE = True
    BINDINGS = [
        Binding("ctrl+q", "quit", "Quit", priority=True),
        Binding("f1", "help", "Help", show=False),
    ]

    def __init__(self, *, first: str | None = None, export_dir: str | None = None, show_timings: bool = True,
                 target: str | None = None, base: str | None = None, tip: str | None = None, **kw: Any) -> None:
        super().__init__(**kw)
        self.show_timings = show_timings  # off in snapshot tests: timings vary
        self.first = first  # open this preset at start (tests, `armrank` scripts)
        self.target = (target, base, tip) if target else None  # open this file at start (`armrank tui robot.urdf`)
        self.export_dir = export_dir or os.getcwd()
        self.last_latency_ms = 0.0  # the last analysis's, as its results screen reported it (AnalysisFinished)
        self.last_export: str | None = None
        self.reports: dict[str, str] = {}  # arm name -> the last report exported of it (the next dialog offers its name)
        self.last_export_stages: list[str] = []  # what the last export dialog showed, in order
        self.last_path: str | None = None  # the file last opened: the Open dialog starts from it

    def notify(self, message: str, *, title: str = "", severity: SeverityLevel = "information", timeout: float | None = None,
               markup: bool = True) -> None:
        """Every notification is text, never markup: its messages carry names and file contents (issue 24)."""
        super().notify(message, title=title, severity=severity, timeout=timeout, markup=False)

    def on_mount(self) -> None:
        from armrank.tui.screens.presets import PresetScreen

        self.push_screen(PresetScreen())
        if self.first:
            self.open_preset(self.first)
        elif self.target:
            self.open_target(*self.target)

    # ---- navigation ----------------------------------------------------------------------------
    def open_preset(self, name: str, n: int | None = None) -> None:
        from armrank.core.arms.presets import all_presets

        p = {p.name: p for p in all_presets()}.get(name)
        if p is None:
            self.notify(f"no preset named {name!r}", severity="error")
            return
        self.open_results(Request(name, n=n if n is not None else p.default_n))

    def open_target(self, path: str, base: str | None = None, tip: str | None = None) -> None:
        """Open a robot file (URDF or MJCF, chain ``base -> tip``) or a TOML spec file; errors are notifications."""
        path = os.path.expanduser(path.strip())
        problem = target_problem(path)
        if problem:
            self.notify(problem, severity="error")
            return
        self.last_path = path
        if path.lower().endswith(".toml") and self._fix_in_editor(path):
            return
        self.open_results(Request(path, base=base, tip=tip))

    def _fix_in_editor(self, path: str) -> bool:
        """A TOML spec the spec's validator refuses: its planar arm opens in the editor, the message in its status
        line (not an empty results screen whose keys all answer "no analysis yet"); True when it did, or when the
        file cannot be read at all (then the message alone)."""
        import tomllib

        from armrank.core.arms.spec import load_spec
        from armrank.core.errors import InputError

        try:
            load_spec(path)
            return False
        except InputError as e:
            problem = str(e)
        try:
            with open(path, "rb") as f:
                raw = tomllib.load(f)
            if raw.get("kind", "planar") != "planar":
                raise InputError("kind", "only planar arms open in the editor")
            arm = EditorArm.from_dict(raw)
        except (OSError, ValueError, TypeError, KeyError):  # tomllib's and InputError are ValueErrors
            self.notify(f"{problem}; fix the file and open it again", title="not opened", severity="error", timeout=10)
            return True
        from armrank.tui.editor_arm import stated
        from armrank.tui.screens.editor import EditorScreen

        # the derived fields the file leaves out (a link's com, inertia) follow its mass and length, as the spec
        # computes them: a mass fixed here gives the inertia the fixed file would
        self.push_screen(EditorScreen(arm, problem=f"{problem}: fix it here, then f5 analyses and ctrl+s saves",
                                      given=stated(raw), path=path))
        self.notify(f"{problem}; opened in the editor to fix it", title="the file is not valid", severity="error", timeout=10)
        return True

    def open_results(self, request: Request, params_to: MessagePump | None = None) -> None:
        from armrank.tui.screens.results import ResultsScreen

        self.push_screen(ResultsScreen(request, params_to=params_to, show_timings=self.show_timings))

    def action_open_file(self) -> None:
        from armrank.tui.screens.modals import PathPrompt

        def done(path: str | None) -> None:
            if path:
                self.open_target(path)

        def check(path: str) -> str | None:  # a missing file keeps the dialog open, with the message
            return target_problem(os.path.expanduser(path.strip()))

        self.push_screen(PathPrompt("Open a robot file", self.last_path or os.path.join(self.export_dir, ""),
                                    "a URDF (.urdf), MJCF (.xml) or an armrank spec (.toml)", accept=check), done)

    def open_editor(self, spec: EditorArm | None = None) -> None:
        from armrank.tui.screens.editor import EditorScreen

        self.push_screen(EditorScreen(spec))

    # ---- what the screens ask for (armrank.tui.messages) and tell ------------------------------
    def on_open_preset(self, message: messages.OpenPreset) -> None:
        self.open_preset(message.name, message.n)

    def on_open_editor(self, message: messages.OpenEditor) -> None:
        self.open_editor(message.spec)

    def on_open_results(self, message: messages.OpenResults) -> None:
        self.open_results(message.request, message.params_to)

    def on_export_report(self, message: messages.ExportReport) -> None:
        self.export(message.analyses, message.default_name, message.suffix)

    def on_export_file(self, message: messages.ExportFile) -> None:
        self.export_to(os.path.join(self.export_dir, message.file_name), message.title, message.hint, message.write)

    def on_results_screen_analysis_finished(self, message: Any) -> None:
        """Every finished analysis (a superseded run's is stopped on its screen): its latency."""
        self.last_latency_ms = message.latency_ms

    async def action_quit(self) -> None:
        """Quit with status 0, asking first when the editor holds an arm with unsaved changes (the
        dialog escape asks in the editor); ctrl+q again on that dialog quits."""
        from armrank.tui.screens.editor import EditorScreen
        from armrank.tui.screens.modals import ConfirmScreen

        if isinstance(self.screen, ConfirmScreen) and self.screen.id == "confirm-quit":
            self.exit()
            return
        if not any(isinstance(s, EditorScreen) and s.unsaved for s in self.screen_stack):
            self.exit()
            return

        def done(leave: bool | None) -> None:
            if leave:
                self.exit()

        self.push_screen(ConfirmScreen("Quit armrank?", "The arm in the editor has changes that are not saved "
                                       "(ctrl+s in the editor saves it as TOML).", "Quit", "Stay", id="confirm-quit"), done)

    def action_help(self) -> None:
        from armrank.tui.screens.modals import HelpScreen

        if not isinstance(self.screen, HelpScreen):
            self.push_screen(HelpScreen())

    # ---- export --------------------------------------------------------------------------------
    def export(self, analyses: list[Any], default_name: str = "armrank", suffix: str | None = None) -> None:
        """Ask for a path (ending in ``suffix``, else the last report's), then write the report through the report
        engine (the export dialog's worker)."""
        from armrank.tui.session import export, path_problem, report_formats

        fmts = report_formats()
        last = os.path.splitext(self.last_export or "")[1].lower()
        if suffix not in fmts:
            suffix = last if last in fmts else fmts[min(1, len(fmts) - 1)]  # the format of the last report exported
        stem = os.path.splitext(self.reports[default_name])[0] if default_name in self.reports else \
            os.path.join(self.export_dir, default_name)

        def write(path: str, progress, cancel) -> str:
            out = export(analyses, path, progress=progress, cancel=cancel)
            self.reports[default_name] = out
            return out

        self.export_to(stem + suffix, "Export the analysis to", "the format comes from the suffix: " + " ".join(fmts), write,
                       check=lambda path: path_problem(path, fmts))

    def export_to(self, default: str, title: str, hint: str, write: Writer,
                  check: Callable[[str], str | None] | None = None) -> None:
        """A path prompt, then :class:`~armrank.tui.screens.modals.ExportScreen` running ``write(path, progress,
        cancel)`` (which returns the path written); ``last_export`` is that path.  A path ``check`` refuses (by
        default one whose folder is missing or read-only) keeps the prompt open with the message, as Save does."""
        from armrank.tui.screens.modals import ExportScreen, PathPrompt
        from armrank.tui.session import path_problem

        def asked(path: str | None) -> None:
            if not path or not path.strip():
                return
            name = os.path.basename(path.strip()) or path
            dialog = ExportScreen(name, lambda progress, cancel: write(path, progress, cancel))

            def written(out: str | None) -> None:
                self.last_export_stages = dialog.stages
                if out:
                    self.last_export = out
                    self.export_dir = os.path.dirname(os.path.abspath(out))  # the next dialog starts there

            self.push_screen(dialog, written)

        self.push_screen(PathPrompt(title, default, hint, accept=check or path_problem), asked)

    # ---- command palette -----------------------------------------------------------------------
    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        yield from super().get_system_commands(screen)
        from armrank.core.arms.presets import all_presets

        for p in all_presets():
            yield SystemCommand(f"Analyse {p.name}", p.description, lambda name=p.name: self.open_preset(name))
        yield SystemCommand("Build an arm", "open the arm editor (links, joints, motors, sensors, TOML)", self.open_editor)
        yield SystemCommand("Open a file", "a URDF robot or a TOML spec", self.action_open_file)
        yield SystemCommand("Help", "keys and screens", self.action_help)
        from armrank.tui.screens.results import ResultsScreen

        if isinstance(screen, ResultsScreen):
            from armrank.reports.render import REPORTERS

            names = " / ".join(f"{r.name} ({r.suffix})" for r in REPORTERS)  # every format the report engine registers
            yield SystemCommand("Export the analysis", f"{names}: the format from the path's suffix", screen.action_export)
            for r in REPORTERS:  # one entry a format, so "markdown" or "latex" finds its own
                yield SystemCommand(f"Export as {r.name} ({r.suffix})", "the export dialog with a path ending in " + r.suffix,
                                    lambda s=r.suffix: screen.action_export(s))
            yield SystemCommand("Sweep", "a coordinate or parameter over a range (or a map over two), a margin plotted",
                                screen.action_sweep)
            yield SystemCommand("Which motors?", "every motor set and sensor set at this point, the minimal ones first",
                                screen.action_placement)
            yield SystemCommand("Operating point", "origin, a typed configuration, or an equilibrium", screen.action_oppoint)
            yield SystemCommand("Actuated joints and sensed outputs", "which joints have a motor, what is measured", screen.action_io)
            yield SystemCommand("More digits", "show one more significant digit", lambda: self.call_later(screen.action_digits, 1))
            yield SystemCommand("Fewer digits", "show one fewer significant digit", lambda: self.call_later(screen.action_digits, -1))


def target_problem(path: str) -> str | None:
    """Why ``path`` cannot be opened as an arm (not a file, not a robot file or spec), or None."""
    from armrank.core.arms.targets import is_robot_file

    if not os.path.isfile(path):
        return f"arm file {path!r} not found (allowed: a .urdf, .xml (MJCF) or .toml file)"
    if not is_robot_file(path) and not path.lower().endswith(".toml"):
        return f"arm file {os.path.basename(path)!r} is neither a robot file nor a TOML spec (allowed: .urdf, .xml, .toml)"
    return None


def internal_error(text: str) -> str:
    """The one line an internal error prints, from Textual's report of the exception (its last lines say
    ``TYPE: message``, after the traceback's frames)."""
    lines = [ln.strip() for ln in text.strip().splitlines()]
    last_frame = max((k for k, ln in enumerate(lines) if ln.startswith(("╰", "+-", "└"))), default=-1)
    what = " ".join(ln for ln in lines[last_frame + 1:] if ln) or "unknown error"
    return f"armrank: internal error: {what} (run with ARMRANK_DEBUG=1 for the traceback)"


def run_app(target: str | None = None, base: str | None = None, tip: str | None = None, *, preset: str | None = None) -> int:
    """Run the terminal UI (opening the file ``target`` or the preset ``preset`` when given); the exit status (0 on ctrl+q).

    An exception no screen caught ends the app (Textual's return code 1): without ``ARMRANK_DEBUG`` its
    traceback, which Textual prints on the App's ``error_console``, is kept off the terminal and one line
    names the error; with it, the traceback shows.  Either way the status is 3."""
    app = ArmrankApp(target=target, base=base, tip=tip, first=preset)
    debug = bool(os.environ.get("ARMRANK_DEBUG"))
    report = io.StringIO()
    if not debug:
        app.error_console = Console(file=report, width=200, color_system=None, markup=False, highlight=False)
    app.run()
    code = app.return_code
    if code == UNHANDLED:
        if not debug:
            print(internal_error(report.getvalue()), file=sys.stderr)
        return INTERNAL_ERROR
    return int(code or 0)
