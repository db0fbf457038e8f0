"""The editor's and the Parameters tab's inputs.

:class:`OrderedInput` runs the keys of an input's own bindings (backspace, delete, the cursor keys, enter, ...)
in the order they were typed.  Textual types a printable key in the focused input at once, but resolves a
non-priority binding only once the key has bubbled up to the app, so in a burst of keys (fast typing, key
repeat, a slow ssh link: ``BSpace 4 5`` in one read) the backspace ran after the ``4`` and the ``5`` and
deleted the ``5``: the field showed ``4`` while the arm had been given ``45``.  Here such a key runs its
action where it arrives, before the next key is read.

:class:`NumberInput` also leaves ``?`` to the screen (help), since no number contains one.
"""

from __future__ import annotations

from typing import ClassVar

from textual import events
from textual.binding import Binding, BindingType
from textual.widgets import Input


def own_keys(cls: type) -> dict[str, str]:
    """``key -> action`` of the (non-priority) bindings an input class and its bases declare, the subclass's first."""
    keys: dict[str, str] = {}
    for klass in cls.__mro__:
        for b in klass.__dict__.get("BINDINGS", ()):
            key, action, priority = (b.key, b.action, b.priority) if isinstance(b, Binding) else (b[0], b[1], False)
            if priority:
                continue
            for k in key.split(","):
                keys.setdefault(k.strip(), action)
    return keys


class OrderedInput(Input):
    """:class:`~textual.widgets.Input` whose binding keys take effect in the order they were typed."""

    _KEYS: ClassVar[dict[type, dict[str, str]]] = {}

    async def on_key(self, event: events.Key) -> None:
        keys = OrderedInput._KEYS.setdefault(type(self), own_keys(type(self)))
        action = next((keys[k] for k in event.aliases if k in keys), None)
        if action is None:
            return
        event.stop()  # not resolved again on the way up
        event.prevent_default()
        await self.run_action(action)


class NumberInput(OrderedInput):
    """An ordered input that neither consumes nor types ``?``."""

    def check_consume_key(self, key: str, character: str | None = None) -> bool:
        if character == "?":
            return False
        return super().check_consume_key(key, character)

    async def on_key(self, event: events.Key) -> None:
        if event.character == "?":
            event.prevent_default()  # Input's own (base class) key handler would type it; the screen's binding opens help
            return
        await super().on_key(event)


class ParamInput(NumberInput):
    """A parameter's value in the Parameters tab; up and down move between the values as Tab does."""

    BINDINGS: ClassVar[list[BindingType]] = [Binding("down", "app.focus_next", show=False), Binding("up", "app.focus_previous", show=False)]
