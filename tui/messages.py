"""The Messages a screen posts for the App, which owns navigation and export: screens ask, the App acts."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from textual.message import Message
from textual.message_pump import MessagePump

from armrank.core.analysis.pipeline import Request
from armrank.tui.editor_arm import EditorArm

# write(path, progress, cancel) -> the path written (an export's job, run by the export dialog's worker)
Writer = Callable[[str, Callable[[str], None], Any], str]


class OpenPreset(Message):
    """Analyse the built-in arm ``name`` (with ``n`` links when it takes a number)."""

    def __init__(self, name: str, n: int | None = None) -> None:
        super().__init__()
        self.name, self.n = name, n


class OpenEditor(Message):
    """Open the arm editor, on ``spec`` or on a new arm."""

    def __init__(self, spec: EditorArm | None = None) -> None:
        super().__init__()
        self.spec = spec


class OpenResults(Message):
    """Analyse ``request`` on a results screen; ``params_to`` hears its Parameters-tab edits."""

    def __init__(self, request: Request, params_to: MessagePump | None = None) -> None:
        super().__init__()
        self.request, self.params_to = request, params_to


class ExportReport(Message):
    """Ask for a path, then write the report of ``analyses`` through the report engine."""

    def __init__(self, analyses: list[Any], default_name: str, suffix: str | None = None) -> None:
        super().__init__()
        self.analyses, self.default_name, self.suffix = analyses, default_name, suffix


class ExportFile(Message):
    """Ask for a path (``file_name`` in the export folder by default), then run ``write`` in the export dialog."""

    def __init__(self, file_name: str, title: str, hint: str, write: Writer) -> None:
        super().__init__()
        self.file_name, self.title, self.hint, self.write = file_name, title, hint, write
