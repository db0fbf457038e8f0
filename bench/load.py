"""A busy machine on demand: one ``nice -n 10`` busy loop per core beside a benchmark (``--load``).

A user's laptop with a build or a browser open: the loops take every core they can, at a lower priority than
the benchmark, and they are ended by their own pids when the block exits (never by name).

    with busy():          # os.cpu_count() loops
        ...
"""

from __future__ import annotations

import contextlib
import os
import subprocess
from collections.abc import Iterator

LOOP = ["nice", "-n", "10", "sh", "-c", "while :; do :; done"]


@contextlib.contextmanager
def busy(loops: int | None = None) -> Iterator[int]:
    """``loops`` busy loops (default: one per core) while the block runs; yields their count."""
    count = (os.cpu_count() or 1) if loops is None else loops
    procs = [subprocess.Popen(LOOP, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL) for _ in range(count)]
    try:
        yield count
    finally:
        for p in procs:
            p.kill()
        for p in procs:
            p.wait()


def describe(loops: int) -> str:
    """The load in words for a results table."""
    if not loops:
        return f"no added load (load average {os.getloadavg()[0]:.1f})"
    return f"{loops} `nice -n 10` busy loop(s) beside (load average {os.getloadavg()[0]:.1f} at the end)"
