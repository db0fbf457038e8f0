"""What the command line is doing, on stderr: one Rich status line (spinner, stage, elapsed time)
while a command derives, runs the techniques and renders; nothing when stderr is not a terminal
or with ``--quiet``, so pipes and files get only the result.

Rich is imported only when the line is shown; it appears before the heavy libraries load."""

from __future__ import annotations

import sys
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any


@dataclass
class Stages:
    """Reports stages to a Rich progress line (or to nothing: ``bar is None``)."""

    bar: Any = None
    task: Any = None
    prefix: str = ""
    seen: list[str] = field(default_factory=list)  # every stage shown, in order

    def stage(self, text: str) -> None:
        self.seen.append(self.prefix + text)
        if self.bar is not None:
            from armrank.reports.escape import visible

            # a name (the target, an -o file) is text: no terminal escape, no Rich markup (the column reads none)
            self.bar.update(self.task, description=visible(self.prefix + text), refresh=True)  # every stage drawn, even a quick one

    def pipeline(self, step: int, total: int, text: str) -> None:
        """The pipeline's ``progress(step, total, text)`` callback."""
        self.stage(text)

    def target(self, k: int, count: int, name: str) -> None:
        """Prefix the next stages with which of several targets is being analysed."""
        self.prefix = f"[{k}/{count}] {name}: " if count > 1 else f"{name}: "


def shown(quiet: bool, stream=None) -> bool:
    """Whether the progress line is drawn: stderr is a terminal and ``--quiet`` was not given."""
    stream = stream if stream is not None else sys.stderr
    return not quiet and bool(getattr(stream, "isatty", lambda: False)())


@contextmanager
def stages(quiet: bool):
    """A :class:`Stages` for the block; the line disappears when the block ends."""
    if not shown(quiet):
        yield Stages()
        return
    from rich.console import Console
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    with Progress(SpinnerColumn(), TextColumn("{task.description}", markup=False), TimeElapsedColumn(),
                  console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task("loading the libraries", total=None)
        yield Stages(bar, task)
