"""Modal screens: help, a path prompt (export / save / load), an export in progress, the operating point,
inputs and outputs."""

from __future__ import annotations

from collections.abc import Callable

from textual import events, on, work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Button, Input, Label, OptionList, ProgressBar, SelectionList, Static
from textual.widgets.option_list import Option

from armrank.tui.fields import describe
from armrank.tui.widgets.checklist import CheckList

HELP = """\
[b]armrank[/b] — controllability and observability of robotic arms: the
techniques of Rubio et al. (IEEE Access 2022) beside an exact reference.

[b]Everywhere[/b]
  ctrl+q         quit (exit status 0); asks first when the arm in the
                 editor has unsaved changes
  ctrl+p         command palette
  ? / f1         this help
  escape         back, or cancel a running analysis

[b]Arms[/b] (first screen)
  up / down      choose a preset
  enter          open and analyse it
  n              build an arm in the editor
  o              open a URDF or TOML file

[b]Results[/b]
  1 .. 6         tabs: summary, techniques, rank tests, audit, model,
                 parameters (in a Parameters field digits type: escape
                 leaves the field, then 1 .. 6 work)
  o              operating point: origin, q=..., an equilibrium (listed
                 from 0, as --at equilibrium:K counts; joints from 1);
                 it opens on the current point, Apply names its choice
  i              actuated joints and measured outputs
  e              export a report (.json .html .pdf .tex .md .mat)
  s              sweep a coordinate or parameter over a range
  m              which motors? every motor set and sensor set,
                 the minimal ones first
  + / -          more / fewer significant digits
  r              analyse again
  n              number of links (presets that take it, e.g. hao)
  tab, arrows    tab into the pane below the tabs, then the arrows
                 scroll it: the summary's technique columns (the
                 reference stays), the Model and Rank tests matrices;
                 ctrl+pageup / ctrl+pagedown a page sideways
  Parameters tab: type a value, then enter or leave the field (Tab,
  up/down) to analyse again without deriving the model again; a value
  not applied yet is marked and never exported; escape reverts it.

[b]Sweep[/b]
  ctrl+r / f5    run (enter in a field runs too)
  escape         stop (keeps what is done), then back
  ctrl+s         export: the grid (.json, as armrank sweep -o) or its
                 report (.html .pdf, as --report)

[b]Which motors?[/b]
  a              at this point / at every isolated equilibrium
  c              sensor candidates: q, dq, ee, all
  escape         stop (between two sets), then back

[b]Editor[/b]
  a / x          add / remove a link
  [ / ]          move the link up / down (also ctrl+up / ctrl+down)
  t / m          rotational or prismatic joint / motor on or off
  f5             analyse          ctrl+s / ctrl+o   save / load TOML
  Every value is checked as you type; inertia and centre of mass
  follow mass and length until you type them yourself.
"""


class HelpScreen(ModalScreen[None]):
    BINDINGS = [Binding("escape,q,question_mark,f1", "dismiss", "Close")]

    def compose(self) -> ComposeResult:
        with VerticalScroll(id="help-box", classes="modal-box"):
            yield Static(HELP, id="help-text")
            yield Button("Close", id="help-close")

    @on(Button.Pressed, "#help-close")
    def _close(self) -> None:
        self.dismiss(None)

    def action_dismiss(self) -> None:  # type: ignore[override]
        self.dismiss(None)


class ConfirmScreen(ModalScreen[bool]):
    """A yes/no question; dismisses with True for ``yes`` (enter or y), False for ``no`` (escape or n)."""

    BINDINGS = [Binding("escape,n", "answer(False)", "No"), Binding("y", "answer(True)", "Yes")]

    def __init__(self, title: str, text: str, yes: str = "Yes", no: str = "No", **kw):
        super().__init__(**kw)
        self.title_text, self.text, self.yes, self.no = title, text, yes, no

    def compose(self) -> ComposeResult:
        with Vertical(classes="modal-box"):
            yield Label(self.title_text, classes="modal-title")
            yield Label(self.text, classes="hint", markup=False)
            with Horizontal(classes="buttons"):
                yield Button(self.no, id="confirm-no")
                yield Button(self.yes, id="confirm-yes", variant="warning")

    def on_mount(self) -> None:
        self.query_one("#confirm-no", Button).focus()  # the safe answer is the default

    @on(Button.Pressed)
    def _pressed(self, event: Button.Pressed) -> None:
        self.dismiss(event.button.id == "confirm-yes")

    def action_answer(self, yes: bool) -> None:
        self.dismiss(yes)


class PathPrompt(ModalScreen[str | None]):
    """Ask for a file path; dismisses with the path, or None on escape.

    ``accept(path)``, when given, acts on the path (opens, reads or writes the file) and returns what went wrong,
    or None: on a problem the dialog stays open with the message under the path, to correct it."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, title: str, default: str, hint: str = "", accept: Callable[[str], str | None] | None = None, **kw):
        super().__init__(**kw)
        self.title_text, self.default, self.hint, self.accept = title, default, hint, accept

    def compose(self) -> ComposeResult:
        with Vertical(id="path-box", classes="modal-box"):
            yield Label(self.title_text, classes="modal-title")
            yield Input(self.default, id="path-input", placeholder="path/to/file")
            if self.hint:
                yield Label(self.hint, classes="hint", markup=False)
            yield Label("", id="path-error", classes="error", markup=False)
            with Horizontal(classes="buttons"):
                yield Button("OK", id="path-ok", variant="primary")
                yield Button("Cancel", id="path-cancel")

    def on_mount(self) -> None:
        self.query_one("#path-error", Label).display = False
        self.query_one(Input).focus()

    @on(Input.Submitted, "#path-input")
    @on(Button.Pressed, "#path-ok")
    def _ok(self) -> None:
        path = self.query_one("#path-input", Input).value
        if self.accept is not None and path.strip():
            problem = self.accept(path)
            if problem:
                err = self.query_one("#path-error", Label)
                err.update(problem)
                err.display = True
                self.query_one("#path-input", Input).focus()
                return
        self.dismiss(path)

    @on(Input.Changed, "#path-input")
    def _typed(self) -> None:
        self.query_one("#path-error", Label).display = False  # the message was about the path before this edit

    @on(Button.Pressed, "#path-cancel")
    def action_cancel(self) -> None:
        self.dismiss(None)


class ExportScreen(ModalScreen[str | None]):
    """A report being written, its stage shown, and a Cancel (also escape): dismisses with the path
    written, or None when the export failed or was cancelled (a notification says which).

    ``job(progress, cancel)`` writes the file in a thread worker; ``cancel`` is a
    :class:`~armrank.reports.files.Cancellation`: once it is cancelled nothing is renamed into place, so
    the file as it was before stays.  A stage that cannot be interrupted (WeasyPrint's layout) runs
    on in the background and its result is dropped; the dialog closes at once."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, name: str, job, **kw):
        super().__init__(**kw)
        from armrank.reports.files import Cancellation

        self.name_text, self.job = name, job
        self.cancellation = Cancellation()
        self.stages: list[str] = []

    def compose(self) -> ComposeResult:
        with Vertical(id="export-box", classes="modal-box"):
            yield Label(f"Exporting {self.name_text}", classes="modal-title", markup=False)
            with Horizontal(id="export-row"):
                yield ProgressBar(total=None, show_eta=False, show_percentage=False, id="export-progress")
                yield Label("starting…", id="export-stage", markup=False)
            yield Label("escape or Cancel stops it: the file is not written and any file of that name is kept as it was.",
                        classes="hint", markup=False)
            with Horizontal(classes="buttons"):
                yield Button("Cancel", id="export-cancel", variant="warning")

    def on_mount(self) -> None:
        self.query_one("#export-cancel", Button).focus()
        self._run()

    @work(thread=True, exclusive=True, group="export")
    def _run(self) -> None:
        from armrank.core.errors import Cancelled, InputError

        def stage(text: str) -> None:
            self.app.call_from_thread(self._stage, text)

        try:
            out = self.job(stage, self.cancellation)
        except Cancelled:
            return  # the dialog said so when escape was pressed
        except InputError as e:
            self.app.call_from_thread(self._done, None, describe(e))
            return
        except Exception as e:  # noqa: BLE001 - a notification, never a traceback
            self.app.call_from_thread(self._done, None, f"{type(e).__name__}: {e}")
            return
        self.app.call_from_thread(self._done, out, None)

    def _stage(self, text: str) -> None:
        self.stages.append(text)
        if self.is_attached and not self.cancellation.requested:
            self.query_one("#export-stage", Label).update(text + "…")

    def _done(self, out: str | None, error: str | None) -> None:
        if self.cancellation.requested:
            return
        if error is not None:
            self.app.notify(error, title="export failed", severity="error", timeout=8)
        else:
            self.app.notify(f"wrote {out}", title="exported", timeout=6)
        self.dismiss(out)

    @on(Button.Pressed, "#export-cancel")
    def action_cancel(self) -> None:
        if not self.cancellation.cancel():
            return  # the file has landed: the worker is closing the dialog with "wrote ..."
        self.app.notify(f"export cancelled: {self.name_text} was not written (a file of that name is kept as it was)",
                        title="cancelled", timeout=6)
        self.dismiss(None)


APPLY_ROOM = 24  # characters of the operating point the Apply button names (the button is as wide in app.tcss)


def q_grammar(n: int) -> str:
    """How a configuration of ``n`` joints is typed (the command line's words: core/operating/point.py)."""
    from armrank.core.operating.point import q_pattern

    return q_pattern(max(n, 1))


class OperatingPointScreen(ModalScreen[str | None]):
    """Origin, a typed configuration, or an enumerated equilibrium; dismisses with the ``--at`` text.

    It opens on the current point (``current``, the ``--at`` text analysed): its entry highlighted in the list
    (origin, or an equilibrium once they are found) and its coordinates in the field, where focus starts for a
    typed point.  Enter on a list entry applies it, enter in the field applies what is typed; the Apply button
    names what it applies, the entry or the text last moved to.  An empty field is refused with a message
    rather than read as the origin: the origin is one entry above, and a field emptied to retype it is not a
    request to analyse anything."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, model, actuated: list[int], sensed: list[str], current: str, **kw):
        super().__init__(**kw)
        self.model, self.actuated, self.sensed, self.current = model, actuated, sensed, current
        self.n = model.n if model is not None else 0
        typed = current.startswith("q=")
        self.choice = "typed" if typed else current  # what Apply applies: an entry's --at text, or "typed"
        self.edited = False  # the user has typed in the field

    def compose(self) -> ComposeResult:
        typed = self.current.startswith("q=")
        with Vertical(id="op-box", classes="modal-box"):
            yield Label("Operating point", classes="modal-title")
            with VerticalScroll(id="op-body", can_focus=False):
                yield OptionList(Option("origin  (q = 0)", id="origin"), id="op-list")
                yield Label("finding equilibria…", id="op-eq-status", classes="hint", markup=False)
                yield Label(f"or type a configuration, {q_grammar(self.n)} (numbers or pi expressions, {self.n} values):",
                            classes="hint", markup=False)
                yield Input(self.current if typed else "q=" + ",".join(["0"] * self.n), id="op-input",
                                   placeholder=q_grammar(self.n))
            yield Label("", id="op-error", classes="error", markup=False)
            yield Label("enter applies the highlighted entry or the typed point · escape cancels", classes="hint", markup=False)
            with Horizontal(classes="buttons"):
                yield Button("Apply", id="op-apply", variant="primary", compact=True)
                yield Button("Cancel", id="op-cancel", compact=True)

    def on_mount(self) -> None:
        self.query_one("#op-error", Label).display = False
        self.set_focus(self.query_one("#op-input" if self.choice == "typed" else "#op-list"))  # where the current point is
        self._place(0 if self.current == "origin" else None)
        self._show_choice()
        self._find()

    def _place(self, index: int | None) -> None:
        """Highlight entry ``index`` of the list (None: none)."""
        self.query_one("#op-list", OptionList).highlighted = index

    @work(thread=True, exclusive=True, group="equilibria")
    def _find(self) -> None:
        from armrank.tui.session import equilibria

        try:
            eqs = equilibria(self.model, self.actuated, self.sensed)
            q = self._current_q() if self.current.startswith("equilibrium:") else None
            self.app.call_from_thread(self._show_equilibria, eqs.points, eqs.message, q)
        except Exception as e:  # noqa: BLE001 - shown, never raised to the screen
            self.app.call_from_thread(self._show_equilibria, [], f"equilibria: {type(e).__name__}: {e}", None)

    def _current_q(self) -> str | None:
        """The coordinates of the current equilibrium, as they would be typed (``q=pi,0``); None if not listed."""
        from armrank.core.model.io import IO
        from armrank.core.operating.equilibria import find_equilibria
        from armrank.core.operating.point import exact_hint

        k = int(self.current.removeprefix("equilibrium:"))
        points = find_equilibria(self.model, IO(list(self.actuated), list(self.sensed))).points
        return exact_hint(points[k].q) if 0 <= k < len(points) else None

    def _show_equilibria(self, points, message: str, q: str | None) -> None:
        ol = self.query_one("#op-list", OptionList)
        for label, at in points:
            ol.add_option(Option(label, id=at))
        self.query_one("#op-eq-status", Label).update(message or f"{len(points)} equilibria found")
        ats = [at for _, at in points]
        if self.current in ats:
            self._place(ats.index(self.current) + 1)
            inp = self.query_one("#op-input", Input)
            if q is not None and not self.edited:  # the user has not typed there: show where the point is
                inp.value = q
        self._show_choice()

    def _show_choice(self) -> None:
        """The Apply button names what it applies."""
        what = self.query_one("#op-input", Input).value.strip() or "(nothing typed)" if self.choice == "typed" else self.choice
        self.query_one("#op-apply", Button).label = f"Apply {what if len(what) <= APPLY_ROOM else what[:APPLY_ROOM - 1] + '…'}"

    def on_descendant_focus(self, event: events.DescendantFocus) -> None:
        """Apply applies the list's highlighted entry when the list had focus last, else the typed point."""
        if event.widget.id == "op-list":
            ol = self.query_one("#op-list", OptionList)
            if ol.highlighted is not None and (opt := ol.get_option_at_index(ol.highlighted)).id:
                self.choice = opt.id
        elif event.widget.id == "op-input":
            self.choice = "typed"
        self._show_choice()

    @on(OptionList.OptionHighlighted, "#op-list")
    def _highlighted(self, event: OptionList.OptionHighlighted) -> None:
        """An entry highlighted while the list has focus (not one the list highlights as it is filled)."""
        if self.focused is event.option_list and event.option.id:
            self.choice = event.option.id
            self._show_choice()

    @on(Input.Changed, "#op-input")
    def _edited(self) -> None:
        if self.focused is self.query_one("#op-input", Input):
            self.edited = True
            self.query_one("#op-error", Label).display = False
        self._show_choice()

    @on(OptionList.OptionSelected, "#op-list")
    def _picked(self, event: OptionList.OptionSelected) -> None:
        self.dismiss(event.option.id)

    @on(Input.Submitted, "#op-input")
    def _typed(self) -> None:
        self.choice = "typed"
        self._apply_typed()

    @on(Button.Pressed, "#op-apply")
    def _apply(self) -> None:
        if self.choice == "typed":
            self._apply_typed()
        else:
            self.dismiss(self.choice)

    def _apply_typed(self) -> None:
        """The typed configuration, checked against the arm; a problem is shown under the field."""
        text = self.query_one("#op-input", Input).value.strip()
        if text.removeprefix("q=").strip() == "":
            self._error(f"operating point: nothing typed (allowed: {q_grammar(self.n)} with numbers or pi expressions, "
                        "or origin or an equilibrium from the list)")
            return
        if not text.startswith("q="):
            text = "q=" + text
        problem = self._check(text)
        if problem:
            self._error(problem)
            return
        self.dismiss(text)

    def _check(self, text: str) -> str | None:
        """What is wrong with the configuration ``text`` on this arm, in the dialog's words, or None."""
        from armrank.core.errors import InputError
        from armrank.core.model.io import IO
        from armrank.core.operating.point import Configuration, parse_at, parse_point

        try:
            at = parse_point(text)
            if isinstance(at, Configuration) and len(at.q) != self.n:
                return (f"operating point: {len(at.q)} values typed, the arm has {self.n} joints "
                        f"(allowed: {q_grammar(self.n)} with numbers or pi expressions)")
            parse_at(at, self.model, IO(self.actuated, self.sensed))
        except InputError as e:
            return describe(e)
        except Exception as e:  # noqa: BLE001
            return f"{type(e).__name__}: {e}"
        return None

    def _error(self, text: str) -> None:
        err = self.query_one("#op-error", Label)
        err.update(text)
        err.display = True
        self.query_one("#op-input", Input).focus()

    @on(Button.Pressed, "#op-cancel")
    def action_cancel(self) -> None:
        self.dismiss(None)


class IOScreen(ModalScreen[tuple[list[int], list[str]] | None]):
    """Which joints have a motor and what is measured."""

    BINDINGS = [Binding("escape", "cancel", "Cancel"), Binding("ctrl+s", "apply", "Apply")]

    def __init__(self, model, actuated: list[int], sensed: list[str], **kw):
        super().__init__(**kw)
        self.model, self.actuated, self.sensed = model, actuated, sensed

    def compose(self) -> ComposeResult:
        n = self.model.n
        from armrank.core.model.io import sensed_outputs

        outs = sensed_outputs(n, ee=self.model.ee is not None)
        labels = self.model.joint_labels or [f"joint {i + 1}" for i in range(n)]
        with Vertical(id="io-box", classes="modal-box"):
            yield Label("Actuated joints and measured outputs (space toggles, ctrl+s applies)", classes="modal-title")
            with Horizontal(id="io-lists"):
                yield CheckList[int](*[(f"{i + 1} {self.model.joint_types[i]} {labels[i]}", i, i in self.actuated) for i in range(n)],
                                         id="io-actuated")
                yield CheckList[str](*[(o, o, o in self.sensed) for o in outs], id="io-sensed")
            with Horizontal(classes="buttons"):
                yield Button("Apply", id="io-ok", variant="primary")
                yield Button("Cancel", id="io-cancel")

    def on_mount(self) -> None:
        self.query_one("#io-actuated").border_title = "actuated"
        self.query_one("#io-sensed").border_title = "sensed"

    @on(Button.Pressed, "#io-ok")
    def action_apply(self) -> None:
        act = sorted(self.query_one("#io-actuated", SelectionList).selected)
        chosen = set(self.query_one("#io-sensed", SelectionList).selected)
        from armrank.core.model.io import sensed_outputs

        sen = [o for o in sensed_outputs(self.model.n) if o in chosen]
        self.dismiss((act, sen))

    @on(Button.Pressed, "#io-cancel")
    def action_cancel(self) -> None:
        self.dismiss(None)
