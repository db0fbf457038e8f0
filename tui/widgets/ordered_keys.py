"""Keys in the order typed, for the widgets that take focus in the editor, its dialogs and the Parameters tab.

Textual types a printable key in the focused widget at once, but resolves a binding (the widget's own:
backspace, enter, the cursor keys; its screen's and the app's: Tab, Shift+Tab, ctrl+s) only once the key
has bubbled up to the app.  In a burst of keys (fast typing, key repeat, a paste, a slow ssh link:
``Tab BSpace 4 5`` in one read) the app has by then handed the next keys to the widget that had focus, so
the backspace ran after the ``4 5`` it should precede, and after a Tab the typing landed in the field being
left.  :class:`OrderedKeys` makes a widget

- run the binding its key stands for (the one the app would run: ``Screen.active_bindings``) where the
  key arrives, before the next key is read, and
- hand a key that reaches it after an earlier key of the burst moved focus away back to the app, which
  gives it to the widget focused now, in the order the keys came.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from textual import events
from textual.widget import Widget

if TYPE_CHECKING:
    _Base = Widget
else:
    _Base = object  # a plain mixin: a Widget base would come before the Textual widget's own in the MRO


async def route_key(widget: Widget, event: events.Key) -> bool:
    """Handle ``event`` on ``widget`` in typing order; True when it was handled here (stopped), False when
    the widget's own handling applies (a character it types, a key bound to nothing)."""
    app = widget.app
    if app.focused is not None and app.focused is not widget:
        # an earlier key of this burst moved focus (Tab, a dialog): the key belongs to the focused widget
        event.stop()
        event.prevent_default()
        app.post_message(events.Key(event.key, event.character))
        return True
    if widget.check_consume_key(event.key, event.character):
        return False  # a character the widget types itself (an input's printable keys)
    active = widget.screen.active_bindings.get(event.key)
    if active is None or not active.enabled or active.binding.priority:
        return False  # nothing to run (a priority binding has had its turn before the key got here)
    event.stop()
    event.prevent_default()
    await app.run_action(active.binding.action, active.node)
    return True


class OrderedKeys(_Base):
    """A widget whose keys take effect in the order they were typed (see the module's docstring): a mixin, put
    before the Textual widget in the bases (``class LinksTable(OrderedKeys, DataTable)``)."""

    async def on_key(self, event: events.Key) -> None:
        await route_key(self, event)
