"""The editor's, its dialogs' and the Parameters tab's number inputs.

:class:`NumberInput` leaves ``?`` to the screen (help), since no number contains one.  Keys reach every input
in the order typed (:mod:`armrank.tui.key_order`).
"""

from __future__ import annotations

from typing import ClassVar

from textual import events
from textual.binding import Binding, BindingType
from textual.widgets import Input


class NumberInput(Input):
    """An input that neither consumes nor types ``?``."""

    def check_consume_key(self, key: str, character: str | None = None) -> bool:
        if character == "?":
            return False
        return super().check_consume_key(key, character)

    def on_key(self, event: events.Key) -> None:
        if event.character == "?":
            event.prevent_default()  # Input's own (base class) key handler would type it; the screen's binding opens help


class ParamInput(NumberInput):
    """A parameter's value in the Parameters tab; up and down move between the values as Tab does."""

    BINDINGS: ClassVar[list[BindingType]] = [Binding("down", "app.focus_next", show=False), Binding("up", "app.focus_previous", show=False)]
