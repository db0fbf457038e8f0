"""Keys take effect in the order they were typed, for the whole app.

Textual's App hands each key to the focused widget's own message queue and goes on to the next key at once,
while the key's binding (the widget's own: backspace, enter, the cursor keys; the screen's and the app's: Tab,
ctrl+s) runs only when the key has bubbled back up to the App.  In a burst (fast typing, key repeat, a paste
without bracketed paste, a slow ssh link: ``Tab BSpace 4 5``), the next keys had by then gone to the widget
that had focus: the backspace ran after the ``4 5`` it precedes, and after a Tab the typing landed in the field
being left (issue 27).  Rerouting those keys from the widget was not enough: when a burst arrives in two reads
(a loaded machine, a slow link), the rerouted keys queue behind the second read's.

:class:`OrderedKeysApp` holds each key until the one before has been handled: it follows a key with a
callback posted behind it into each queue the key passes through (each queue is first in, first out), from
the focused widget up to the App.  The callback goes round twice: the first time behind the key itself
(its handlers, its binding), the second behind what those posted on the way (``n`` on the preset list posts
"open the editor", which the App acts on after the key).  A key that opened a screen holds the next until
that screen has started (composed, its first field focused): the callback passes once more through the new
screen's queue, behind its start; so ``n Tab Tab 4 5`` in one burst types into the editor.  A key whose
callback is lost (its widget closed on the way) frees the next after :data:`STALL` seconds at the latest,
:data:`STALL_SCREEN` while a new screen starts.
"""

from __future__ import annotations

from collections import deque
from typing import TypeVar

from textual import events
from textual.app import App
from textual.dom import DOMNode
from textual.message_pump import MessagePump
from textual.timer import Timer

STALL = 0.5  # seconds: a key whose callback is lost (its widget closed) holds the next no longer
STALL_SCREEN = 3.0  # seconds: the longest a key waits for a screen the key before opened to start
ROUNDS = 2  # the callback's trips from the focused widget up to the App: behind the key, behind what it posted
R = TypeVar("R")


class OrderedKeysApp(App[R]):
    """An :class:`~textual.app.App` that hands out the terminal's keys one at a time (see the module's docstring)."""

    def __init__(self, *args: object, **kw: object) -> None:
        super().__init__(*args, **kw)  # type: ignore[arg-type]
        self._keys_held: deque[events.Key] = deque()
        self._key_out = 0  # the number of the key on its way; 0 while none is
        self._key_count = 0
        self._key_target: MessagePump | None = None  # where the key on its way went, and the screen it was on
        self._key_screen: object = None
        self._key_round = 0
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
                self._key_target, self._key_screen, self._key_round = self.focused or self.screen, self.screen, 1
                self._follow(self._key_target, self._key_out)
                self._stall_after(STALL)
                return

    def _stall_after(self, seconds: float) -> None:
        if self._key_stall is not None:
            self._key_stall.stop()
        # a timer's callback runs in the timer's task: it only posts to the App's queue
        self._key_stall = self.set_timer(seconds, lambda n=self._key_out: self.call_later(self._key_back, n, stalled=True),
                                         name="key stall")

    def _follow(self, node: MessagePump, number: int) -> None:
        """Post a callback behind key ``number`` into ``node``'s queue; it moves on to the parent's, up to the App."""
        if node is self or not node.call_later(self._hop, node, number):
            self.call_later(self._key_back, number)

    def _hop(self, node: MessagePump, number: int) -> None:
        parent = node.parent if isinstance(node, DOMNode) else None  # where the key bubbles next (a screen's: the App)
        self._follow(parent if parent is not None else self, number)

    async def _key_back(self, number: int, stalled: bool = False) -> None:
        """The callback of key ``number`` reached the App: round again, or hand out the next key."""
        if number != self._key_out:
            return  # a later key is on its way (this one's callback came after its stall timer)
        if not stalled:
            if self._key_round < ROUNDS and self._key_target is not None:
                self._key_round += 1
                self._follow(self._key_target, number)
                return
            if self.screen is not self._key_screen:
                self._key_screen = self.screen  # the key opened a screen: once more, behind that screen's start
                self._follow(self.screen, number)
                self._stall_after(STALL_SCREEN)
                return
        self._key_out = 0
        self._key_target = None
        if self._key_stall is not None:
            self._key_stall.stop()
            self._key_stall = None
        await self._hand_out_keys()
