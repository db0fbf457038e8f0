"""The arm editor: links in a table (add, remove, reorder, R/P, motor), the selected link's parameters
with inline validation, what is measured, the plane and mode, TOML load/save.

The editor's arm is a frozen :class:`~armrank.tui.editor_arm.EditorArm` held in the reactive ``arm`` (every
edit makes a new one); its fields are named by the spec paths of :mod:`armrank.core.arms.spec` (``name``,
``gravity``, ``links.K.mass`` with K 1-based) and every typed value is checked as it is typed by the spec's
one validator, a bad one refused with the allowed range shown.
"""

from __future__ import annotations

from functools import partial
from typing import TYPE_CHECKING, Any

from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.reactive import var
from textual.screen import Screen
from textual.widgets import Button, DataTable, Footer, Header, Input, Label, Select, SelectionList, Static

from armrank.core.arms.spec import ANGLES, KINDS, PLANES, ZEROS, check_field, field_path
from armrank.core.errors import InputError
from armrank.tui.editor_arm import DERIVED, LINK_FIELDS, EditorArm, LinkRow, check_planar, derived, load_editable, stated, stated_in
from armrank.tui.fields import describe
from armrank.tui.messages import OpenResults
from armrank.tui.widgets.armpane import WIDE, SpecArmPane
from armrank.tui.widgets.checklist import CheckList
from armrank.tui.widgets.links_table import LinksTable
from armrank.tui.widgets.number_input import NumberInput

if TYPE_CHECKING:
    from armrank.tui.screens.results import ResultsScreen

CHOICES = {"kind": KINDS, "plane": PLANES, "angles": ANGLES, "zero": ZEROS}  # the spec's own choices
ALLOWED = {"mass": "> 0", "length": "> 0", "com": "0 .. length", "inertia": ">= 0", "friction": ">= 0"}


def typed(text: object) -> object:
    """What the user typed, as the spec value it stands for: a number when it reads as one."""
    if not isinstance(text, str):
        return text
    t = text.strip()
    try:
        return float(t)
    except ValueError:
        return t


def shown(v: object) -> str:
    """How a number is shown in the editor's fields and table."""
    return f"{float(v):g}"  # type: ignore[arg-type]  # the arm's numbers (checked by the spec validator)


def link_path(i: int, key: str) -> str:
    """The spec path of a field of the link in table row ``i`` (0-based rows, 1-based links)."""
    return f"links.{i + 1}.{key}"


SHORT_UNIT = {"mass": "kg", "length": "m", "com": "m", "inertia": "kg m²", "friction": "N m s"}
FIELD_LABEL = {"mass": "mass", "length": "length", "com": "com", "inertia": "inertia", "friction": "friction"}


def label_text(name: str, allowed: str, unit: str, two_lines: bool) -> str:
    """A field's label: ``inertia ≥0 kg m²``, or the name above the limits and unit."""
    return f"{name}\n{allowed} {unit}" if two_lines else f"{name} {allowed} {unit}"


class EditorScreen(Screen):
    BINDINGS = [
        Binding("escape", "back", "Back"),
        Binding("f5,ctrl+r", "analyse", "Analyse"),
        Binding("ctrl+s", "save", "Save"),
        Binding("ctrl+o", "load", "Load"),
        Binding("question_mark,f1", "app.help", "Help", show=False),
    ]

    arm: var[EditorArm] = var(EditorArm.new(1), init=False)  # the arm being edited; watch_arm shows its summary and drawing

    def __init__(self, spec: EditorArm | dict[str, Any] | None = None, problem: str = "", *,
                 given: list[set[str]] | None = None, path: str | None = None, **kw: Any) -> None:
        """``spec``: the arm to edit (a new one-link arm when None); ``problem``: why it could not be analysed
        as opened (a file the validator refused); ``given``: per link, the derived fields (com, inertia) the
        spec states (default: all of an ``EditorArm``'s, those a dict has); ``path``: the file it came from."""
        super().__init__(**kw)
        self.problem = problem
        start = spec if isinstance(spec, EditorArm) else EditorArm.from_dict(spec) if spec else EditorArm.new(1)
        self.set_reactive(EditorScreen.arm, start)
        self.cursor = 0
        self._filling = False
        self.errors: dict[str, str] = {}  # input id -> the inline message of its bad value
        # per link, the derived fields typed or stated (those stop following mass and length)
        if given is None:
            given = stated(spec) if isinstance(spec, dict) else [set(DERIVED) if spec else set() for _ in start.links]
        self.typed: list[set[str]] = [set(g) for g in given]
        self.path = path  # the file last opened, loaded or saved here: the save and load dialogs start from it
        self.saved = start  # the arm as last opened, loaded or saved
        self.analysed: EditorArm | None = None  # the arm of the results screen opened from here

    # ---- layout ---------------------------------------------------------------------------------
    def compose(self) -> ComposeResult:
        a = self.arm
        yield Header(icon="◆")
        with VerticalScroll(id="editor-body", can_focus=False):  # the fields are the stops; a focused one scrolls into view
            with Horizontal(id="arm-row"):
                yield self._field("name", "name", str(a.name))
                for key in CHOICES:
                    with Vertical(classes="field"):
                        yield Label(key)
                        yield Select([(c, c) for c in CHOICES[key]], value=getattr(a, key), allow_blank=False, id=f"sel-{key}", compact=True)
                yield self._field("gravity", "gravity", shown(a.gravity))  # its limits and unit: _labels
            yield Label("", id="err-arm", classes="error", markup=False)
            with Horizontal(id="editor-side"):
                yield LinksTable(id="links-table", cursor_type="row", zebra_stripes=True)
                yield CheckList[str](id="sensed-list")
                yield SpecArmPane(id="spec-arm", classes="beside")
            yield Label("", id="link-title")
            with Horizontal(id="link-form"):
                for f in LINK_FIELDS:
                    yield self._field(f"link-{f}", "", "")
            yield Label("", id="err-link", classes="error", markup=False)
            with Horizontal(id="editor-buttons", classes="buttons"):
                for bid, text in (("add", "Add"), ("remove", "Remove"), ("up", "Up"), ("down", "Down"), ("joint", "R/P"),
                                  ("motor", "Motor"), ("analyse", "Analyse"), ("save", "Save"), ("load", "Load")):
                    yield Button(text, id=f"btn-{bid}", compact=True, variant="primary" if bid == "analyse" else "default")
            yield Static("", id="editor-status")
            yield SpecArmPane(id="spec-arm-below", classes="below")
        yield Footer()

    def _field(self, fid: str, label: str, value: str) -> Vertical:
        box = Input if fid == "name" else NumberInput  # a number field leaves ? to the help key
        return Vertical(Label(label, id=f"lab-{fid}", markup=False), box(value, id=f"in-{fid}", compact=True), classes="field")

    def on_mount(self) -> None:
        self.sub_title = "arm editor"
        self.query_one("#sensed-list").border_title = "sensed"
        self.query_one("#links-table").border_title = "links"
        t = self.query_one("#links-table", LinksTable)
        self._show_errors()
        t.add_columns("#", "joint", "mass", "length", "com", "inertia", "friction", "motor")
        self.refresh_all()
        self._labels()
        self._watch_fields()
        self._summary()
        if self.problem:
            self._status(self.problem, error=True)
        t.focus()

    # ---- showing --------------------------------------------------------------------------------
    def watch_arm(self) -> None:
        self._summary()

    def refresh_all(self) -> None:
        """The table, the sensed list and the link form from the arm (after a change of rows)."""
        links = self.arm.links
        self.cursor = max(0, min(self.cursor, len(links) - 1))
        t = self.query_one("#links-table", LinksTable)
        t.clear()
        for i, link in enumerate(links):
            t.add_row(str(i + 1), link.joint, *(shown(link.value(f)) for f in LINK_FIELDS),
                      Text("on", style="bold green") if link.actuated else Text("off", style="dim"), key=str(i))
        if links:
            t.move_cursor(row=self.cursor)
        sl = self.query_one("#sensed-list", SelectionList)
        sl.clear_options()
        sl.add_options([(o, o, o in self.arm.sensed) for o in self.arm.outputs])
        self.fill_link_form()

    def fill_link_form(self) -> None:
        links = self.arm.links
        self._filling = True
        try:
            if not links:
                self.query_one("#link-title", Label).update("no links: press a to add one")
                return
            i = self.cursor
            link = links[i]
            kind = "rotational" if link.joint == "R" else "prismatic"
            self.query_one("#link-title", Label).update(
                Text.assemble(("link " + str(i + 1), "bold"), f"  {kind}, motor {'on' if link.actuated else 'off'}"))
            for f in LINK_FIELDS:
                inp = self.query_one(f"#in-link-{f}", Input)
                inp.value = shown(link.value(f))
                self._mark(inp, link_path(i, f), link.value(f))  # a value the arm holds can be bad: a file's, refused
            self._labels()
            self._show_errors()
        finally:
            self._filling = False

    def _labels(self) -> None:
        """Every number field's label with its limits and unit (the centre of mass's follow the length)."""
        self._fit_row("#arm-row", {"gravity": ("gravity", "≥0", "m/s²")}, self._room(6))
        if self.arm.links:
            self._fit_row("#link-form", {f"link-{f}": self._link_label(f) for f in LINK_FIELDS}, self._room(len(LINK_FIELDS)))

    def _link_label(self, f: str) -> tuple[str, str, str]:
        """The name, limits and unit of the selected link's field ``f``."""
        link = self.arm.links[self.cursor]
        allowed = ALLOWED[f] if f != "com" else f"0..{link.length:g}"
        allowed = allowed.replace(">= ", "≥").replace("> ", ">")
        unit = SHORT_UNIT[f]
        if f == "friction":
            unit = "N m s" if link.joint == "R" else "N s/m"
        return FIELD_LABEL[f], allowed, unit

    def _fit_row(self, row: str, labels: dict[str, tuple[str, str, str]], room: int) -> None:
        """The labels of one row of fields, each on one line when all fit in ``room`` columns, else each name
        above its limits and unit (the whole row one line taller, so its inputs stay level): the limits are
        never cut (at 80 columns ``friction ≥0 N m s`` needs 17 of the 15 a field has)."""
        two = any(len(label_text(*text, two_lines=False)) > room for text in labels.values())
        self.query_one(row).set_class(two, "-two-line")
        for fid, text in labels.items():
            self.query_one(f"#lab-{fid}", Label).update(label_text(*text, two_lines=two))

    def _room(self, per_row: int) -> int:
        """Columns a label has when ``per_row`` fields share the screen's width (one of padding)."""
        return max(1, self.app.size.width // per_row - 1)

    def on_resize(self) -> None:
        self._labels()
        self._draw()

    def _show_errors(self) -> None:
        link = [m for k, m in self.errors.items() if k.startswith("link-")]
        arm = [m for k, m in self.errors.items() if not k.startswith("link-")]
        for wid, msgs in (("#err-link", link), ("#err-arm", arm)):
            lab = self.query_one(wid, Label)
            lab.update("\n".join(msgs))
            lab.display = bool(msgs)

    def _summary(self) -> None:
        links = self.arm.links
        act = ", ".join(str(i + 1) for i in self.arm.actuated) or "none"
        self._status(f"{len(links)} link(s) {'-'.join(l.joint for l in links) or '—'}; motors on {act}; "
                     f"sensed {', '.join(self.arm.sensed) or 'none'}.  f5 analyses, ctrl+s saves.")
        self._draw()

    def _draw(self) -> None:
        """The live drawing follows every edit: beside the links on a wide screen, under the form on a narrow one."""
        wide = self.app.size.width >= WIDE
        for pane in self.query(SpecArmPane):
            pane.display = (pane.id == "spec-arm") == wide
        self.query_one("#spec-arm" if wide else "#spec-arm-below", SpecArmPane).show_spec(self.arm.to_dict())

    def _status(self, text: str, error: bool = False) -> None:
        self.query_one("#editor-status", Static).update(Text(text, style="bold red" if error else ""))

    # ---- editing --------------------------------------------------------------------------------
    @on(DataTable.RowHighlighted, "#links-table")
    def _row(self, event: DataTable.RowHighlighted) -> None:
        if event.cursor_row != self.cursor and 0 <= event.cursor_row < len(self.arm.links):
            self.cursor = event.cursor_row
            self.fill_link_form()

    def _watch_fields(self) -> None:
        """Every field's text reaches the arm as it changes, before the next key is read: a value the editor
        derives from it (a centre of mass, an inertia) is in its field before a key typed there next."""
        for inp in self.query(Input):
            if (inp.id or "").startswith("in-"):
                self.watch(inp, "value", partial(self._edited, inp), init=False)

    def _edited(self, inp: Input, text: str) -> None:
        """A field's new text: checked by the spec's validator, then the arm's value (or the field marked bad)."""
        if self._filling or not inp.id:
            return
        fid = inp.id.removeprefix("in-")
        if fid.startswith("link-"):
            if not self.arm.links:
                return
            path = link_path(self.cursor, fid.removeprefix("link-"))
        else:
            path = fid
        v = self._value(path, text)
        ok = self._mark(inp, path, v)
        self._show_errors()
        if ok:
            self._set(path, v)

    def _mark(self, inp: Input, path: str, v: object) -> bool:
        """Check ``v`` for the field ``inp`` (at spec ``path``) and mark the field bad, with the message, or
        clear it; True when it is valid."""
        fid = (inp.id or "").removeprefix("in-")
        try:
            check_field(self.arm.to_dict(), path, v)
        except InputError as e:
            self.errors[fid] = str(e)
            inp.add_class("-bad")
            return False
        self.errors.pop(fid, None)
        inp.remove_class("-bad")
        return True

    def _value(self, path: str, text: str) -> object:
        """The value ``text`` stands for: the one held when ``text`` is how it is shown (a shown value is
        rounded to a few digits; showing it must not round the arm), else what was typed."""
        held = self.arm.get(path)
        if isinstance(held, (int, float)) and not isinstance(held, bool) and text == shown(held):
            return held
        return typed(text)

    def _set(self, path: str, v: object) -> None:
        link, f = field_path(path)
        if link is None:
            self.arm = self.arm.set(path, v)
            return
        i = self.cursor
        if f in DERIVED and v != self.arm.links[i].value(f):  # typed (a refill or a follow brings back the value held)
            self.typed[i].add(f)
        arm = self.arm.with_link(i, **{f: v})
        self._show_cell(f, v)
        if f in ("mass", "length"):
            arm = self._follow(arm)
        self.arm = arm
        if f == "length":  # the centre of mass must stay within the link
            self._labels()
            if "com" in self.typed[i]:
                com = self.query_one("#in-link-com", Input)
                self._edited(com, com.value)

    def _show_cell(self, f: str, v: object) -> None:
        t = self.query_one("#links-table", LinksTable)
        t.update_cell(str(self.cursor), t.ordered_columns[2 + LINK_FIELDS.index(f)].key, shown(v))

    def _follow(self, arm: EditorArm) -> EditorArm:
        """The derived fields the user has not typed follow the link's mass and length."""
        link = arm.links[self.cursor]
        for f, v in derived(link.mass, link.length).items():
            if f in self.typed[self.cursor]:
                continue
            arm = arm.with_link(self.cursor, **{f: v})
            self._show_cell(f, v)
            inp = self.query_one(f"#in-link-{f}", Input)
            self._filling = True
            try:
                inp.value = shown(v)
                inp.remove_class("-bad")
                self.errors.pop(f"link-{f}", None)
            finally:
                self._filling = False
        self._show_errors()
        return arm

    @property
    def unsaved(self) -> bool:
        """The arm differs from the one last opened, loaded or saved."""
        return self.arm != self.saved

    def action_back(self) -> None:
        """Back to where the editor was opened from, asking first when the arm has unsaved changes."""
        if not self.unsaved:
            self.app.pop_screen()
            return
        from armrank.tui.screens.modals import ConfirmScreen

        def done(leave: bool | None) -> None:
            if leave:
                self.app.pop_screen()

        self.app.push_screen(ConfirmScreen("Leave the editor?", "The arm has changes that are not saved (ctrl+s saves it as TOML).",
                                           "Leave", "Stay"), done)

    @on(Select.Changed)
    def _select(self, event: Select.Changed) -> None:
        key = (event.select.id or "").removeprefix("sel-")
        if key in CHOICES and event.value in CHOICES[key]:
            self.arm = self.arm.set(key, event.value)

    @on(SelectionList.SelectedChanged, "#sensed-list")
    def _sensed(self, event: SelectionList.SelectedChanged) -> None:
        chosen = set(event.selection_list.selected)
        self.arm = self.arm.set("sensed", tuple(o for o in self.arm.outputs if o in chosen))

    def _rows(self, links: list[LinkRow], cursor: int, sensed: tuple[str, ...] | None = None) -> None:
        """New rows (added, removed, moved): the arm (one change), the cursor, the table."""
        arm = self.arm if sensed is None else self.arm.set("sensed", sensed)
        self.cursor = cursor
        self.arm = arm.with_links(links)
        self.refresh_all()

    def action_add_link(self) -> None:
        from armrank.core.arms.presets import MAX_N

        links = list(self.arm.links)
        if len(links) >= MAX_N:
            self.app.notify(f"an arm has at most {MAX_N} links", title="not added", severity="warning")
            return
        new = links[self.cursor] if links else LinkRow()
        at = self.cursor + 1 if links else 0
        self.typed.insert(at, set(self.typed[self.cursor]) if links else set())
        links.insert(at, new)
        n = len(links)
        sensed = self.arm.sensed if f"q{n}" in self.arm.sensed else (*self.arm.sensed, f"q{n}")
        self._rows(links, self.cursor + 1 if n > 1 else 0, sensed)

    def action_remove_link(self) -> None:
        links = list(self.arm.links)
        if not links:
            return
        links.pop(self.cursor)
        self.typed.pop(self.cursor)
        self._rows(links, min(self.cursor, len(links) - 1))

    def action_move(self, d: int) -> None:
        links, i = list(self.arm.links), self.cursor
        j = i + d
        if not links or not 0 <= j < len(links):
            return
        links[i], links[j] = links[j], links[i]
        self.typed[i], self.typed[j] = self.typed[j], self.typed[i]
        self._rows(links, j)

    def action_toggle_joint(self) -> None:
        if self.arm.links:
            link = self.arm.links[self.cursor]
            self.arm = self.arm.with_link(self.cursor, joint="P" if link.joint == "R" else "R")
            self.refresh_all()

    def action_toggle_motor(self) -> None:
        if self.arm.links:
            self.arm = self.arm.with_link(self.cursor, actuated=not self.arm.links[self.cursor].actuated)
            self.refresh_all()

    @on(Button.Pressed)
    def _button(self, event: Button.Pressed) -> None:
        b = (event.button.id or "").removeprefix("btn-")
        {"add": self.action_add_link, "remove": self.action_remove_link, "up": lambda: self.action_move(-1),
         "down": lambda: self.action_move(1), "joint": self.action_toggle_joint, "motor": self.action_toggle_motor,
         "analyse": self.action_analyse, "save": self.action_save, "load": self.action_load}.get(b, lambda: None)()

    # ---- analyse, save, load ----------------------------------------------------------------------
    def bad_fields(self) -> list[str]:
        """The labels of the inputs marked bad, as the user reads them (never the widget ids)."""
        return [self._label_of(w.id.removeprefix("in-")) for w in self.query(Input) if w.has_class("-bad") and w.id]

    def _label_of(self, fid: str) -> str:
        """``link-mass`` -> ``link 2 mass``, ``gravity`` -> ``gravity``."""
        f = fid.removeprefix("link-")
        if f != fid and f in FIELD_LABEL:
            return f"link {self.cursor + 1} {FIELD_LABEL[f]}"
        return fid

    def action_analyse(self) -> None:
        from armrank.core.analysis.pipeline import Request

        bad = self.bad_fields()
        if bad:
            self._status(f"fix the field(s) marked in red first: {', '.join(bad)}", error=True)
            return
        try:
            spec = check_planar(self.arm)
        except InputError as e:
            self._status(str(e), error=True)
            self.app.notify(str(e), title="the arm is not valid", severity="error")
            return
        self.analysed = self.arm
        self.post_message(OpenResults(Request.parse(spec=spec, actuated=spec.actuated, sensed=list(self.arm.sensed)), params_to=self))

    def on_results_screen_params_edited(self, message: ResultsScreen.ParamsEdited) -> None:
        """The Parameters tab's edits of the arm analysed (on the results screen opened from here), carried
        back: the editor shows the values the analysis used.  The derived fields of an edited link keep the
        values analysed (they stop following mass and length), and the arm counts as unsaved."""
        from armrank.tui.session import spec_with_params

        message.stop()
        if self.analysed is None:
            return
        try:
            spec, links = spec_with_params(self.analysed.to_dict(), message.params)
        except InputError as e:
            self.app.notify(str(e), title="not carried to the editor", severity="error")
            return
        for k in links:
            self.typed[k - 1] |= set(DERIVED)
        self.arm = EditorArm.from_dict(spec)
        self.query_one("#in-gravity", Input).value = shown(self.arm.gravity)
        self.refresh_all()

    def _default_path(self) -> str:
        """Where the save and load dialogs start: the file last opened, loaded or saved here, else the arm's name."""
        return self.path or f"{self.arm.name}.toml"

    def action_save(self) -> None:
        from armrank.tui.screens.modals import PathPrompt

        def write(path: str) -> str | None:
            from armrank.core.arms.spec import spec_to_toml
            from armrank.reports.files import write_atomic

            try:
                out = write_atomic(path, spec_to_toml(check_planar(self.arm)))
            except InputError as e:
                return f"not saved: {describe(e)}"
            except OSError as e:
                return f"not saved: {path}: {e.strerror}"
            self.saved, self.path = self.arm, path
            self.app.notify(f"saved {out}", title="saved")
            return None

        self.app.push_screen(PathPrompt("Save the arm as TOML", self._default_path(), accept=write))

    def action_load(self) -> None:
        from armrank.tui.screens.modals import PathPrompt

        def read(path: str) -> str | None:
            try:
                arm = load_editable(path)
            except InputError as e:
                return f"not loaded: {e}"
            try:
                given = stated_in(path)
            except (OSError, ValueError):  # gone or changed since it was read: its values are its own
                given = None
            self.load(arm, given)
            self.path = path
            self.app.notify(f"loaded {path}", title="loaded")
            return None

        self.app.push_screen(PathPrompt("Load an arm from TOML", self._default_path(), accept=read))

    def load(self, arm: EditorArm, given: list[set[str]] | None = None) -> None:
        """Edit ``arm`` (as saved); ``given``: per link, the derived fields its file states (default: all)."""
        self.saved = arm
        self.typed = [set(g) for g in given] if given is not None else [set(DERIVED) for _ in arm.links]
        self.cursor = 0
        self.arm = arm
        self.query_one("#in-name", Input).value = str(arm.name)
        self.query_one("#in-gravity", Input).value = shown(arm.gravity)
        for key in CHOICES:
            self.query_one(f"#sel-{key}", Select).value = getattr(arm, key)
        self.refresh_all()
