"""The editor's, its dialogs' and the Parameters tab's inputs.

:class:`OrderedInput` takes its keys in the order they were typed (:mod:`armrank.tui.widgets.ordered_keys`):
in a burst (``BSpace 4 5`` in one read) the backspace ran after the ``4`` and the ``5`` and deleted the ``5``,
the field showed ``4`` while the arm had been given ``45``; after a Tab (``Tab 4 5``) the digits went into the
field being left.

:class:`NumberInput` also leaves ``?`` to the screen (help), since no number contains one.
"""

from __future__ import annotations

from typing import ClassVar

from textual import events
from textual.binding import Binding, BindingType
from textual.widgets import Input

from armrank.tui.widgets.ordered_keys import OrderedKeys, route_key


class OrderedInput(OrderedKeys, Input):
    """:class:`~textual.widgets.Input` whose keys (its own bindings, Tab, the screen's keys) take effect in the
    order they were typed."""


class NumberInput(OrderedInput):
    """An ordered input that neither consumes nor types ``?``."""

    def check_consume_key(self, key: str, character: str | None = None) -> bool:
        if character == "?":
            return False
        return super().check_consume_key(key, character)

    async def on_key(self, event: events.Key) -> None:
        if event.character == "?":
            event.prevent_default()  # Input's own (base class) key handler would type it; the screen's binding opens help
            await route_key(self, event)


class ParamInput(NumberInput):
    """A parameter's value in the Parameters tab; up and down move between the values as Tab does."""

    BINDINGS: ClassVar[list[BindingType]] = [Binding("down", "app.focus_next", show=False), Binding("up", "app.focus_previous", show=False)]
