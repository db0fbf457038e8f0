"""A list of check boxes that read ``[x]`` when on and ``[ ]`` when off.

Textual's :class:`~textual.widgets.SelectionList` draws every box as ``▐X▌``, on or off, and tells them apart
by the X's colour alone, so with ``NO_COLOR`` (or a pale theme) on and off look the same.  :class:`CheckList`
draws the state as a glyph; the box keeps Textual's colours (and its mouse target), and is as wide as
Textual's, so the list's layout is unchanged.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from rich.segment import Segment
from rich.style import Style
from rich.text import Text
from textual.strip import Strip
from textual.widgets import SelectionList
from textual.widgets.selection_list import SelectionType

ON, OFF = "[x]", "[ ]"
BOX = len(ON)  # Textual's box (BUTTON_LEFT + BUTTON_INNER + BUTTON_RIGHT) is three cells too


def _style(strip: Strip) -> Style:
    """The style of a strip's first segment (a null style for an empty strip)."""
    return next((seg.style for seg in strip if seg.style is not None), Style.null())


def _plain(selection: Any) -> Any:
    """A ``(prompt, value, ...)`` whose text prompt is shown as written: Textual reads a string prompt as markup,
    so ``theta1 [rad], relative`` lost its ``[rad]`` and a joint named ``[b]x`` turned bold."""
    if isinstance(selection, tuple) and selection and isinstance(selection[0], str):
        return (Text(selection[0]), *selection[1:])
    return selection


class CheckList(SelectionList[SelectionType]):
    """:class:`~textual.widgets.SelectionList` with ``[x]`` / ``[ ]`` boxes; string prompts are plain text."""

    def __init__(self, *selections: Any, **kw: Any) -> None:
        super().__init__(*map(_plain, selections), **kw)

    def add_options(self, items: Iterable[Any]) -> CheckList[SelectionType]:
        return super().add_options([_plain(i) for i in items])

    def render_line(self, y: int) -> Strip:
        line = super().render_line(y)
        index = self.scroll_offset.y + y
        if not 0 <= index < self.option_count or line.cell_length <= BOX:
            return line  # below the last option: no box on this line
        value = self.get_option_at_index(index).value
        side, inner, text = _style(line.crop(0, 1)), _style(line.crop(1, 2)), _style(line.crop(BOX, BOX + 1))
        brackets = text + Style.from_meta(side.meta) if side.meta else text  # the prompt's colours, Textual's click target
        mark = ON[1] if value in self.selected else OFF[1]
        box = [Segment(ON[0], brackets), Segment(mark, inner), Segment(ON[2], brackets)]
        return Strip([*box, *line.crop(BOX)], line.cell_length)
