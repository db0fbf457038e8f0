"""Panes that scroll by keys as fast as the keys come (a burst of arrows, key repeat, a slow ssh link).

Textual's scroll actions step from ``scroll_target_x/y`` but defer the step until after the next refresh, so
ten arrows that arrive together all aim at the same cell: the pane moves one cell, not ten (measured in tmux:
``send-keys Right x10`` on the Model tab moved it 1 cell, the same keys 200 ms apart 5 of 5).  These actions
step at once (``immediate=True``, no animation), so every key counts.
"""

from __future__ import annotations

from textual.containers import ScrollableContainer
from textual.widget import Widget


def step(w: Widget, dx: float = 0.0, dy: float = 0.0) -> None:
    """Scroll ``w`` by ``dx`` columns and ``dy`` rows now, from where the last step aimed."""
    w.scroll_to(x=w.scroll_target_x + dx if dx else None, y=w.scroll_target_y + dy if dy else None,
                animate=False, immediate=True)


class KeyScroll(ScrollableContainer):
    """A pane that scrolls both ways, every key a step (the Model and Rank tests tabs)."""

    def action_scroll_left(self) -> None:
        step(self, dx=-1)

    def action_scroll_right(self) -> None:
        step(self, dx=1)

    def action_scroll_up(self) -> None:
        step(self, dy=-1)

    def action_scroll_down(self) -> None:
        step(self, dy=1)

    def action_page_left(self) -> None:
        step(self, dx=-self.scrollable_content_region.width)

    def action_page_right(self) -> None:
        step(self, dx=self.scrollable_content_region.width)

    def action_page_up(self) -> None:
        step(self, dy=-self.scrollable_content_region.height)

    def action_page_down(self) -> None:
        step(self, dy=self.scrollable_content_region.height)
