"""The results screen: the techniques side by side, rank tests, audit, the symbolic model, parameters.

Derivation and analysis run in a thread worker, which posts :class:`ResultsScreen.AnalysisFinished` or
:class:`ResultsScreen.AnalysisFailed`; the analysis shown, the digits, the latency and the busy flag are the
screen's reactive state.  A thread cannot be killed, so *cancel* discards the result of the run in flight
(the screen says so) and leaves the screen usable at once.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any, ClassVar

from rich.text import Text
from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.message import Message
from textual.message_pump import MessagePump
from textual.reactive import var
from textual.screen import Screen
from textual.widgets import DataTable, Footer, Header, Input, Label, ProgressBar, Static, TabbedContent, TabPane, Tabs
from textual.worker import get_current_worker

from armrank.core.analysis.analyze import Analysis
from armrank.core.analysis.pipeline import Arm, Cancelled, Request, Run, label, run, with_params
from armrank.core.model.params import by_link
from armrank.core.operating.point import Origin
from armrank.reports.terminal import DEFAULT_DIGITS, MAX_DIGITS, MIN_DIGITS, fmt, vector_text
from armrank.tui.fields import describe
from armrank.tui.messages import ExportReport
from armrank.tui.session import check_param
from armrank.tui.widgets.armpane import WIDE, ArmPane
from armrank.tui.widgets.key_scroll import KeyScroll, step
from armrank.tui.widgets.model_text import SCROLL_KEYS, model_parts
from armrank.tui.widgets.number_input import ParamInput
from armrank.tui.widgets.verdicts import TechniqueColumn, all_warnings, cards_per_row, fill_summary, headline, order, rank_text, short, why_text

TABS = ("summary", "techniques", "ranks", "audit", "model", "params")


class SummaryScroll(VerticalScroll):
    """The summary pane: up/down scroll it, left/right (ctrl+pageup / ctrl+pagedown a page) scroll its
    comparison table's technique columns sideways, the row names and the reference column staying (a table
    wider than the screen: the pendubot at q=pi/2,0 at 80 columns); home goes back to the headline."""

    def _table(self) -> DataTable:
        return self.query_one("#summary-table", DataTable)

    def action_scroll_left(self) -> None:
        step(self._table(), dx=-1)

    def action_scroll_right(self) -> None:
        step(self._table(), dx=1)

    def action_scroll_up(self) -> None:
        step(self, dy=-1)

    def action_scroll_down(self) -> None:
        step(self, dy=1)

    def action_page_left(self) -> None:
        t = self._table()
        step(t, dx=-t.scrollable_content_region.width)

    def action_page_right(self) -> None:
        t = self._table()
        step(t, dx=t.scrollable_content_region.width)

    def action_page_up(self) -> None:
        step(self, dy=-self.scrollable_content_region.height)

    def action_page_down(self) -> None:
        step(self, dy=self.scrollable_content_region.height)

    def to_top(self) -> None:
        """Back to the headline and the table's first columns (a new analysis is read from its verdict)."""
        self.scroll_home(animate=False)
        self._table().scroll_to(x=0, animate=False)


class ResultsScreen(Screen):
    class AnalysisFinished(Message):
        """A run's analysis is in (posted by the worker thread); ``generation`` says which run it was."""

        def __init__(self, generation: int, run: Run, latency_ms: float) -> None:
            super().__init__()
            self.generation, self.run, self.latency_ms = generation, run, latency_ms

    class AnalysisFailed(Message):
        """A run ended in an error (an ``InputError``, a ``ComputationError`` or any other)."""

        def __init__(self, generation: int, error: Exception) -> None:
            super().__init__()
            self.generation, self.error = generation, error

    class ParamsEdited(Message):
        """An accepted Parameters-tab edit: every parameter edited so far, by name."""

        def __init__(self, params: dict[str, float]) -> None:
            super().__init__()
            self.params = params

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("escape", "back", "Back"),
        Binding("o", "oppoint", "Point"),
        Binding("i", "io", "I/O"),
        Binding("e", "export", "Export"),
        Binding("s", "sweep", "Sweep"),
        Binding("m", "placement", "Which motors?"),
        Binding("n", "links", "Links n", show=False),
        Binding("plus,equals_sign", "digits(1)", "+digits", show=False),
        Binding("minus", "digits(-1)", "-digits", show=False),
        Binding("r", "rerun", "Re-run", show=False),
        Binding("question_mark,f1", "app.help", "Help"),
        *(Binding(str(k + 1), f"tab('{t}')", t, show=False, priority=True) for k, t in enumerate(TABS)),
        # from the tab bar (the first focus stop), the paging keys scroll the pane in view (they did nothing there)
        *(Binding(key, f"pane('{what}')", show=False) for key, what in
          (("up", "scroll_up"), ("down", "scroll_down"), ("pageup", "page_up"), ("pagedown", "page_down"),
           ("home", "scroll_home"), ("end", "scroll_end"))),
    ]

    analysis: var[Analysis | None] = var(None, init=False, always_update=True)  # the analysis shown (watch_analysis shows it)
    digits = var(DEFAULT_DIGITS, init=False)  # significant digits of the matrices and vectors shown
    latency_ms = var(0.0, init=False)  # how long the last run took, start to result
    running = var(False, init=False)  # a run is in flight: the progress row shows

    def __init__(self, request: Request, arm: Arm | None = None, params_to: MessagePump | None = None, show_timings: bool = True,
                 **kw: Any) -> None:
        super().__init__(**kw)
        self.request = request
        self.first = request  # as opened: leaving with other choices asks first
        self.first_io: tuple[tuple[int, ...], tuple[str, ...]] | None = None  # its motors and sensors, as analysed
        self.show_timings = show_timings  # the latency in the context line (off in snapshot tests: timings vary)
        # hears every accepted Parameters-tab edit (a ParamsEdited message): the editor that opened this screen
        # carries them back to its arm; a preset or a file has none, and its edits stay on this screen
        self.params_to = params_to
        self.arm = arm  # the built model (derived once), reused for every re-analysis
        self.generation = 0
        self.last: Run | None = None
        self.param_names: list[str] = []
        self._t_start = 0.0

    # ---- layout -------------------------------------------------------------------------------
    def compose(self) -> ComposeResult:
        yield Header(icon="◆")
        yield Static("", id="context")
        with Horizontal(id="progress-row"):
            yield ProgressBar(total=4, show_eta=False, show_percentage=False, id="progress")
            yield Label("", id="status", markup=False)
        with TabbedContent(id="tabs", initial="summary"):
            # one focus stop per thing on the screen, in screen order: a pane that only scrolls is a stop
            # (its keys scroll it, focus tints it); a pane of widgets leaves the stops to them
            with TabPane("Summary", id="summary"), Horizontal(id="summary-row"):
                with SummaryScroll(id="summary-scroll", classes="scroll-stop"):
                    yield Static("", id="headline")  # the verdict in one line
                    yield DataTable(id="summary-table", cursor_type="none", zebra_stripes=True)
                    yield Static("", id="warnings")
                    yield Static("", id="why")  # below the warnings, which stay on an 80x24 screen
                    yield ArmPane(id="summary-arm-below", classes="below")
                yield ArmPane(id="summary-arm", classes="beside")
            with TabPane("Techniques", id="techniques"):
                yield VerticalScroll(id="columns", can_focus=False)
            with TabPane("Rank tests", id="ranks"):
                yield KeyScroll(Static("", id="ranks-text"), id="ranks-scroll", classes="scroll-stop")
            with TabPane("Audit", id="audit"):
                yield Static("", id="audit-intro")
                yield DataTable(id="audit-table", cursor_type="row")
            with TabPane("Model W V X", id="model"):
                # the heading and notes wrap to the screen; the matrices are never wrapped: the pane scrolls them
                yield KeyScroll(Static("", id="model-head", classes="pane-prose"), Static("", id="model-text"),
                                Static("", id="model-notes", classes="pane-prose"), id="model-scroll", classes="scroll-stop")
            with TabPane("Parameters", id="params"):
                yield VerticalScroll(Static("", id="params-intro"), Vertical(id="params-form"), id="params-scroll", can_focus=False)
        yield Footer(show_command_palette=False)  # every key fits 80 columns; ctrl+p still opens the palette (help)

    def on_mount(self) -> None:
        self.query_one("#progress-row").display = False
        self.query_one("#summary-table", DataTable).can_focus = False  # no cursor: the pane around it scrolls
        self.title = "armrank"
        self.sub_title = label(self.request)
        self.start()

    # ---- running ------------------------------------------------------------------------------
    def start(self) -> None:
        """(Re-)analyse the request in a worker; a run already in flight is superseded."""
        self.generation += 1
        self.running = True
        self.query_one("#progress", ProgressBar).update(progress=0)
        self._status("starting…")
        self._t_start = time.perf_counter()
        self._work(self.generation, self.request, self.arm)

    @work(thread=True, exclusive=True, group="analysis")
    def _work(self, gen: int, req: Request, arm: Arm | None) -> None:
        worker = get_current_worker()

        def progress(step: int, total: int, text: str) -> None:
            if not worker.is_cancelled:
                self.app.call_from_thread(self._progress, gen, step, text)

        try:
            out = run(req, arm=arm, progress=progress, cancelled=lambda: worker.is_cancelled)
        except Cancelled:
            return
        except Exception as e:  # noqa: BLE001 - every error becomes a message on the screen
            self.post_message(self.AnalysisFailed(gen, e))
            return
        if not worker.is_cancelled:
            self.post_message(self.AnalysisFinished(gen, out, (time.perf_counter() - self._t_start) * 1000))

    def _progress(self, gen: int, step: int, text: str) -> None:
        if gen == self.generation and self.running:
            self.query_one("#progress", ProgressBar).update(progress=step)
            self._status("finishing" if text == "done" else text + "…  (escape cancels)")

    def on_results_screen_analysis_finished(self, message: ResultsScreen.AnalysisFinished) -> None:
        if message.generation != self.generation:
            message.stop()  # a cancelled or superseded run: its result is discarded, and nobody else hears of it
            return
        self.arm = message.run.arm
        self.last = message.run
        if self.first_io is None:  # the request as opened left them to the arm: what it chose is the first choice
            io = message.run.analysis.io
            self.first_io = (tuple(io.actuated), tuple(io.sensed))
        self.latency_ms = message.latency_ms
        self.analysis = message.run.analysis  # shown by watch_analysis, which then clears the busy flag

    async def watch_analysis(self) -> None:
        await self.show()
        self.query_one("#summary-scroll", SummaryScroll).to_top()  # a new analysis reads from its headline
        self.running = False

    async def watch_digits(self) -> None:
        await self.show()

    def validate_digits(self, digits: int) -> int:
        return max(MIN_DIGITS, min(MAX_DIGITS, digits))

    def watch_running(self, running: bool) -> None:
        self.query_one("#progress-row").display = running

    def on_results_screen_analysis_failed(self, message: ResultsScreen.AnalysisFailed) -> None:
        if message.generation != self.generation:
            message.stop()
            return
        from armrank.core.errors import ComputationError, InputError

        e = message.error
        self.running = False
        msg = describe(e) if isinstance(e, InputError) else f"computation failed: {e}" if isinstance(e, ComputationError) \
            else f"{type(e).__name__}: {e}"
        self.app.notify(msg, title="analysis failed", severity="error", timeout=8)
        self.query_one("#context", Static).update(Text("analysis failed: " + msg, style="bold red"))

    def _status(self, text: str) -> None:
        self.query_one("#status", Label).update(text)

    def action_back(self) -> None:
        """Escape: in a Parameters field, leave the field (its text back to the value in force); else cancel a
        running analysis; else back, asking first when this screen's choices would be lost."""
        if isinstance(self.focused, Input) and self.focused.has_class("param-input"):
            self._revert(self.focused)
            self.set_focus(self.query_one("#tabs", TabbedContent).query_one(Tabs))
            return
        if self.running:
            self.generation += 1  # the worker's result will not be shown
            self.running = False
            self.workers.cancel_group(self, "analysis")
            self.app.notify("analysis cancelled; the computation in flight finishes in the background and its result is discarded",
                            title="cancelled", timeout=4)
            if self.analysis is None:
                self.app.pop_screen()
            return
        lost = self.lost_choices()
        if not lost:
            self.app.pop_screen()
            return
        from armrank.tui.screens.modals import ConfirmScreen

        def done(leave: bool | None) -> None:
            if leave:
                self.app.pop_screen()

        self.app.push_screen(ConfirmScreen("Leave the results?", f"{lost} changed here will be lost.", "Leave", "Stay"), done)

    def lost_choices(self) -> str:
        """What leaving would lose: the choices changed on this screen that nothing keeps (the editor that
        opened it keeps the parameter edits), as the user reads them; empty when nothing."""
        r, f = self.request, self.first
        lost = []
        if r.params != f.params and self.params_to is None:
            lost.append("the parameters")
        if r.at != f.at:
            lost.append("the operating point")
        if (r.actuated, r.sensed) not in ((f.actuated, f.sensed), self.first_io):  # chosen back as opened: nothing lost
            lost.append("the motors and sensors")
        return (", ".join(lost[:-1]) + " and " + lost[-1] if len(lost) > 1 else "".join(lost)).capitalize()

    def action_rerun(self) -> None:
        self.start()

    # ---- showing ------------------------------------------------------------------------------
    async def show(self) -> None:
        a = self.analysis
        if a is None:
            return
        m, p = a.model, a.point
        act = ", ".join(str(j + 1) for j in a.io.actuated) or "none"
        ctx = Text()
        ctx.append(f"{m.name}", style="bold")
        ctx.append(f" [{m.kind}] {'-'.join(m.joint_types)}   actuated {act}   sensed {', '.join(a.io.sensed) or 'none'}\n")
        ctx.append(f"at {p.label}: u0 = {vector_text(p.u, self.digits)}  ")
        ctx.append("free equilibrium (u0 = 0)" if p.free_equilibrium else "held by u0" if p.equilibrium
                   else "NOT an equilibrium", style="" if p.equilibrium else "bold yellow")
        if self.last is not None and self.show_timings:
            ctx.append(f"   ({self.latency_ms:.0f} ms)", style="dim")
        self.query_one("#context", Static).update(ctx)
        self.sub_title = f"{m.name} at {p.label}"
        self.query_one("#headline", Static).update(headline(a))
        fill_summary(self.query_one("#summary-table", DataTable), a)
        self.query_one("#why", Static).update(why_text(a))
        for pane in self.query(ArmPane):
            pane.show_analysis(a)
        self._place_arm()
        ws = all_warnings(a)
        wt = Text()
        from armrank.core.analysis.analyze import nonlinear_summary

        nl = nonlinear_summary(a)
        if nl:
            wt.append("nonlinear tests\n", style="bold")
            for name, text, ok in nl:
                wt.append(f"• {name}: ")
                wt.append(text + "\n", style="" if ok is None else "green" if ok else "red")
        if ws:
            wt.append(f"warnings ({len(ws)})\n", style="bold yellow")
            for w in ws:
                wt.append("• " + w + "\n")
        self.query_one("#warnings", Static).update(wt)
        self._show_columns(a)
        rt = Text()
        rt.append(SCROLL_KEYS + "\n\n", style="dim")  # C0 and O0 are drawn whole: a wide one (more joints, digits) scrolls
        for tid in order(a):
            rt.append_text(rank_text(a, tid, self.digits))
        self.query_one("#ranks-text", Static).update(rt)
        self._show_audit(a)
        head, body, notes = model_parts(a, self.digits)
        self.query_one("#model-head", Static).update(head)
        self.query_one("#model-text", Static).update(body)
        self.query_one("#model-notes", Static).update(notes)
        await self._show_params(a)

    def _show_columns(self, a) -> None:
        box = self.query_one("#columns", VerticalScroll)
        have = {c.tid for c in box.query(TechniqueColumn)}
        if have != set(order(a)):
            box.remove_children()
            box.mount_all([TechniqueColumn(tid) for tid in order(a)])
            self.call_after_refresh(self._fill_columns)
        else:
            self._fill_columns()

    def _fill_columns(self) -> None:
        if self.analysis is None:
            return
        for col in self.query(TechniqueColumn):
            col.show(self.analysis, self.digits)
        self._layout_columns()

    def _layout_columns(self) -> None:
        """Share the width between the cards; stack them when their matrices would not fit side by side."""
        box = self.query_one("#columns", VerticalScroll)
        cols = list(self.query(TechniqueColumn))
        width = box.size.width or self.app.size.width
        box.styles.grid_size_columns = cards_per_row(width, [c.matrix_width for c in cols])

    def on_resize(self) -> None:
        self._place_arm()
        if self.analysis is not None:
            self._layout_columns()

    def _place_arm(self) -> None:
        """The drawing beside the summary on a wide screen, below the table on a narrow one."""
        wide = self.app.size.width >= WIDE
        self.query_one("#summary-arm", ArmPane).display = wide
        self.query_one("#summary-arm-below", ArmPane).display = not wide

    def _show_audit(self, a) -> None:
        table = self.query_one("#audit-table", DataTable)
        table.clear(columns=True)
        intro = self.query_one("#audit-intro", Static)
        if not a.audit:
            intro.update("No printed values to compare: the audit covers the paper's presets (scara, two-link).")
            table.display = False
            return
        table.display = True
        bad = sum(1 for r in a.audit if not r.matches)
        intro.update(Text(f"printed in the paper vs computed: {len(a.audit) - bad} of {len(a.audit)} match",
                          style="bold" if not bad else "bold yellow"))
        table.add_columns("eq.", "technique", "matrix", "max|diff|", "match", "note")
        for r in a.audit:
            table.add_row(r.equation, short(r.technique), r.matrix,
                          "—" if r.max_abs_diff is None else fmt(r.max_abs_diff, 3),
                          Text("yes", style="green") if r.matches else Text("NO", style="bold red"), r.note)

    async def _show_params(self, a) -> None:
        """One row per parameter, link by link (m1, l1, lc1, I1, b1, m2, ..., g last): the order of a spec."""
        form = self.query_one("#params-form", Vertical)
        m = a.model
        where = ("and goes back to the editor's arm" if self.params_to is not None else
                 "and holds on this screen (its sweep, its export), not in the preset or file")
        self.query_one("#params-intro", Static).update(
            f"A value typed, then enter or leaving the field, is analysed (nothing derived again) {where}.  "
            "Tab or up/down moves; escape reverts.")
        values = {s.name: v for s, v in m.params.items()}
        names = by_link(values)
        if form.children and self.param_names != names:
            await form.remove_children()
        if form.children:
            for k, name in enumerate(names):
                for inp in form.query(f"#param-{k}").results(Input):
                    if inp.value != f"{values[name]:g}" and not inp.has_focus:
                        inp.value = f"{values[name]:g}"
            return
        rows = []
        self.param_names = names
        for k, name in enumerate(names):
            rows.append(Horizontal(Label(name, classes="param-name", markup=False),
                                   ParamInput(f"{values[name]:g}", id=f"param-{k}", classes="param-input", compact=True),
                                   Label(m.param_info.get(name, ""), classes="param-desc", markup=False),
                                   Label("", id=f"param-err-{k}", classes="error param-err", markup=False), classes="param-row"))
        form.mount_all(rows)

    # ---- actions ------------------------------------------------------------------------------
    @on(Input.Changed, ".param-input")
    def _param_changed(self, event: Input.Changed) -> None:
        from armrank.core.errors import InputError

        k = int((event.input.id or "").removeprefix("param-"))
        name = self.param_names[k]
        try:
            check_param(name, event.value, self._param_values(), strict=self._strict())
            self._note(k, "")
            event.input.remove_class("-bad")
        except InputError as e:
            self._note(k, describe(e))
            event.input.add_class("-bad")
            return
        if self._pending(event.input):
            self._note(k, "not applied yet: enter or leaving the field analyses it, escape reverts")

    def _note(self, k: int, text: str) -> None:
        """The note of parameter row ``k`` (an error, "not applied yet"; "" none), in place of its description, wrapped
        (beside it the description was squeezed to a few letters a line, and the note cut at 80 columns)."""
        err = self.query_one(f"#param-err-{k}", Label)
        err.update(text)
        err.set_class(bool(text), "-shown")
        if err.parent is not None:
            err.parent.set_class(bool(text), "-noted")

    def _pending(self, inp: Input) -> bool:
        """The field's text differs from the value in force (typed, not applied)."""
        name = self.param_names[int((inp.id or "").removeprefix("param-"))]
        return inp.value.strip() != f"{self._param_values().get(name, float('nan')):g}"

    def _revert(self, inp: Input) -> None:
        name = self.param_names[int((inp.id or "").removeprefix("param-"))]
        inp.value = f"{self._param_values()[name]:g}"
        inp.remove_class("-bad")
        self._note(int((inp.id or "").removeprefix("param-")), "")

    @on(Input.Submitted, ".param-input")
    def _param_submitted(self, event: Input.Submitted) -> None:
        self._apply(event.input, quiet=False)

    @on(Input.Blurred, ".param-input")
    def _param_blurred(self, event: Input.Blurred) -> None:
        """A value typed and left (Tab, up/down, a click) is applied as enter applies it; a bad one stays red."""
        if self._pending(event.input):
            self._apply(event.input, quiet=True)

    def _apply(self, inp: Input, quiet: bool) -> bool:
        """Analyse with the field's value; False (and the field left marked) when it is not valid."""
        from armrank.core.errors import InputError

        name = self.param_names[int((inp.id or "").removeprefix("param-"))]
        try:
            v = check_param(name, inp.value, self._param_values(), strict=self._strict())
        except InputError as e:
            if not quiet:
                self.app.notify(describe(e), severity="error", title="not applied")
            return False
        self.request = self.request.with_params({**dict(self.request.params), name: v})
        self._note(int((inp.id or "").removeprefix("param-")), "")
        if self.params_to is not None:
            self.params_to.post_message(self.ParamsEdited(dict(self.request.params)))
        self.start()
        return True

    def pending_params(self) -> list[str]:
        """The parameters whose field shows a value that is not the one analysed."""
        return [self.param_names[int((w.id or "").removeprefix("param-"))]
                for w in self.query(".param-input").results(Input) if self._pending(w)]

    def _strict(self) -> bool:
        """The paper's printed models take positive parameters only (the rule --set applies to them)."""
        return self.analysis is not None and self.analysis.model.kind == "verbatim"

    def _param_values(self) -> dict[str, float]:
        """The parameter values in force (the analysed model's, with the edits applied)."""
        base = {s.name: v for s, v in self.analysis.model.params.items()} if self.analysis is not None else {}
        return {**base, **dict(self.request.params)}

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """The tab keys ``1``..``6`` are priority bindings, so they work wherever focus is; in an input
        (the Parameters tab) a digit is typed instead."""
        return not (action == "tab" and isinstance(self.focused, Input))

    def action_pane(self, what: str) -> None:
        """A paging key heard by the screen (the tab bar has focus: a pane's own stop takes its keys itself) scrolls
        the scrolling pane of the tab in view, as if it had focus."""
        tabs = self.query_one("#tabs", TabbedContent)
        pane = next(iter(tabs.query(f"TabPane#{tabs.active} .scroll-stop")), None)
        if pane is not None:
            getattr(pane, f"action_{what}")()

    def action_tab(self, tab: str) -> None:
        tabs = self.query_one("#tabs", TabbedContent)
        # focus inside the pane being left would pull TabbedContent back to it: put focus on the tab row first
        self.set_focus(tabs.query_one(Tabs))
        tabs.active = tab

    def action_digits(self, d: int) -> None:
        self.digits += d  # clamped by validate_digits; watch_digits shows the analysis again
        self.app.notify(f"{self.digits} significant digits", timeout=1.5)

    def _shown(self) -> tuple[Analysis, Arm] | None:
        """The analysis on the screen and the arm it was built from; None (and a warning) before there is one."""
        if self.analysis is None or self.arm is None:
            self.app.notify("no analysis yet", severity="warning")
            return None
        pending = self.pending_params()
        if pending:  # never export, sweep or compare an analysis that is not what the fields show
            self.app.notify(f"{', '.join(pending)}: typed but not applied; enter applies (and analyses), escape reverts",
                            severity="warning", title="not applied")
            return None
        if self.running:
            self.app.notify("the analysis of the values shown is still running", severity="warning")
            return None
        return self.analysis, self.arm

    def action_oppoint(self) -> None:
        if (shown := self._shown()) is None:
            return
        from armrank.tui.screens.modals import OperatingPointScreen

        a, _ = shown

        def done(at: str | None) -> None:
            if at:
                self.request = self.request.with_choice(at=at)
                self.start()

        self.app.push_screen(OperatingPointScreen(a.model, list(a.io.actuated), list(a.io.sensed), str(self.request.at)), done)

    def action_io(self) -> None:
        if (shown := self._shown()) is None:
            return
        from armrank.tui.screens.modals import IOScreen

        a, _ = shown

        def done(res: tuple[list[int], list[str]] | None) -> None:
            if res is not None:
                actuated, sensed = res
                self.request = replace(self.request, actuated=tuple(actuated), sensed=tuple(sensed))
                self.start()

        self.app.push_screen(IOScreen(a.model, list(a.io.actuated), list(a.io.sensed)), done)

    def action_links(self) -> None:
        """Change the number of links of a preset that takes it (re-derives the model)."""
        from armrank.core.arms.presets import MAX_N, all_presets
        from armrank.tui.screens.modals import PathPrompt

        p = {p.name: p for p in all_presets()}.get(self.request.target or "")
        if p is None or not p.takes_n:
            self.app.notify("this arm has a fixed number of links" + ("; add or remove links in the editor" if self.request.spec is not None else ""),
                            severity="warning")
            return

        def done(text: str | None) -> None:
            if text is None:
                return
            from armrank.core.arms.presets import check_n
            from armrank.core.errors import InputError

            try:
                n = int(text.strip())
            except ValueError:
                self.app.notify(f"n: {text.strip()!r} is not a whole number (allowed: 1..{MAX_N})", severity="error")
                return
            try:
                check_n(n, p)
            except InputError as e:  # an InputError is also a ValueError: checked on its own
                self.app.notify(describe(e), severity="error")
                return
            self.request = replace(self.request, n=n, params=(), at=Origin(), actuated=None, sensed=None)
            self.arm = None
            self.start()

        self.app.push_screen(PathPrompt(f"Number of links of {p.name} (1..{MAX_N})", str(self.request.n or p.default_n)), done)

    def action_export(self, suffix: str | None = None) -> None:
        """The export dialog (a path ending in ``suffix`` when given, else in the last report's)."""
        if (shown := self._shown()) is None:
            return
        self.post_message(ExportReport([shown[0]], shown[0].model.name, suffix))

    def action_sweep(self) -> None:
        """A coordinate or parameter over a range, a margin plotted against it (the sweep view)."""
        if (shown := self._shown()) is None:
            return
        from armrank.tui.screens.sweep import SweepScreen
        from armrank.tui.session import sweep_request

        a, arm = shown
        model = with_params(arm.model, dict(self.request.params))
        self.app.push_screen(SweepScreen(model, list(a.io.actuated), list(a.io.sensed), str(self.request.at),
                                         request=sweep_request(self.request, model)))

    def action_placement(self) -> None:
        """Every motor set and sensor set at this point, the minimal ones first (the "Which motors?" view)."""
        if (shown := self._shown()) is None:
            return
        from armrank.tui.screens.placement import PlacementScreen

        a, arm = shown
        self.app.push_screen(PlacementScreen(self.request, arm, str(self.request.at), list(a.io.actuated)))
