"""Run ``armrank`` as a user would, under resource limits (issue 24): 2 GiB of address space and 60 s of CPU, the
equation cache off, output as bytes (so an escape that reaches the terminal is seen as the byte it is)."""

from __future__ import annotations

import os
import resource
import subprocess
import sys

MEMORY = 2 << 30
CPU_SECONDS = 60


def _limit() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))
    resource.setrlimit(resource.RLIMIT_CPU, (CPU_SECONDS, CPU_SECONDS))


def limited_cli(*args: str | bytes, cwd, env: dict | None = None, timeout: float = 120, stdin=None, **kw) -> subprocess.CompletedProcess:
    """``armrank ARGS`` in ``cwd`` under the limits; ``stdout``/``stderr`` are bytes."""
    e = dict(os.environ, PYTHONSAFEPATH="1", ARMRANK_CACHE_DIR="")
    e.update(env or {})
    if "stdout" not in kw and "stderr" not in kw:
        kw["capture_output"] = True
    return subprocess.run([sys.executable, "-c", "from armrank.cli.main import main; main()", *args], cwd=str(cwd), env=e,
                          timeout=timeout, preexec_fn=_limit, stdin=stdin, **kw)
