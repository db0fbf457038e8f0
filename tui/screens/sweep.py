"""The sweep view: one joint coordinate or parameter over a range, a margin plotted against it.

The sweep is :func:`armrank.core.sweep.run.run_sweep` on the arm of the results screen (same model,
parameters, inputs, outputs and operating point), run in a thread worker with a progress bar that posts :class:`SweepScreen.SweepFinished` or
:class:`SweepScreen.SweepFailed`;
*escape* stops it and keeps the points already done (the core's interrupt path).  An under-actuated
arm is evaluated only on its equilibria, as on the command line.
"""

from __future__ import annotations

import math

import numpy as np
from rich.text import Text
from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.message import Message
from textual.screen import Screen
from textual.widgets import Button, Footer, Header, Input, Label, ProgressBar, Select, Static
from textual.worker import get_current_worker

from armrank.core.linear.info import REFERENCE_ID
from armrank.core.model.params import by_link
from armrank.core.sweep.grid import SweepResult
from armrank.core.sweep.margins import metric_name
from armrank.tui.fields import describe
from armrank.tui.messages import ExportFile
from armrank.tui.widgets.heatmap import heatmap
from armrank.tui.widgets.lineplot import block_plot
from armrank.tui.widgets.number_input import NumberInput

MAX_TUI_POINTS = 2001
OVER2_EXAMPLE = "q2=-pi:pi:31"  # the map's example: with the default 61 points, 61 x 31 = 1891 <= MAX_TUI_POINTS
METRICS = [(metric_name(k), k) for k in ("ctrb_pbh", "obsv_pbh", "lel_sigma_min", "ctrb_staircase", "obsv_staircase")]
TECHNIQUE = REFERENCE_ID


class SweepScreen(Screen):
    class SweepFinished(Message):
        """The sweep of run ``generation`` is done, or stopped with the points done (posted by the worker thread)."""

        def __init__(self, generation: int, result: SweepResult, metric: str) -> None:
            super().__init__()
            self.generation, self.result, self.metric = generation, result, metric

    class SweepFailed(Message):
        def __init__(self, generation: int, error: Exception) -> None:
            super().__init__()
            self.generation, self.error = generation, error

    DEFAULT_CSS = """
    SweepScreen #sweep-over2 { width: 16; }
    SweepScreen #sweep-over2-label { width: auto; padding: 0 1; color: $text-muted; }
    """
    BINDINGS = [
        Binding("escape", "back", "Back"),
        Binding("ctrl+r,f5", "run", "Run sweep"),
        Binding("ctrl+s", "export", "Export"),
        Binding("question_mark,f1", "app.help", "Help"),  # the fields are NumberInputs: ? is never typed
    ]

    def __init__(self, model, actuated: list[int], sensed: list[str], at: str, request, **kw):
        super().__init__(**kw)
        self.model, self.actuated, self.sensed, self.at = model, list(actuated), list(sensed), at
        self.request = request  # the arm as the command line builds it (its target is recorded in the exported grid)
        self.overs: list[str] = []  # the axes of the last run, as --over texts
        self.command: str | None = None  # the armrank sweep command of the grid shown
        self.result: SweepResult | None = None
        self.running = False
        self.stop = False  # escape while running: the worker stops at its next chunk, keeping what is done
        self.generation = 0

    def compose(self) -> ComposeResult:
        m = self.model
        names = [f"q{i + 1}" for i in range(m.n)] + by_link(m.param_values())  # the parameters link by link, as in the Parameters tab
        metrics = [(t, k) for t, k in METRICS if k != "lel_sigma_min" or m.ee is not None]
        passive = [j + 1 for j in range(m.n) if j not in self.actuated]
        yield Header(icon="◆")
        yield Static(Text.assemble((f"Sweep {m.name}", "bold"), f" at {self.at}; actuated {', '.join(str(j + 1) for j in self.actuated) or 'none'}, "
                                   f"sensed {', '.join(self.sensed) or 'none'}; exact linearization (reference)"
                                   + (f"; passive joint(s) {', '.join(map(str, passive))}: only equilibria are evaluated" if passive else "")),
                     id="sweep-intro")
        with Horizontal(id="sweep-form"):
            with Vertical(classes="sweep-field"):
                yield Label("swept")
                yield Select([(n, n) for n in names], value=names[0], allow_blank=False, id="sweep-axis", compact=True)
            with Vertical(classes="sweep-field"):
                yield Label("from")
                yield NumberInput("-pi", id="sweep-from")
            with Vertical(classes="sweep-field"):
                yield Label("to")
                yield NumberInput("pi", id="sweep-to")
            with Vertical(classes="sweep-field"):
                yield Label("points")
                yield NumberInput("61", id="sweep-count")
            with Vertical(classes="sweep-field sweep-metric"):
                yield Label("plotted")
                yield Select(metrics, value=metrics[0][1], allow_blank=False, id="sweep-metric", compact=True)
        with Horizontal(id="sweep-run-row"):
            yield Button("Run", id="sweep-run", variant="primary", compact=True)
            yield Label("map over", id="sweep-over2-label")
            yield Input("", placeholder=OVER2_EXAMPLE, id="sweep-over2", compact=True)
            yield Button("Export", id="sweep-export", compact=True)
            # what the footer does not say, short enough for 80 columns beside the map field (ctrl+r, ctrl+s and ? are there)
            yield Label("enter or f5 runs; escape stops", id="sweep-run-hint")
        yield Label("", id="sweep-error", classes="error", markup=False)
        with Horizontal(id="sweep-progress-row"):
            yield ProgressBar(total=1, show_eta=False, id="sweep-progress")
            yield Label("", id="sweep-status", markup=False)
        with VerticalScroll(id="sweep-body"):
            yield Static("", id="sweep-plot")
            yield Static("", id="sweep-summary")
        yield Footer()

    def on_mount(self) -> None:
        self.title = "armrank"
        self.sub_title = f"sweep of {self.model.name}"
        self.query_one("#sweep-progress-row").display = False
        self.query_one("#sweep-from", Input).focus()

    # ---- running ------------------------------------------------------------------------------
    def over_text(self) -> str:
        axis = self.query_one("#sweep-axis", Select).value
        a, b, c = (self.query_one(f"#sweep-{k}", Input).value.strip() for k in ("from", "to", "count"))
        return f"{axis}={a}:{b}:{c}"

    @on(Button.Pressed, "#sweep-run")
    @on(Input.Submitted)
    def action_run(self) -> None:
        from armrank.core.errors import InputError
        from armrank.core.sweep.grid import parse_over

        err = self.query_one("#sweep-error", Label)
        overs = [self.over_text()] + ([o] if (o := self.query_one("#sweep-over2", Input).value.strip()) else [])
        try:
            axis = parse_over(overs[0], self.model)
            counts = [len(axis.values)]
            if len(overs) == 2:
                try:
                    counts.append(len(parse_over(overs[1], self.model).values))
                except InputError as e:
                    raise e.renamed("and over") from None
            total = math.prod(counts)
            if total > MAX_TUI_POINTS:
                per = math.isqrt(MAX_TUI_POINTS)
                raise InputError("points", " x ".join(map(str, counts)) + f" = {total} points",
                                 f"1..{MAX_TUI_POINTS} here" + (f": fewer per axis, e.g. {per} x {per}" if len(counts) == 2 else "")
                                 + "; the command line takes more")
        except InputError as e:
            err.update(describe(e))
            return
        err.update("")
        self.overs = overs  # what the exported grid's command line repeats
        self.generation += 1
        self.running, self.stop = True, False
        row = self.query_one("#sweep-progress-row")
        row.display = True
        self.query_one("#sweep-progress", ProgressBar).update(total=total, progress=0)
        self.query_one("#sweep-status", Label).update("sweeping…  (escape stops and keeps what is done)")
        chunk = max(1, min(25, total // 40))  # about 40 progress updates
        self._sweep(self.generation, overs, str(self.query_one("#sweep-metric", Select).value), chunk)

    @work(thread=True, exclusive=True, group="sweep")
    def _sweep(self, gen: int, over: list[str], key: str, chunk: int) -> None:
        from armrank.core.sweep.run import run_sweep

        worker = get_current_worker()

        def progress(done: int, total: int) -> None:
            if worker.is_cancelled or gen != self.generation or self.stop:
                raise KeyboardInterrupt  # run_sweep stops and returns the points done (interrupted = True)
            self.app.call_from_thread(self._progress, gen, done, total)

        opts = self.options()
        try:
            request = self.request.with_choice(actuated=tuple(self.actuated), sensed=tuple(self.sensed), at=self.at)
            res = run_sweep(request, over, opts, model=self.model, progress=progress, chunk=chunk)
        except Exception as e:  # noqa: BLE001 - every error becomes a message on the screen
            self.post_message(self.SweepFailed(gen, e))
            return
        self.post_message(self.SweepFinished(gen, res, key))

    def options(self):
        from armrank.core.sweep.grid import SweepOptions

        return SweepOptions(techniques=(TECHNIQUE,))

    def _progress(self, gen: int, done: int, total: int) -> None:
        if gen == self.generation and self.running:
            self.query_one("#sweep-progress", ProgressBar).update(total=total, progress=done)

    def on_sweep_screen_sweep_failed(self, message: SweepScreen.SweepFailed) -> None:
        if message.generation != self.generation:
            return
        self.running = False
        self.query_one("#sweep-progress-row").display = False
        self.query_one("#sweep-error", Label).update(f"sweep failed: {message.error}")

    def on_sweep_screen_sweep_finished(self, message: SweepScreen.SweepFinished) -> None:
        if message.generation != self.generation:
            return
        self.running = False
        self.result = message.result
        self.query_one("#sweep-progress-row").display = False
        self.show(message.metric)

    # ---- showing ------------------------------------------------------------------------------
    def show(self, key: str | None = None) -> None:
        from armrank.reports.sweep import REL_TOL, TITLES, lost_rank, title_of

        res = self.result
        if res is None:
            return
        key = key or str(self.query_one("#sweep-metric", Select).value)
        tech = None if key == "lel_sigma_min" else TECHNIQUE
        y = res.grid(key, tech)
        x = res.axes[0].values
        width = max(20, (self.query_one("#sweep-plot", Static).size.width or 70) - 10)
        self.plotted = (key, y)
        label = TITLES.get(key, metric_name(key)) + (f" — {title_of(tech)}" if tech else "") + f", vs {res.axes[0].name} (log scale)"
        if len(res.axes) == 2:  # a map: axis 1 across, axis 0 upwards
            tol2 = REL_TOL * max(1.0, float(np.nanmax(y))) if np.isfinite(y).any() else 0.0
            label = label.replace(f"vs {res.axes[0].name}", f"over {res.axes[1].name} (across) and {res.axes[0].name} (up)")
            self.query_one("#sweep-plot", Static).update(heatmap(res.axes[1].values, x, y, tol2, width=width, height=12, label=label,
                                                                 color=not self.app.no_color, x_name=res.axes[1].name, y_name=res.axes[0].name))
        else:
            self.query_one("#sweep-plot", Static).update(block_plot(x, y, width=width, height=10, label=label))
        s = Text()
        s.append(f"{res.done} of {len(res.points)} points computed" + ("  (stopped: the rest is not computed)" if res.interrupted else "") + "\n",
                 style="bold yellow" if res.interrupted else "")
        eq = res.grid("equilibrium")
        if np.isfinite(eq).any() and np.nansum(eq) < np.isfinite(eq).sum():
            s.append(f"{int(np.isfinite(eq).sum() - np.nansum(eq))} point(s) are not equilibria: no verdicts ("
                     f"{'blank cells' if len(res.axes) == 2 else 'blank columns'})\n", style="yellow")
        if np.isfinite(y).any():
            k = np.unravel_index(int(np.nanargmin(y)), y.shape)
            tol = REL_TOL * max(1.0, float(np.nanmax(y)))
            where = ", ".join(f"{a.name} = {a.values[i]:.4g}" for a, i in zip(res.axes, k, strict=True))
            s.append(f"smallest {key} = {float(y[k]):.4g} at {where}; largest {float(np.nanmax(y)):.4g}\n")
            s.append(f"below {tol:.0e} (rank lost): {lost_rank(res, y, tol)}\n", style="bold red" if (y < tol).any() else "green")
        for n in res.notes:
            s.append("• " + n + "\n", style="dim")
        if res.request is not None and res.request.target is not None:
            from armrank.tui.session import sweep_command

            self.command = sweep_command(res.request, self.overs, res.options, f"{self.model.name}-sweep.json")
            s.append("the same grid from the command line (ctrl+s writes these bytes):\n  " + self.command + "\n", style="dim")
        self.query_one("#sweep-summary", Static).update(s)

    @on(Select.Changed, "#sweep-metric")
    def _metric_changed(self, event: Select.Changed) -> None:
        if self.result is not None and not self.running:
            self.show(str(event.value))

    @on(Button.Pressed, "#sweep-export")
    def action_export(self) -> None:
        """The grid (.json, the bytes of ``armrank sweep -o``) or the report (.html, .pdf) through the export dialog."""
        from armrank.tui.session import SWEEP_FORMATS, export_sweep

        if self.result is None or self.running:
            self.query_one("#sweep-error", Label).update("nothing to export yet: run the sweep first" if self.result is None
                                                         else "the sweep is running: export it when it is done (escape stops it)")
            return
        res, margin = self.result, "staircase" if str(self.query_one("#sweep-metric", Select).value).endswith("staircase") else "pbh"
        hint = ".json: the grid (as armrank sweep -o); .html, .pdf: its report (as --report). Formats: " + " ".join(SWEEP_FORMATS)
        self.post_message(ExportFile(f"{self.model.name}-sweep.json", "Export the sweep to", hint,
                                     lambda path, progress, cancel: export_sweep(res, path, margin, progress=progress, cancel=cancel)))

    def action_back(self) -> None:
        if self.running:
            self.stop = True  # the worker stops after its current chunk; what is done is shown
            self.query_one("#sweep-status", Label).update("stopping…")
            return
        self.app.pop_screen()
