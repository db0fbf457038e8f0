"""The cyclic garbage collector while a command starts: no collection until the libraries are loaded.

Loading numpy, sympy, slycot, Rich and armrank and building a model make some 130,000 container objects that live
until the process exits; with the default thresholds (700 new objects a collection) the collector examines them
again and again as they are made: 210 collections, 55 ms of the 0.75 s of ``armrank analyze scara`` (measured
with ``gc.callbacks``), for no garbage.  :func:`starting` raises the young generation's threshold to
:data:`START_THRESHOLD` (none of those collections happens); :func:`settle`, called when the numeric work begins,
freezes what is alive (``gc.freeze``: never examined again) and restores the thresholds it found, so that the
cycles the work itself makes are collected as before (the 30-link chain's probes leave some: left uncollected
they held 50 MB more).  The terminal UI keeps the defaults: it runs for as long as the user wants.
"""

from __future__ import annotations

import gc
from collections.abc import Callable

START_THRESHOLD = 1_000_000  # young objects before a collection during start-up (the default is 700)

_saved: tuple[int, ...] | None = None


def starting() -> None:
    """No young-generation collection until :func:`settle` (unless a million objects are made first)."""
    global _saved
    if _saved is None:
        _saved = gc.get_threshold()
        gc.set_threshold(START_THRESHOLD, *_saved[1:])


def settle() -> None:
    """Freeze what is alive and collect as before :func:`starting` (nothing to do when it did not run)."""
    global _saved
    if _saved is not None:
        gc.freeze()
        gc.set_threshold(*_saved)
        _saved = None


def settling(progress: Callable[[int, int, str], None], step: int) -> Callable[[int, int, str], None]:
    """The pipeline's progress callback ``progress``, which first :func:`settle`\\ s at stage ``step`` and after."""

    def callback(k: int, total: int, text: str) -> None:
        if k >= step:
            settle()
        progress(k, total, text)

    return callback
