"""Keys take effect in the order they were typed, for the whole app.

Textual's App hands each key to the focused widget's own message queue and goes on to the next key at once,
while the key's binding (the widget's own: backspace, enter, the cursor keys; the screen's and the app's: Tab,
ctrl+s) runs only when the key has bubbled back up to the App.  In a burst (fast typing, key repeat, a paste
without bracketed paste, a slow ssh link: ``Tab BSpace 4 5``), the next keys had by then gone to the widget
that had focus: the backspace ran after the ``4 5`` it precedes, and after a Tab the typing landed in the field
being left (issue 27).  Rerouting those keys from the widget was not enough: when a burst arrives in two reads
(a loaded machine, a slow link), the rerouted keys queue behind the second read's.

:class:`OrderedKeysApp` holds each key until the one before has been handled all the way: forwarded to the
focused widget, bubbled up to the App and its binding run.  It follows a key with a callback posted behind
it into each queue the key passes through (each queue is first in, first out), so the callback reaches the
App after the key has.  A key whose widget closes on the way (a dialog dismissed by it) frees the next key
after :data:`STALL` seconds at the latest.
"""

from __future__ import annotations

from collections import deque
from typing import TypeVar

from textual import events
from textual.app import App
from textual.dom import DOMNode
from textual.message_pump import MessagePump
from textual.timer import Timer

STALL = 0.5  # seconds: a key whose follow-up callback is lost (its widget closed) holds the next no longer
R = TypeVar("R")


class OrderedKeysApp(App[R]):
    """An :class:`~textual.app.App` that hands out the terminal's keys one at a time (see the module's docstring)."""

    def __init__(self, *args: object, **kw: object) -> None:
        super().__init__(*args, **kw)  # type: ignore[arg-type]
        self._keys_held: deque[events.Key] = deque()
        self._key_out = 0  # the number of the key on its way; 0 while none is
        self._key_count = 0
        self._key_stall: Timer | None = None

    @property
    def keys_pending(self) -> bool:
        """True while a key is on its way or held (tests wait for False instead of sleeping)."""
        return bool(self._key_out or self._keys_held)

    async def on_event(self, event: events.Event) -> None:
        if isinstance(event, events.Key) and not event.is_forwarded:
            self._keys_held.append(event)
            if not self._key_out:
                await self._hand_out_keys()
            return
        await super().on_event(event)

    async def _hand_out_keys(self) -> None:
        """Hand out the held keys up to the first that goes into a queue; that one holds the rest."""
        while self._keys_held:
            event = self._keys_held.popleft()
            await super().on_event(event)  # a priority binding, or forwarded to the focused widget (the screen)
            if event.is_forwarded:
                self._key_count += 1
                self._key_out = self._key_count
                target = self.focused or self.screen
                self._follow(target, self._key_out)
                # a timer's callback runs in the timer's task: it only posts to the App's queue
                self._key_stall = self.set_timer(STALL, lambda n=self._key_out: self.call_later(self._key_back, n), name="key stall")
                return

    def _follow(self, node: MessagePump, number: int) -> None:
        """Post a callback behind key ``number`` into ``node``'s queue; it moves on to the parent's, up to the App."""
        if node is self or not node.call_later(self._hop, node, number):
            self.call_later(self._key_back, number)

    def _hop(self, node: MessagePump, number: int) -> None:
        parent = node.parent if isinstance(node, DOMNode) else None  # where the key bubbles next (a screen's: the App)
        self._follow(parent if parent is not None else self, number)

    async def _key_back(self, number: int) -> None:
        if number != self._key_out:
            return  # a later key is on its way (this one's callback came after its stall timer)
        self._key_out = 0
        if self._key_stall is not None:
            self._key_stall.stop()
            self._key_stall = None
        await self._hand_out_keys()
