"""Sweeps: every technique's verdicts and margins over a grid of configurations and parameters.

:func:`run_sweep` checks the options, parses the axes (:mod:`~armrank.core.sweep.grid`), cuts the grid
into chunks and runs them in this process, on a local process pool or on a Dask cluster
(:mod:`~armrank.core.sweep.executors`); each chunk is evaluated by :mod:`~armrank.core.sweep.evaluate`
on the request's model (:mod:`~armrank.core.sweep.models`, built once per process), and records the
margins of :mod:`~armrank.core.sweep.margins`.  An under-actuated arm is evaluated on its equilibria
(``hold="equilibria"``, the default: the passive joints off the axes follow the branch through the
``at`` point, :mod:`~armrank.core.operating.continuation`).  A sweep file is read back by
:mod:`~armrank.core.sweep.gridfile`.  Results do not depend on the chunking.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from armrank.core.analysis.pipeline import Arm, choose_io, choose_point
from armrank.core.analysis.request import Request
from armrank.core.errors import InputError
from armrank.core.sweep.evaluate import evaluate_chunk_columns
from armrank.core.sweep.executors import CHUNK_TIMEOUT_S, ChunkTimeout, check_scheduler, run_dask, run_pool
from armrank.core.sweep.grid import MAX_POINTS, METRICS, TECHNIQUE_IDS, SweepOptions, SweepResult, chunks_of, parse_over
from armrank.core.sweep.models import arm_for, model_for
from armrank.core.sweep.points import Chunk, GridPoints

IN_PROCESS_CHUNK = 16384
"""Points per chunk of a sweep run in this process, at most (:func:`run_timed_chunks`)."""
CHUNK_SECONDS = 0.5
"""What a chunk run in this process aims to take: the step of the progress line and what an interrupt loses."""


def run_timed_chunks(total: int, run: Callable[[list[int]], None], first: int = 256) -> None:
    """The flat indices ``0 .. total-1`` through ``run`` in chunks sized to take about :data:`CHUNK_SECONDS` each
    (from ``first`` points, each size from the last one's time, at most :data:`IN_PROCESS_CHUNK`): a 2R arm's
    sweep reaches the cap (its stacked LAPACK calls run long), an under-actuated arm whose every point solves its
    passive joints stays near a thousand points, so its progress moves and an interrupt keeps all but half a
    second of work (a fixed 16384 lost some 8 s of a pendubot's).  Results do not depend on the chunking."""
    start, size = 0, first
    while start < total:
        part = list(range(start, min(total, start + size)))
        t0 = time.perf_counter()
        run(part)
        spent = max(time.perf_counter() - t0, 1e-3)
        start += len(part)
        size = int(min(IN_PROCESS_CHUNK, max(first, min(4 * size, size * CHUNK_SECONDS / spent))))


def check_param_axes(axes, model) -> None:
    """Every value of a parameter axis passes the rule ``--set`` applies (:func:`check_param_value`: ``m2 = 0`` is
    refused, ``lc1`` stays on its link, the paper's printed models take only positive values), checked against the
    model's other values, or against every value of the link's own length axis; ``InputError("over NAME")``."""
    from armrank.core.arms.targets import check_param_value

    strict = getattr(model, "kind", "") == "verbatim"  # the paper's printed models divide by their parameters
    values = dict(model.param_values())
    ranges = {a.name: a.values for a in axes if a.kind == "param"}
    for name, vals in ranges.items():
        lk = re.fullmatch(r"lc(\d+)", name)
        length = f"l{lk.group(1)}" if lk else None
        shortest = dict(values)
        if length in ranges:
            shortest[length] = float(np.min(ranges[length]))
        for x in vals:
            try:
                check_param_value(name, float(x), strict=strict, values=shortest)
            except InputError as e:
                raise InputError(f"over {name}", f"the value {float(x):g}: {e.message}", e.allowed) from None


def run_sweep(
    request: Request,
    overs: list[str],
    opts: SweepOptions | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
    chunk: int | None = None,
    model=None,
    chunk_timeout: float = CHUNK_TIMEOUT_S,
) -> SweepResult:
    """Evaluate the grid given by ``overs`` (``--over`` texts) for the arm, motors, outputs and point of ``request``
    (the coordinates that are not on an axis are ``request.at``'s).

    ``workers = 1`` runs in this process; ``workers > 1`` uses a local process pool; ``scheduler``
    (``tcp://host:port`` or a ``distributed.Client``) uses Dask.  ``KeyboardInterrupt`` stops the
    run and returns what is done (``interrupted = True``); so does a Dask run in which no chunk
    finishes for ``chunk_timeout`` seconds (a hung worker), with ``stopped`` saying so.  ``model`` (the
    request's model, already built) saves building it again in this process.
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
    if not isinstance(request, Request):
        raise InputError("target", f"{request!r} is not a request", "an armrank Request (armrank.sweep takes a target)")
    m0 = model_for(request, model)
    # the target's own actuation / outputs when not given (one rule, the pipeline's), then fixed in the request
    # every worker gets; the point is checked once, here
    arm = Arm(m0, None, None) if model is not None else arm_for(request)
    io = choose_io(request, arm)
    request = replace(request, actuated=tuple(io.actuated), sensed=tuple(io.sensed))
    axes = [parse_over(o, m0) for o in overs]
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        raise InputError("over", "an axis is given twice", ", ".join(names))
    check_param_axes(axes, m0)
    choose_point(request, m0, io)
    total = int(np.prod([len(a.values) for a in axes]))
    if total > MAX_POINTS:
        raise InputError("over", f"the grid has {total} points", f"at most {MAX_POINTS}")
    res = SweepResult(request, m0.name, m0.n, axes, opts, request.at, io.actuated, io.sensed, GridPoints(total),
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
    # in this process a chunk is only the unit of progress and of what an interrupt loses: chunks timed to half a
    # second (run_timed_chunks) spend little on each chunk's set-up (about 4 ms: the model, the point, the stacks)
    # and give the stacked LAPACK calls long runs; pools and clusters keep the small chunks that balance their workers
    timed = scheduler is None and workers <= 1 and chunk is None
    parts = [] if timed else chunks_of(total, 1 if scheduler is None and workers <= 1 else workers, chunk)
    done = 0

    def take(chunk_out: Chunk):
        nonlocal done
        res.points.put(chunk_out)
        done += len(chunk_out)
        if progress:
            progress(done, total)

    try:
        if scheduler is not None:
            run_dask(request, axes, opts, parts, scheduler, take, chunk_timeout)
        elif timed:
            run_timed_chunks(total, lambda part: take(evaluate_chunk_columns(request, axes, opts, part, model=model)))
        elif workers <= 1:
            for part in parts:
                take(evaluate_chunk_columns(request, axes, opts, part, model=model))
        else:
            run_pool(request, axes, opts, parts, workers, take)
    except KeyboardInterrupt:
        res.interrupted = True
    except ChunkTimeout as e:
        res.interrupted = True
        res.stopped = str(e)
        res.notes.append(f"stopped: {e}")
    return res
