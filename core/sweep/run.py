"""Sweeps: every technique's verdicts and margins over a grid of configurations and parameters.

A grid is the product of :class:`Axis` values: joint coordinates (``q2=-pi:pi:181``) and model
parameters (``m3=0.1:1:10``).  At each point armrank builds the operating point, runs the
techniques and records, per technique, the verdicts, the ranks and two margins of each test:

- ``sigma_min``: the smallest of the 2n singular values of the Kalman matrix ``C0`` / ``O0``
  (eqs. 6-7), the quantity whose rank the paper reads (scale-dependent, tiny for long chains);
- ``staircase`` (when the rank test ran one): the smallest singular value of the full-rank blocks
  of the staircase form that decided the verdict;
- ``pbh``: the PBH margin ``min over eigenvalues s of A0 of sigma_min([A0 - s I, B0])`` (and of
  ``[A0 - s I; D0]`` for observability): zero exactly where the test fails, less sensitive to the
  conditioning of the Kalman matrix;

and, when the model has an end effector, ``lel_sigma_min``, the smallest singular value of the
end-effector Jacobian ``J(q)`` (where theorem LEL of Kreutz loses rank).  With the metric
``distance`` (not in the default set: it costs one Gu test per rank test and point, ~10-300 ms)
each recorded test also has ``tau`` and ``tau_lower``, the bracket of the distance to
uncontrollability (unobservability) of :func:`~armrank.core.linear.distance.distance`, of which the
PBH margin is only an upper bound.

An under-actuated arm can be held only on its equilibria (``X(q) = u`` with ``u`` zero on the
passive joints).  With ``hold="equilibria"`` (the default) armrank solves, at each point, the
passive joints that are not on a grid axis for ``X_passive(q) = 0``, following the branch of
equilibria through the ``at`` point (continuation, :func:`~armrank.core.operating.continuation.follow_branch`); a point that still is
not an equilibrium is recorded with ``equilibrium = false`` and no verdicts.  ``hold="any"`` evaluates it anyway (the linearization of a moving arm).

The grid is cut into chunks; each worker builds the model once (a per-process cache keyed by the
model's recipe) and evaluates whole chunks.  Local runs use a process pool; ``scheduler=`` sends
the chunks to a Dask ``distributed`` cluster.  Results do not depend on the chunking.
"""

from __future__ import annotations

import contextlib
import gc
import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from armrank.core.errors import ComputationError, InputError
from armrank.core.linear.registry import TechniqueFn
from armrank.core.model.io import IO
from armrank.core.model.protocol import ArmDynamics
from armrank.core.operating.continuation import follow_branch
from armrank.core.operating.point import OperatingPoint
from armrank.core.sweep.grid import MAX_POINTS, METRICS, TECHNIQUE_IDS, Axis, SweepOptions, SweepPoint, SweepResult, chunks_of, parse_over
from armrank.core.sweep.margins import TechniquePoint, TestMargins, distance_bracket, lel_sigma_min, margins_of
from armrank.core.sweep.recipe import Recipe, model_for, resolved

CHUNK_TIMEOUT_S = 900.0
"""Seconds a Dask sweep waits for the next chunk to finish before it stops (a worker hung on a chunk)."""
POLL_S = 0.1  # the Dask driver's polling period: the latency of a signal and of the timeout
BLAS_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


# --- evaluation of one chunk ----------------------------------------------------------------
def _wrap(q: np.ndarray, types: Sequence[str]) -> np.ndarray:
    """``q`` with its revolute coordinates wrapped to [-pi, pi] (and -0.0 made 0.0)."""
    out = q.copy()
    for i, t in enumerate(types):
        if t == "R":
            out[i] = math.remainder(out[i], 2 * math.pi)
    return out + 0.0


def evaluate_chunk(recipe: Recipe | None, axes: list[Axis], opts: SweepOptions, indices: list[int],
                   model: ArmDynamics | None = None, batched: bool = True) -> list[tuple[int, SweepPoint]]:
    """Evaluate the grid points with flat ``indices``; the model is built once per process.

    ``batched`` evaluates the points of one model together on stacked arrays (:mod:`~armrank.core.sweep.batch`);
    ``False`` runs each technique's full analysis point by point (the reference the batched path is tested
    against).  A sweep is a map of float64 verdicts and margins: no rank test goes to extended precision here,
    nor computes the distance to uncontrollability within the rank test (the opt-in metric ``distance``
    computes it once per recorded test, :func:`~armrank.core.sweep.margins.distance_bracket`)."""
    from armrank.core.linear import distance
    from armrank.core.linear.float64 import float64_only

    with float64_only(), distance.skipped(), paused_gc():
        return _evaluate_chunk(recipe, axes, opts, indices, model, batched)


@contextlib.contextmanager
def paused_gc():
    """The cyclic garbage collector off while a sweep builds its points (and their JSON): the points are
    trees of arrays, numbers and dicts, which reference counting frees, but each automatic collection
    walks every live object, the symbolic model's expressions included (0.7 of 4.9 s on the 181 x 181
    2R sweep).  Collection resumes afterwards, as it was."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _evaluate_chunk(recipe: Recipe | None, axes: list[Axis], opts: SweepOptions, indices: list[int],
                    model: ArmDynamics | None, batched: bool = True) -> list[tuple[int, SweepPoint]]:
    from armrank.core.model.io import ee_unavailable, parse_actuated, parse_sensed
    from armrank.core.operating.point import parse_at

    base_model = model_for(recipe, model)
    io = IO(parse_actuated(opts.actuated, base_model.n), parse_sensed(opts.sensed, base_model.n, ee_unavailable(base_model)))
    q_base = parse_at(opts.at, base_model, io).q
    shape = tuple(len(a.values) for a in axes)
    q_axes = {a.index for a in axes if a.kind == "q"}
    passive = [j for j in range(base_model.n) if j not in io.actuated]
    free = [j for j in passive if j not in q_axes]
    groups: dict[tuple, list[tuple[int, tuple, np.ndarray, bool]]] = {}  # parameter values -> (flat, index, q, solved)
    models: dict[tuple, ArmDynamics] = {}
    for flat in indices:
        idx = np.unravel_index(flat, shape)
        q = q_base.copy()
        pvals = {}
        for a, i in zip(axes, idx, strict=True):
            if a.kind == "q":
                q[a.index] = a.values[i]
            else:
                pvals[a.name] = float(a.values[i])
        key = tuple(sorted(pvals.items()))
        m = models.get(key)
        if m is None:
            m = models[key] = base_model.with_params(pvals) if pvals else base_model
        solved = False
        if passive and free and opts.hold == "equilibria":
            qs, ok = follow_branch(m, q_base, q, free)
            if ok:
                qs = _wrap(qs, base_model.joint_types)
                solved = bool(np.abs(qs - q).max() > 1e-12)
                q = qs
        groups.setdefault(key, []).append((flat, tuple(int(i) for i in idx), q, solved))
    out: list[tuple[int, SweepPoint]] = []
    for key, pts in groups.items():
        evaluate = _points_batched if batched else _points_pointwise
        out += evaluate(models[key], pts, io, opts)
    out.sort(key=lambda fr: fr[0])
    return out


def _points_pointwise(m: ArmDynamics, pts: list, io: IO, opts: SweepOptions) -> list[tuple[int, SweepPoint]]:
    """Each point on its own: the operating point, the LEL Jacobian, each technique's full analysis."""
    from armrank.core.linear.common import end_effector_jacobian
    from armrank.core.linear.registry import REGISTRY
    from armrank.core.operating.point import operating_point

    technique_fn = {t.id: t.run for t in REGISTRY}
    out = []
    for flat, idx, q, solved in pts:
        pt = operating_point(m, q, io, "sweep point")
        lel = None
        if m.ee is not None and "lel" in opts.metrics:
            lel = lel_sigma_min(end_effector_jacobian(m, q))
        techs: dict[str, TechniquePoint] | None = None
        if pt.equilibrium or opts.hold != "equilibria":
            techs = {tid: _technique_point(technique_fn[tid], m, pt, io, opts.metrics) for tid in opts.techniques}
        out.append((flat, SweepPoint(list(idx), q, pt.u, bool(pt.equilibrium), bool(solved), lel, techs)))
    return out


def _points_batched(m: ArmDynamics, pts: list, io: IO, opts: SweepOptions) -> list[tuple[int, SweepPoint]]:
    """All points of one model at once (:mod:`~armrank.core.sweep.batch`); the staircase and the points the
    stacked path leaves out run pointwise."""
    from armrank.core.errors import ComputationError
    from armrank.core.linear.rank import DECIDER
    from armrank.core.linear.registry import REGISTRY
    from armrank.core.operating.point import held_inputs, operating_point
    from armrank.core.sweep import batch

    Q = np.array([q for _, _, q, _ in pts], dtype=float).reshape(len(pts), m.n)
    st = m.eval_batch(Q)
    U, held = held_inputs(m, st.X, io)
    run = held | (opts.hold != "equilibria")
    lel = None
    if m.ee is not None and "lel" in opts.metrics:
        J = st.J
        assert J is not None
        lel = np.linalg.svd(J, compute_uv=False).min(axis=1) if J.shape[1] <= J.shape[2] else np.zeros(len(pts))
    sel = np.flatnonzero(run)
    stacked: dict[str, batch.StackedTechnique] = {}
    if sel.size:
        sub = _select(st, sel)
        usable = batch.usable_inertia(sub)
        try:
            D0 = batch.output_stack(sub, io, m.n)
        except ComputationError:
            D0 = None
        if D0 is not None:
            for tid in opts.techniques:
                if batch.batchable(tid, m):
                    stacked[tid] = batch.stacked_technique(tid, m, sub, U[sel], D0, io, usable)
    row_of = {int(p): r for r, p in enumerate(sel)}
    technique_fn = {t.id: t.run for t in REGISTRY}
    out = []
    for p, (flat, idx, q, solved) in enumerate(pts):
        techs: dict[str, TechniquePoint] | None = None
        if run[p]:
            techs = {}
            pt = None
            for tid in opts.techniques:
                s, r = stacked.get(tid), row_of[p]
                if s is None or s.pointwise[r]:
                    pt = pt or operating_point(m, q, io, "sweep point")
                    techs[tid] = _technique_point(technique_fn[tid], m, pt, io, opts.metrics)
                    continue
                N2 = 2 * m.n
                dist = "distance" in opts.metrics
                techs[tid] = TechniquePoint(
                    True, None,
                    TestMargins(bool(s.ctrb_dim[r] >= N2), int(s.ctrb_dim[r]), DECIDER, float(s.ctrb.sigma_min[r]),
                                float(s.ctrb.pbh[r]), float(s.ctrb_margin[r]),
                                **(distance_bracket(None, s.A0[r], s.B0[r], False) if dist else {})) if "controllability" in opts.metrics else None,
                    TestMargins(bool(s.obsv_dim[r] >= N2), int(s.obsv_dim[r]), DECIDER, float(s.obsv.sigma_min[r]),
                                float(s.obsv.pbh[r]), float(s.obsv_margin[r]),
                                **(distance_bracket(None, s.A0[r], s.D0[r], True) if dist else {})) if "observability" in opts.metrics else None,
                )
        out.append((flat, SweepPoint(list(idx), q, U[p], bool(held[p]), bool(solved),
                                     None if lel is None else float(lel[p]), techs)))
    return out


def _select(st, rows: np.ndarray):
    """The stacked dynamics at some of its points."""
    from armrank.core.model.stacked import StackedDynamics

    return StackedDynamics(st.Q[rows], st.W[rows], st.X[rows], st.dX[rows], st.Vlin[rows], st.F[rows],
                           lambda: st.dW[rows], lambda: None if st.J is None else st.J[rows])


def _technique_point(fn: TechniqueFn, m: ArmDynamics, pt: OperatingPoint, io: IO, metrics: tuple[str, ...]) -> TechniquePoint:
    """One technique at one point: its margins for the requested metrics, or why it does not apply."""
    from armrank.core.errors import ComputationError

    try:
        r = fn(m, pt, io)
    except ComputationError as e:
        return TechniquePoint(False, str(e))
    if not r.applicable:
        return TechniquePoint(False, r.reason)
    (A0, B0, D0), (ctr, obs) = r.system(), r.tests()
    dist = "distance" in metrics
    return TechniquePoint(
        True, None,
        margins_of(ctr, A0, B0, False, dist) if "controllability" in metrics else None,
        margins_of(obs, A0, D0, True, dist) if "observability" in metrics else None,
    )


def _dask_chunk(args):
    recipe, axes, opts, indices = args
    return evaluate_chunk(recipe, axes, opts, indices)


def _pool_init(recipe: Recipe) -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's: it keeps what is done
    model_for(recipe)  # build once per worker process


def _pool_chunk(args):
    recipe, axes, opts, indices = args
    return evaluate_chunk(recipe, axes, opts, indices)



# --- driver -------------------------------------------------------------------------------
def run_sweep(
    recipe: Recipe | None,
    overs: list[str],
    opts: SweepOptions | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
    chunk: int | None = None,
    model=None,
    chunk_timeout: float = CHUNK_TIMEOUT_S,
) -> SweepResult:
    """Evaluate the grid given by ``overs`` (``--over`` texts).

    ``workers = 1`` runs in this process; ``workers > 1`` uses a local process pool; ``scheduler``
    (``tcp://host:port`` or a ``distributed.Client``) uses Dask.  ``KeyboardInterrupt`` stops the
    run and returns what is done (``interrupted = True``); so does a Dask run in which no chunk
    finishes for ``chunk_timeout`` seconds (a hung worker), with ``stopped`` saying so.  ``model``
    may replace the recipe for in-process runs.
    """
    opts = opts or SweepOptions()
    if isinstance(scheduler, str):
        check_scheduler(scheduler)
    bad = [t for t in opts.techniques if t not in TECHNIQUE_IDS]
    if bad:
        raise InputError("technique", f"unknown technique(s) {', '.join(bad)}", ", ".join(TECHNIQUE_IDS))
    badm = [m for m in opts.metrics if m not in METRICS]
    if badm:
        raise InputError("metric", f"unknown metric(s) {', '.join(badm)}", ", ".join(METRICS))
    if "distance" in opts.metrics and not {"controllability", "observability"} & set(opts.metrics):
        raise InputError("metric", "distance is the distance of a rank test: it needs controllability or observability too",
                         "distance with controllability and/or observability")
    if opts.hold not in ("equilibria", "any"):
        raise InputError("hold", f"{opts.hold!r} is not a policy", "equilibria, any")
    if not (isinstance(chunk_timeout, int | float) and math.isfinite(chunk_timeout) and chunk_timeout > 0):
        raise InputError("chunk-timeout", f"{chunk_timeout!r} is not a number of seconds", "a finite number > 0")
    if not overs:
        raise InputError("over", "a sweep needs at least one axis", "NAME=start:stop:count")
    m0 = model_for(recipe, model)
    if recipe is not None and model is None:  # the target's own actuation / outputs when not given (one rule, the pipeline's)
        from armrank.core.analysis.pipeline import Arm, choose_io

        _, act0, sens0 = resolved(recipe)
        own = choose_io(opts.actuated, opts.sensed, Arm.of(m0, act0, sens0))
        opts = replace(opts, actuated=",".join(str(j + 1) for j in own.actuated) or "none", sensed=",".join(own.sensed) or None)
    axes = [parse_over(o, m0) for o in overs]
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        raise InputError("over", "an axis is given twice", ", ".join(names))
    from armrank.core.model.io import IO, ee_unavailable, parse_actuated, parse_sensed
    from armrank.core.operating.point import parse_at

    io = IO(parse_actuated(opts.actuated, m0.n), parse_sensed(opts.sensed, m0.n, ee_unavailable(m0)))
    parse_at(opts.at, m0, io)  # validate once, here
    total = int(np.prod([len(a.values) for a in axes]))
    if total > MAX_POINTS:
        raise InputError("over", f"the grid has {total} points", f"at most {MAX_POINTS}")
    res = SweepResult(recipe, m0.name, m0.n, axes, opts, io.actuated, io.sensed, [None] * total,
                      workers=workers, scheduler=None if scheduler is None else str(scheduler))
    passive = [j for j in range(m0.n) if j not in io.actuated]
    if passive:
        free = [j + 1 for j in passive if j not in {a.index for a in axes if a.kind == "q"}]
        res.notes.append(
            "under-actuated (passive joint(s) " + ", ".join(str(j + 1) for j in passive) + "): it can be held only on its equilibria; "
            + (f"joint(s) {', '.join(map(str, free))} are solved for X = 0 at every point; " if free and opts.hold == "equilibria" else "")
            + ("points that are not equilibria have no verdicts" if opts.hold == "equilibria"
               else "points that are not equilibria are evaluated anyway (a moving arm)"))
    if m0.ee is None and "lel" in opts.metrics:
        res.notes.append("the model has no end-effector kinematics: no LEL Jacobian")
    parts = chunks_of(total, 1 if scheduler is None and workers <= 1 else workers, chunk)
    done = 0

    def take(chunk_out):
        nonlocal done
        for flat, rec in chunk_out:
            res.points[flat] = rec
        done += len(chunk_out)
        if progress:
            progress(done, total)

    try:
        if scheduler is not None:
            _run_dask(recipe, axes, opts, parts, scheduler, take, chunk_timeout)
        elif workers <= 1 or recipe is None:
            for part in parts:
                take(evaluate_chunk(recipe, axes, opts, part, model=model))
        else:
            _run_pool(recipe, axes, opts, parts, workers, take)
    except KeyboardInterrupt:
        res.interrupted = True
    except ChunkTimeout as e:
        res.interrupted = True
        res.stopped = str(e)
        res.notes.append(f"stopped: {e}")
    return res



def _run_pool(recipe, axes, opts, parts, workers, take) -> None:
    import concurrent.futures as cf
    import multiprocessing as mp
    import os

    ctx = mp.get_context("spawn")  # no fork of a threaded parent; each worker imports and builds once
    # one BLAS thread per worker process (workers x threads <= cores); spawned children read it at import
    saved = {k: os.environ.get(k) for k in BLAS_ENV}
    os.environ.update({k: "1" for k in BLAS_ENV})
    ex = cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_pool_init, initargs=(recipe,))
    caught: list[int] = []
    try:
        with _signals_deferred(caught):
            pending = {ex.submit(_pool_chunk, (recipe, axes, opts, p)) for p in parts}
            while pending:
                if caught:
                    raise KeyboardInterrupt
                done, pending = cf.wait(pending, timeout=0.2, return_when=cf.FIRST_COMPLETED)
                for f in done:
                    take(f.result())
    except KeyboardInterrupt:
        procs = list((getattr(ex, "_processes", None) or {}).values())  # shutdown forgets them
        ex.shutdown(wait=False, cancel_futures=True)
        _stop_workers(procs)  # else the interpreter's exit waits for the running chunks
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
    """Terminate a process pool's workers (Python 3.11 has no public call for it: the pool's ``_processes``)."""
    for proc in procs:
        with contextlib.suppress(Exception):
            proc.terminate()
    for proc in procs:
        with contextlib.suppress(Exception):
            proc.join(2)
            if proc.is_alive():
                proc.kill()
                proc.join(2)


def _run_dask(recipe, axes, opts, parts, scheduler, take, chunk_timeout: float = CHUNK_TIMEOUT_S) -> None:
    """The chunks on a Dask cluster.  The driver polls the futures (no blocking call into ``distributed``
    that a signal could interrupt while it holds a lock: SIGINT and SIGTERM are recorded, as for the local
    pool, :func:`_signals_deferred`); on a signal, a timeout or a failed chunk the other futures are
    cancelled, then the signal is delivered (``KeyboardInterrupt``) or :class:`ChunkTimeout` raised."""
    import time

    if recipe is None:
        raise InputError("scheduler", "a distributed sweep needs a TARGET the workers can rebuild")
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
            futs = client.map(_dask_chunk, [(recipe, axes, opts, p) for p in parts], pure=False)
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
