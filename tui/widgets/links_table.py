"""The editor's links table: one row per link; its keys run the editor's actions on the highlighted link."""

from __future__ import annotations

from typing import ClassVar

from textual.binding import Binding, BindingType
from textual.widgets import DataTable


class LinksTable(DataTable):
    """The links, one row each; the keys act on the highlighted link."""

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("a", "screen.add_link", "Add link"),
        Binding("x,delete", "screen.remove_link", "Remove", show=False),  # the buttons show these
        Binding("t", "screen.toggle_joint", "R/P", show=False),
        Binding("m", "screen.toggle_motor", "Motor", show=False),
        Binding("ctrl+up,left_square_bracket", "screen.move(-1)", "Move up", show=False),
        Binding("ctrl+down,right_square_bracket", "screen.move(1)", "Move down", show=False),
    ]
