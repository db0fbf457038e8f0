"""One BLAS thread for the command line, unless the user chose otherwise.

Every matrix an analysis factors is small (a 12-state arm: 12 x 24 pencils, Gu's 576 x 288 QR at most), and
OpenBLAS's threads never pay for themselves there: on a 2-core machine with two other jobs running, they spin
against those jobs and the pivoted QR of Gu's test took 5.8 s instead of 0.23 s (``armrank analyze planar-chain
--n 6``: 16-19 s against 3.2 s; bench/results/startup.md).  Sweeps parallelize over worker processes
(``--workers``), each with one BLAS thread (:mod:`armrank.core.sweep.executors`), never over BLAS threads.

The variables are read when numpy loads OpenBLAS (or MKL, or an OpenMP runtime), so :func:`one_blas_thread`
runs before anything imports numpy.  A user who sets any of them keeps their choice (``OPENBLAS_NUM_THREADS=2
armrank ...``).  Only the command line does this: a program that imports :mod:`armrank` keeps its own settings
(``threadpoolctl.threadpool_limits(1)`` around a call, or the variables set before numpy is imported).
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping

THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
USER_VARS = THREAD_VARS + ("GOTO_NUM_THREADS", "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS")  # any of these: the user chose


def one_blas_thread(environ: MutableMapping[str, str] = os.environ) -> bool:
    """Set :data:`THREAD_VARS` to 1 when none of :data:`USER_VARS` is set; whether it did."""
    if any(environ.get(k) for k in USER_VARS):
        return False
    for k in THREAD_VARS:
        environ[k] = "1"
    return True
