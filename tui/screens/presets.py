"""The first screen: the built-in arms by name, one line each; Enter opens and analyses one."""

from __future__ import annotations

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.screen import Screen
from textual.widgets import Footer, Header, Label, OptionList, Static
from textual.widgets.option_list import Option

from armrank.tui.messages import OpenEditor, OpenPreset
from armrank.tui.widgets.armpreview import ArmPreview


class PresetScreen(Screen):
    DEFAULT_CSS = "PresetScreen #preset-body { height: 1fr; }"
    BINDINGS = [
        Binding("enter", "open", "Analyse", show=True),
        Binding("n", "new_arm", "Build an arm"),
        Binding("o", "app.open_file", "Open file"),
        Binding("question_mark,f1", "app.help", "Help"),
    ]

    def compose(self) -> ComposeResult:
        from armrank.core.arms.presets import all_presets

        yield Header(icon="◆")
        yield Static("Pick an arm and press [b]enter[/b] to analyse it, [b]n[/b] to build one, or [b]o[/b] to open a URDF or TOML file.", id="intro")
        self.presets = all_presets()
        w = max(len(p.name) for p in self.presets)
        opts = [Option(f"[b]{p.name.ljust(w)}[/b]  {p.description}", id=p.name) for p in self.presets]
        opts.append(Option(f"[b]{'(new)'.ljust(w)}[/b]  build an arm link by link in the editor", id="__editor__"))
        with Horizontal(id="preset-body"):
            yield OptionList(*opts, id="preset-list")
            yield ArmPreview(id="arm-preview")
        yield Label("", id="preset-hint", classes="hint")
        yield Footer()

    def on_mount(self) -> None:
        self.query_one("#preset-list", OptionList).focus()

    @on(OptionList.OptionHighlighted, "#preset-list")
    def _highlighted(self, event: OptionList.OptionHighlighted) -> None:
        self.query_one(ArmPreview).preview(event.option.id)

    @on(OptionList.OptionSelected, "#preset-list")
    def _selected(self, event: OptionList.OptionSelected) -> None:
        self._open(event.option.id)

    def action_open(self) -> None:
        ol = self.query_one("#preset-list", OptionList)
        if ol.highlighted is not None:
            self._open(ol.get_option_at_index(ol.highlighted).id)

    def _open(self, name: str | None) -> None:
        if name == "__editor__":
            self.action_new_arm()
        elif name:
            self.post_message(OpenPreset(name))

    def action_new_arm(self) -> None:
        self.post_message(OpenEditor())
