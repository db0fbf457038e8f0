"""Where a sweep's chunks run: a local process pool or a Dask cluster, and the signals meanwhile.

Both executors take the chunks of flat grid indices and hand each chunk's points to ``take`` as it
finishes.  While they run, SIGINT and SIGTERM only record themselves (:func:`_signals_deferred`): on a
signal the executor stops (the pool's workers terminated, the Dask futures cancelled) and the signal
is then delivered to its handler (``KeyboardInterrupt``); a Dask chunk that hangs ends the run with
:class:`ChunkTimeout`.
"""

from __future__ import annotations

import contextlib
from typing import Any

from armrank.core.analysis.request import Request
from armrank.core.errors import ComputationError, InputError
from armrank.core.sweep.evaluate import evaluate_chunk_columns as evaluate_chunk  # a chunk's points as columns and records
from armrank.core.sweep.models import model_for
from armrank.core.sweep.points import Chunk

CHUNK_TIMEOUT_S = 900.0
"""Seconds a Dask sweep waits for the next chunk to finish before it stops (a worker hung on a chunk)."""
START_WAIT_S = 10.0  # at most this long a stopped pool waits for the pids of workers still starting
POLL_S = 0.1  # the Dask driver's polling period: the latency of a signal and of the timeout
BLAS_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")

_STOP: Any = None  # in a pool worker: the pool's stop event (set by the parent on a signal)


def _dask_chunk(args):
    request, axes, opts, indices = args
    return evaluate_chunk(request, axes, opts, indices)


STOP_SIGNALS = ("SIGINT", "SIGTERM")


def _pool_init(request: Request, started, stop) -> None:
    """A pool worker's start: SIGINT and SIGTERM ignored (the parent decides: Ctrl-C, ``timeout``, systemd, Slurm and
    CI cancellation signal the whole process group, and a worker that died first would break the pool and lose the
    points done), its pid sent to the parent (which kills it when the sweep stops), the stop event kept, the model
    built once.  The parent spawns its workers with these signals blocked (:func:`_blocked`), so one that arrives
    while a worker starts up waits for this and is then ignored."""
    import os
    import signal

    global _STOP
    for name in STOP_SIGNALS:
        signal.signal(getattr(signal, name), signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, [getattr(signal, n) for n in STOP_SIGNALS])
    started.put(os.getpid())
    _STOP = stop
    model_for(request)  # build once per worker process


def _pool_chunk(args):
    if _STOP is not None and _STOP.is_set():  # the sweep is stopping: a chunk still queued is not started
        return Chunk()
    request, axes, opts, indices = args
    return evaluate_chunk(request, axes, opts, indices)


def run_pool(request: Request, axes, opts, parts, workers, take) -> None:
    """The chunks on a local pool of ``workers`` spawned processes (one BLAS thread each).

    On a signal the pool is shut down, the chunks not started are cancelled, and the workers are
    terminated, else the interpreter's exit would wait for the running chunks.  ``concurrent.futures``
    has no public list of a pool's processes, so each worker's initializer sends its pid on a queue
    (:func:`_pool_init`) and the parent terminates those of its children (:func:`_pool_workers`); a worker
    still starting then finds the stop event set and skips the chunks already queued for it."""
    import concurrent.futures as cf
    import multiprocessing as mp
    import os

    ctx = mp.get_context("spawn")  # no fork of a threaded parent; each worker imports and builds once
    # one BLAS thread per worker process (workers x threads <= cores); spawned children read it at import
    saved = {k: os.environ.get(k) for k in BLAS_ENV}
    os.environ.update({k: "1" for k in BLAS_ENV})
    started, stop = ctx.SimpleQueue(), ctx.Event()
    ex = cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_pool_init, initargs=(request, started, stop))
    caught: list[int] = []
    try:
        with _signals_deferred(caught):
            with _blocked():  # the workers are spawned by submit: they start with the stop signals blocked
                pending = {ex.submit(_pool_chunk, (request, axes, opts, p)) for p in parts}
            while pending:
                if caught:
                    raise KeyboardInterrupt
                done, pending = cf.wait(pending, timeout=0.2, return_when=cf.FIRST_COMPLETED)
                for f in done:
                    try:
                        take(f.result())
                    except cf.process.BrokenProcessPool:
                        if caught:  # a worker killed along with the group: the signal is what happened
                            raise KeyboardInterrupt from None
                        raise
    except KeyboardInterrupt:
        stop.set()
        ex.shutdown(wait=False, cancel_futures=True)
        # else the interpreter's exit waits for the running chunks; a worker still starting reports its pid within
        # its interpreter's start-up, so the parent waits for every worker's (bounded) before terminating them
        _stop_workers(_pool_workers(started, expected=min(workers, len(parts)), wait=START_WAIT_S))
        if caught:  # the handlers are back in place and no lock is held: deliver the signal now
            _redeliver(caught[0])
        raise
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    ex.shutdown(wait=True)


def _pool_workers(started, expected: int = 0, wait: float = 0.0) -> list:
    """The live child processes whose initializer sent their pid on ``started``, waiting up to ``wait`` seconds
    for ``expected`` of them (workers spawned but still starting up send theirs first thing)."""
    import multiprocessing as mp
    import time

    pids: set[int] = set()
    deadline = time.monotonic() + wait
    while True:
        while not started.empty():
            pids.add(started.get())
        if len(pids) >= expected or time.monotonic() >= deadline:
            break
        time.sleep(0.02)
    return [p for p in mp.active_children() if p.pid in pids]


@contextlib.contextmanager
def _signals_deferred(caught: list[int]):
    """While a process pool runs, SIGINT and SIGTERM only record themselves in ``caught``.

    A Python handler that raises (``KeyboardInterrupt``) can fire inside ``concurrent.futures``
    while it holds a future's lock; the pool's manager thread then blocks on that lock and the
    interpreter's exit waits for it for ever.  The driver polls ``caught`` instead and delivers
    the signal to the previous handler once the pool is stopped (:func:`_redeliver`).  Signals
    whose handler is not a Python function (default, ignored) are left alone; off the main
    thread nothing is installed (``signal.signal`` is the main thread's)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield caught
        return
    prev = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    for s, h in prev.items():
        if callable(h):
            signal.signal(s, lambda signum, frame: caught.append(signum))
    try:
        yield caught
    finally:
        for s, h in prev.items():
            if callable(h):
                signal.signal(s, h)


def _redeliver(signum: int) -> None:
    """Call the handler now in place for ``signum`` (the CLI's SIGTERM handler records it and raises)."""
    import signal

    h = signal.getsignal(signum)
    if callable(h):
        h(signum, None)


SCHEDULER_SCHEMES = ("tcp", "tls")


class ChunkTimeout(ComputationError):
    """No chunk of a Dask sweep finished within the chunk timeout."""


CONNECT_TIMEOUT_S = 10
"""Seconds to reach a Dask scheduler and hear its handshake; one that accepts and never answers ends here."""


def check_scheduler(text: str) -> str:
    """``tcp://host:port`` (or ``tls://``), refused with the field named before anything is imported or run."""
    from urllib.parse import urlsplit

    allowed = "tcp://HOST:PORT or tls://HOST:PORT"
    try:
        u = urlsplit(text.strip())
        port = u.port
    except ValueError:
        raise InputError("scheduler", f"{text!r} is not a scheduler address", allowed) from None
    if u.scheme not in SCHEDULER_SCHEMES or not u.hostname or port is None or u.path not in ("", "/"):
        raise InputError("scheduler", f"{text!r} is not a scheduler address", allowed)
    return text.strip()


def _connect(Client, address: str):
    """A Dask client of ``address`` within :data:`CONNECT_TIMEOUT_S` of wall-clock time.  Dask's own
    ``timeout`` covers the TCP connect, not a server that accepts and never answers the handshake:
    the client is made in a daemon thread and abandoned when it is late."""
    import threading

    out: dict[str, Any] = {}

    def make() -> None:
        try:
            out["client"] = Client(address, timeout=f"{CONNECT_TIMEOUT_S}s")
        except Exception as e:  # noqa: BLE001 - reported below, in one line
            out["error"] = e

    t = threading.Thread(target=make, name="armrank-dask-connect", daemon=True)
    t.start()
    t.join(CONNECT_TIMEOUT_S + 2)
    if "client" in out:
        return out["client"]
    why = f"{type(out['error']).__name__}: {out['error']}" if "error" in out else f"no answer within {CONNECT_TIMEOUT_S} s"
    raise InputError("scheduler", f"cannot reach the Dask scheduler {address}: {why.splitlines()[0]}", "tcp://host:port")


def _stop_workers(procs: list) -> None:
    """Kill processes (the pool's workers, :func:`_pool_workers`: they ignore SIGTERM, and what they compute is no
    longer wanted) and reap them."""
    for proc in procs:
        with contextlib.suppress(Exception):
            proc.kill()
    for proc in procs:
        with contextlib.suppress(Exception):
            proc.join(2)


@contextlib.contextmanager
def _blocked():
    """SIGINT and SIGTERM blocked in this thread (on the main thread, where they are handled; a no-op elsewhere):
    a child spawned meanwhile inherits the mask; a signal that arrives is delivered when the block ends."""
    import signal
    import threading

    if not hasattr(signal, "pthread_sigmask") or threading.current_thread() is not threading.main_thread():
        yield
        return
    sigs = [getattr(signal, n) for n in STOP_SIGNALS]
    old = signal.pthread_sigmask(signal.SIG_BLOCK, sigs)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def run_dask(request: Request, axes, opts, parts, scheduler, take, chunk_timeout: float = CHUNK_TIMEOUT_S) -> None:
    """The chunks on a Dask cluster.  The driver polls the futures (no blocking call into ``distributed``
    that a signal could interrupt while it holds a lock: SIGINT and SIGTERM are recorded, as for the local
    pool, :func:`_signals_deferred`); on a signal, a timeout or a failed chunk the other futures are
    cancelled, then the signal is delivered (``KeyboardInterrupt``) or :class:`ChunkTimeout` raised."""
    import time

    try:
        from distributed import Client
    except ImportError:
        raise InputError("scheduler", "Dask is not installed: pip install 'armrank[dask]'") from None
    own = not hasattr(scheduler, "submit")
    client = _connect(Client, scheduler) if own else scheduler
    futs: list = []
    caught: list[int] = []
    try:
        with _signals_deferred(caught):
            futs = client.map(_dask_chunk, [(request, axes, opts, p) for p in parts], pure=False)
            size = {f.key: len(p) for f, p in zip(futs, parts, strict=True)}
            pending = list(futs)
            last = time.monotonic()
            while pending:
                if caught:
                    raise KeyboardInterrupt
                done = [f for f in pending if f.done()]
                if not done:
                    if time.monotonic() - last > chunk_timeout:
                        running = sum(size[f.key] for f in pending)
                        raise ChunkTimeout(f"no chunk finished on the Dask cluster within {chunk_timeout:g} s: "
                                           f"a worker hangs or is lost; {running} points were not computed")
                    time.sleep(POLL_S)
                    continue
                pending = [f for f in pending if not f.done()]
                for f in done:
                    take(f.result())
                last = time.monotonic()
    except BaseException:
        with contextlib.suppress(Exception):
            client.cancel(futs)
        if caught:  # the handlers are back in place: deliver the signal now, outside distributed
            _redeliver(caught[0])
        raise
    finally:
        if own:
            with contextlib.suppress(Exception):
                client.close(timeout=CONNECT_TIMEOUT_S)
